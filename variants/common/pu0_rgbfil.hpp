// S1 on PU0 with the three RGBfil co-processors (V2 and V3: one per channel, on FSL ports 0,
// 1, 2) filtering each decimated row; PU0 packs the five tap rows' bytes of a channel into words,
// four columns a word (models/coproc/rgbfil.hpp), and scatters the filtered bytes back into the
// interleaved decimated row.
#pragma once

#include "models/coproc/rgbfil.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/pu0_firmware.hpp"

#include <array>
#include <memory>
#include <vector>

namespace lnt::variants {

class pu0_rgbfil_compute : public pu0_compute {
  public:
    // FSL port of each channel's RGBfil: R, G, B.
    static constexpr unsigned port[3] = {0, 1, 2};
    // How PU0's loop reaches its RGBfil: `fused` steps PU, link and co-processor word by word
    // in one loop (fused_loop.hpp: the same times, data and counts as the HAL calls, cheaper to
    // simulate); otherwise through the PU's put_stream, get and charge. A fused row needs the
    // link to take words directly (fsl_link::takes_direct: no fault planted); otherwise the
    // row takes the HAL path.
    explicit pu0_rgbfil_compute(bool fused = true) : fused_(fused) {}
    // `vsum` is not used: the vertical sums live in the co-processors' registers.
    void decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                      local_view<uint16_t> vsum, local_view<uint8_t> out) override;
    // The channels' co-processors (make_pu0_rgbfil): what a fused row steps.
    void use(models::coproc::rgbfil& unit, unsigned channel) { units_.at(channel) = &unit; }
    // Channel rows filtered on the fused path so far.
    uint64_t fused_channels() const { return fused_channels_; }

  private:
    using taps = const uint8_t * [models::coproc::rgbfil::taps];
    // After channel `c`'s command: its tap words, its results into `out`.
    void filter_hal(pu_ctx& ctx, const taps& tap, int width, unsigned c,
                    const local_view<uint8_t>& out);
    void filter_fused(pu_ctx& ctx, models::coproc::rgbfil& unit, const taps& tap, int width,
                      unsigned c, const local_view<uint8_t>& out);

    bool fused_;
    std::array<models::coproc::rgbfil*, 3> units_{};
    uint64_t fused_channels_ = 0;
    std::vector<uint32_t> words_; // one burst of tap words, reused
};

// The three RGBfil co-processors `<scope>.pu0.rgbfil_{r,g,b}.*` (components `pu0_rgbfil_r`, ...)
// on PU0's FSL ports `pu0_rgbfil_compute::port`, used by `compute`.
std::vector<std::unique_ptr<models::coproc::rgbfil>>
make_pu0_rgbfil(const config::scope& s, models::microblaze& pu0, pu0_rgbfil_compute& compute);

} // namespace lnt::variants
