// The algorithm's parameters (lnt-algorithm.md, parameter table), read from the registry
// under `lnt.` and checked for consistency.
#pragma once

#include "config/params.hpp"

#include <cstdint>

namespace lnt {

struct lnt_params {
    int width = 640;
    int height = 480;
    int roi_rows_log2 = 6; // P: ROI is 2^P rows
    int roi_cols_log2 = 7; // Q: ROI is 2^Q columns
    int roi_row = 176;     // ROI origin in the decimated image
    int roi_col = 96;
    int shift = 3;
    int k = 3;
    int n = 6;
    int kmeans_max_iters = 10;
    int64_t th_match = 1;
    int64_t th_score = 9;
    int64_t w_cap = 32768;

    int dec_width() const { return width / 2; }
    int dec_height() const { return height / 2; }
    int roi_rows() const { return 1 << roi_rows_log2; }
    int roi_cols() const { return 1 << roi_cols_log2; }
    int roi_pixels() const { return 1 << (roi_rows_log2 + roi_cols_log2); }
    int levels() const { return 256 >> shift; } // values per channel after the shift
};

// Declares every `lnt.*` parameter and returns them; throws config::error naming the
// parameter when a value is out of range or the set is inconsistent (N <= K, ROI outside
// the decimated frame, ...).
lnt_params read_params(const config::scope& s);

// The same consistency checks, for parameters built in code.
void validate(const lnt_params& p);

} // namespace lnt
