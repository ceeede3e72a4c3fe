#include "lnt/params.hpp"

#include <string>

namespace lnt {

lnt_params read_params(const config::scope& s) {
    lnt_params p;
    p.width = static_cast<int>(
        s.get_int("width", p.width, 16, 8192, "input frame width W in pixels (even)"));
    p.height = static_cast<int>(
        s.get_int("height", p.height, 16, 8192, "input frame height H in pixels (even)"));
    p.roi_rows_log2 = static_cast<int>(s.get_int("roi.rows_log2", p.roi_rows_log2, 0, 10,
                                                 "P: the ROI has 2^P rows (decimated image)"));
    p.roi_cols_log2 = static_cast<int>(s.get_int("roi.cols_log2", p.roi_cols_log2, 0, 10,
                                                 "Q: the ROI has 2^Q columns (decimated image)"));
    p.roi_row = static_cast<int>(
        s.get_int("roi.row", p.roi_row, 0, 4095, "ROI origin row in the decimated image"));
    p.roi_col = static_cast<int>(
        s.get_int("roi.col", p.roi_col, 0, 4095, "ROI origin column in the decimated image"));
    p.shift = static_cast<int>(
        s.get_int("shift", p.shift, 0, 7, "perception sub-space: channel values are >> shift"));
    p.k = static_cast<int>(s.get_int("k", p.k, 2, 16, "K: training clusters per frame"));
    p.n = static_cast<int>(s.get_int("n", p.n, 3, 64, "N: learned models in the LUT (N > K)"));
    p.kmeans_max_iters = static_cast<int>(
        s.get_int("kmeans_max_iters", p.kmeans_max_iters, 1, 1000, "cap on K-means iterations"));
    p.th_match = s.get_int("th_match", p.th_match, 0, 64,
                           "Mahalanobis threshold matching a training to a learned model (eq. 13)");
    p.th_score = s.get_int("th_score", p.th_score, 0, 4096,
                           "Mahalanobis threshold scoring a pixel navigable (eq. 19/25)");
    p.w_cap =
        s.get_int("w_cap", p.w_cap, 1, int64_t(1) << 24,
                  "a learned model's weight and CMS are halved while the weight exceeds this");
    try {
        validate(p);
    } catch (const config::error& e) {
        throw config::error(std::string(e.what()) + " (parameters under '" + s.prefix() + "')");
    }
    return p;
}

void validate(const lnt_params& p) {
    auto fail = [](const std::string& what) { throw config::error(what); };
    if (p.width % 2 || p.height % 2)
        fail("lnt.width and lnt.height must be even (decimation halves them), got " +
             std::to_string(p.width) + "x" + std::to_string(p.height));
    if (p.n <= p.k)
        fail("lnt.n (" + std::to_string(p.n) + ") must exceed lnt.k (" + std::to_string(p.k) + ")");
    if (p.roi_row + p.roi_rows() > p.dec_height() || p.roi_col + p.roi_cols() > p.dec_width())
        fail("ROI " + std::to_string(p.roi_rows()) + "x" + std::to_string(p.roi_cols()) + " at (" +
             std::to_string(p.roi_row) + ", " + std::to_string(p.roi_col) +
             ") lies outside the decimated frame " + std::to_string(p.dec_height()) + "x" +
             std::to_string(p.dec_width()));
    if (p.roi_rows_log2 + p.roi_cols_log2 > 13)
        fail(
            "ROI of 2^" + std::to_string(p.roi_rows_log2 + p.roi_cols_log2) +
            " pixels exceeds the histogram capacity of 8192 (lnt.roi.rows_log2 + cols_log2 <= 13)");
    if (p.dec_width() < 5 || p.dec_height() < 5) fail("frame too small for the 5-tap decimation");
}

} // namespace lnt
