// S1 on PU0 with the three RGBfil co-processors (V2 and V3: one per channel, on FSL ports 0,
// 1, 2) filtering each decimated row; PU0 packs the five tap rows' bytes of a channel into words,
// four columns a word (models/coproc/rgbfil.hpp), and scatters the filtered bytes back into the
// interleaved decimated row.
#pragma once

#include "models/coproc/rgbfil.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/pu0_firmware.hpp"

#include <memory>
#include <vector>

namespace lnt::variants {

class pu0_rgbfil_compute : public pu0_compute {
  public:
    // FSL port of each channel's RGBfil: R, G, B.
    static constexpr unsigned port[3] = {0, 1, 2};
    // `vsum` is not used: the vertical sums live in the co-processors' registers.
    void decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                      local_view<uint16_t> vsum, local_view<uint8_t> out) override;

  private:
    std::vector<uint32_t> words_; // one burst of tap words, reused
};

// The three RGBfil co-processors `<scope>.pu0.rgbfil_{r,g,b}.*` (components `pu0_rgbfil_r`, ...)
// on PU0's FSL ports `pu0_rgbfil_compute::port`.
std::vector<std::unique_ptr<models::coproc::rgbfil>> make_pu0_rgbfil(const config::scope& s,
                                                                     models::microblaze& pu0);

} // namespace lnt::variants
