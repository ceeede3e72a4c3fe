// Firmware of the MicroBlaze processing system that V1 and V2 share: PU1 (S2-S8) and the
// scoring PUs (S9, S10). Each is a data-movement skeleton (mailbox protocol, buffers, the LUT
// and statistics kept in local memory) with one compute hook per stage; V1 computes in
// software (the defaults: the golden kernels on the PU), V2 overrides the hooks it has
// co-processors for.
#pragma once

#include "lnt/kernels.hpp"
#include "variants/common/bsp.hpp"

#include <vector>

namespace lnt::variants {

using byte_view = local_view<uint8_t>;
using half_view = local_view<uint16_t>;
using word_view = local_view<uint32_t>;

// PU1's stages. Histogram keys and counts are 16-bit arrays in its local memory.
class pu1_compute {
  public:
    virtual ~pu1_compute() = default;
    // S2
    virtual rgb3 roi_mean(pu_ctx& ctx, byte_view roi, int n, int log2_n);
    virtual void histogram(pu_ctx& ctx, byte_view roi, int n, int shift, half_view keys,
                           half_view counts, uint32_t& depth, uint64_t& probes);
    // S3
    virtual rgb3 roi_variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu);
    virtual void shift_stats(pu_ctx& ctx, const rgb3& mu, const rgb3& var, int shift, rgb3& mu_s,
                             rgb3& var_s);
    // S4
    virtual std::vector<rgb3> initial_centroids(pu_ctx& ctx, int k, int levels, const rgb3& mu_s);
    // S5
    virtual kmeans_result kmeans(pu_ctx& ctx, half_view keys, half_view counts, uint32_t depth,
                                 int shift, std::vector<rgb3> c0, int max_iters);
    // S6
    virtual std::vector<training_model> covariance_sums(pu_ctx& ctx, half_view keys,
                                                        half_view counts, uint32_t depth, int shift,
                                                        const kmeans_result& km);
    // S7
    virtual void invert(pu_ctx& ctx, std::vector<training_model>& training);
    // S8
    virtual lut_actions update_lut(pu_ctx& ctx, std::vector<learned_model>& lut,
                                   const std::vector<training_model>& training,
                                   const lnt_params& p);
};

// A scoring PU's stages.
class ps_compute {
  public:
    virtual ~ps_compute() = default;
    // S9: non-ground pixels of one decimated row.
    virtual uint32_t nonground_row_sum(pu_ctx& ctx, byte_view row, int cols, int shift,
                                       const rgb3& mu_s, const rgb3& var_s);
    // S9 (T_HD): the horizon from every row sum.
    virtual int horizon(pu_ctx& ctx, word_view sums, int rows);
    // S10: one full-resolution row of a strip into its mask bytes.
    virtual void score_row(pu_ctx& ctx, byte_view row, int width, int shift,
                           const std::vector<score_model>& models, int64_t th, byte_view mask);

  private:
    // The simulator's cache of pixel_navigable for the current models (not the PU's: the PU
    // tests every pixel, and is charged every test the cache remembers).
    struct verdict {
        uint32_t generation = 0;
        uint8_t navigable = 0;
        uint16_t tests = 0;
    };
    std::vector<verdict> cache_;
    std::vector<score_model> cached_models_;
    int64_t cached_th_ = 0;
    int cached_shift_ = -1;
    uint32_t generation_ = 0;
};

// Names the processing firmware looks up on its board (its local memory regions).
namespace pu1_local {
inline constexpr const char* roi = "m";          // port A of the ROI memory
inline constexpr const char* keys = "hist_keys"; // roi_pixels x uint16
inline constexpr const char* counts = "hist_counts";
inline constexpr const char* lut = "lut";     // N x lut_slot_words x uint32
inline constexpr const char* stats = "stats"; // valid, mu'[3], sigma'^2[3], mu[3], var[3]
} // namespace pu1_local
namespace ps_local {
inline constexpr const char* buffer[2] = {"ma", "mb"}; // port A of the double buffer
inline constexpr const char* k = "k";                  // port A of the mask-strip buffer
inline constexpr const char* row_sums = "row_sums";    // dec_height x uint32
inline constexpr const char* horizon = "horizon";
inline constexpr const char* lut = "lut";
} // namespace ps_local
inline constexpr uint32_t stats_words = 13;

// PU1: S2-S8; sends mu', sigma'^2 and the LUT to the scoring PUs (units `scoring`).
void pu1_firmware(pu_board& board, pu1_compute& compute, const std::vector<int>& scoring);
// Scoring PU `index` of `count` (unit numbers from 2): S9 on its sub-images (index 0 also
// T_HD), S10 on its strips.
void ps_firmware(pu_board& board, ps_compute& compute, int index, int count);

} // namespace lnt::variants
