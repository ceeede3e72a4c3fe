// V2's S9 and S10 on a scoring PU: the HD co-processor (models/coproc/hd.hpp) counts each
// decimated row's non-ground pixels, the S co-processor (models/coproc/s.hpp) scores each strip
// row. The PU streams the rows' words from Ma/Mb as they are (interleaved RGB, four bytes a
// word: the co-processors shift and unpack in their wiring), and loads the statistics (S9) and
// the models (S10) into the co-processors when they change, once per frame. For S10 it does
// the spec's one division per model per frame (bound = floor(th * DCMS / W)) and stores the
// returned 0/255 mask words into K. T_HD (`horizon`) stays V1's software.
//
// Inputs outside what the co-processors' widths take (a shift above 7, mu' or mu_L beyond 255,
// more than scorer::max_models models, an ACMS entry beyond +-2^48, W_L < 0, unaligned rows or
// widths not a multiple of 4) fall back to V1's software hook, which is bit-identical; the
// firmware's data (spec bounds, 320-column rows, 20-column strips) never does.
#pragma once

#include "models/coproc/hd.hpp"
#include "models/coproc/s.hpp"
#include "variants/common/processing_firmware.hpp"

#include <cstdint>
#include <vector>

namespace lnt::variants::v2 {

class ps_coproc_compute : public ps_compute {
  public:
    // FSL ports of the PU's HD and S co-processors, and the two, whose rows the PU steps in a
    // fused loop (fused_loop.hpp) when `fused` and their input link allows it.
    ps_coproc_compute(unsigned hd_port, unsigned s_port, models::coproc::hd& h,
                      models::coproc::scorer& s, bool fused);

    uint32_t nonground_row_sum(pu_ctx& ctx, byte_view row, int cols, int shift, const rgb3& mu_s,
                               const rgb3& var_s) override;
    void score_row(pu_ctx& ctx, byte_view row, int width, int shift,
                   const std::vector<score_model>& models, int64_t th, byte_view mask) override;

  private:
    // The words load_models sends for `models` (16 a model, models/coproc/s.hpp), or false when
    // a model does not fit the co-processor's widths.
    static bool model_words(const std::vector<score_model>& models, int64_t th,
                            std::vector<uint32_t>& words);

    // One score_row call of `n` pixels from the row's `first` word into mask word `out_word`,
    // fused or through the HAL.
    void score_call(pu_ctx& ctx, const local_view<uint32_t>& in, std::size_t first, int n,
                    const local_view<uint32_t>& out, std::size_t out_word);

    unsigned hd_port_, s_port_;
    models::coproc::hd& hd_;
    models::coproc::scorer& scorer_;
    bool fused_;
    // What the co-processors hold.
    bool stats_loaded_ = false;
    int stats_shift_ = 0;
    rgb3 stats_mu_{}, stats_var_{};
    bool models_loaded_ = false;
    bool models_fit_ = false;
    std::vector<score_model> models_;
    int64_t models_th_ = 0;
    int models_shift_ = 0;
    std::vector<uint32_t> words_;
};

} // namespace lnt::variants::v2
