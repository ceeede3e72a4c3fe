// The golden model: LNT as lnt-algorithm.md defines it, frame by frame, with every
// intermediate kept for inspection and the work counts that drive the variants' timing.
#pragma once

#include "lnt/kernels.hpp"
#include "lnt/params.hpp"
#include "lnt/types.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace lnt {

// What the data make each stage do; the variants' trip counts are these same numbers.
struct work_counts {
    uint32_t hist_depth = 0;
    uint64_t hist_probes = 0; // S2 linear-search key comparisons
    int kmeans_iters = 0;
    uint64_t pixels_scored = 0; // S10 pixels at y >= 2h
    uint64_t model_tests = 0;   // S10 models evaluated, summed over scored pixels
    lut_actions lut;
};

struct frame_result {
    int frame = 0;
    bool roi_valid = true;
    rgb_image decimated;                  // S1
    rgb3 mu{}, var{};                     // S2, S3 (8-bit)
    rgb3 mu_shifted{}, var_shifted{};     // S3: what S9 uses (last valid ROI's)
    histogram hist;                       // S2
    std::vector<rgb3> initial_centroids;  // S4
    kmeans_result kmeans;                 // S5
    std::vector<training_model> training; // S6, S7
    std::vector<learned_model> lut;       // S8: all N slots after the update
    std::vector<uint32_t> row_sums;       // S9: non-ground pixels per decimated row
    int horizon = 0;                      // S9: decimated row h
    mask_image mask;                      // S10
    uint64_t navigable = 0;
    work_counts work;
};

class golden_model {
  public:
    explicit golden_model(const lnt_params& p);

    // Processes the next frame of the stream (the LUT carries over). `frame` must be
    // width x height of the parameters.
    frame_result process(const rgb_image& frame, bool roi_valid = true);

    const std::vector<learned_model>& lut() const { return lut_; }
    const lnt_params& params() const { return p_; }

  private:
    lnt_params p_;
    int frames_ = 0;
    std::vector<learned_model> lut_;
    std::optional<std::pair<rgb3, rgb3>> last_valid_stats_; // (mu', var'^2) of the last valid ROI
};

// Stage S1 alone, on any even-sized frame.
rgb_image decimate(const rgb_image& frame);
// The ROI of a decimated image as contiguous interleaved RGB.
std::vector<uint8_t> extract_roi(const rgb_image& decimated, const lnt_params& p);

} // namespace lnt
