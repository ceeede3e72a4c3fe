// The kernels' costed loops, by name (kernels.hpp), with the stage each belongs to and what one
// trip is.
//
// A kernel reports the work it did as trips of its named loops (`ctx.loop(loop::roi_sum, n)`):
// trip counts come from the data. What a trip costs is the execution context's business (a
// processor model under models/ maps each loop to the instructions its compiler would emit, a
// datapath to its pipeline depth and initiation interval); nothing here knows any processor.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lnt {

enum class loop : uint8_t {
    // S1: decimation
    decimate_vertical,
    decimate_horizontal,
    // S2: ROI mean and histogram
    roi_sum,
    hist_pixel,
    hist_probe,
    hist_found,
    hist_new,
    // S3: ROI variance
    roi_var,
    shift_stats,
    // S4: initial centroids
    init_centroid,
    // S5: K-means
    assign_entry,
    assign_centroid,
    accumulate_entry,
    update_cluster,
    // S6: covariance sums
    cms_entry,
    // S7: inversion
    invert_model,
    // S8: LUT update
    slot_scan,
    match_test,
    update_model,
    halve_model,
    refresh_inverse,
    // S9: horizon
    ground_pixel,
    horizon_row,
    // S10: scoring
    score_pixel,
    score_model,
};
inline constexpr std::size_t loop_count = 25;
static_assert(static_cast<std::size_t>(loop::score_model) + 1 == loop_count);

struct loop_info {
    loop id;
    const char* name;
    int stage; // 1..10: S1..S10
    const char* trip;
};

inline constexpr loop_info loop_infos[loop_count] = {
    {loop::decimate_vertical, "decimate_vertical", 1,
     "one element (a channel of a pixel) of a source row"},
    {loop::decimate_horizontal, "decimate_horizontal", 1, "one channel value of a decimated pixel"},
    {loop::roi_sum, "roi_sum", 2, "one ROI pixel"},
    {loop::hist_pixel, "hist_pixel", 2, "one ROI pixel: pack its key, start the linear search"},
    {loop::hist_probe, "hist_probe", 2, "one key compared by the linear search"},
    {loop::hist_found, "hist_found", 2, "one pixel whose key is in the histogram: its count + 1"},
    {loop::hist_new, "hist_new", 2, "one pixel whose key is new: append it"},
    {loop::roi_var, "roi_var", 3, "one ROI byte (a channel of a pixel)"},
    {loop::shift_stats, "shift_stats", 3, "the whole step, once"},
    {loop::init_centroid, "init_centroid", 4, "one initial centroid"},
    {loop::assign_entry, "assign_entry", 5,
     "one histogram entry in one K-means iteration's assignment"},
    {loop::assign_centroid, "assign_centroid", 5,
     "one (entry, centroid) distance in the assignment"},
    {loop::accumulate_entry, "accumulate_entry", 5,
     "one histogram entry added into its cluster's sums"},
    {loop::update_cluster, "update_cluster", 5, "one cluster's centroid update"},
    {loop::cms_entry, "cms_entry", 6, "one histogram entry added into its cluster's CMS"},
    {loop::invert_model, "invert_model", 7, "one training model's adjugate and determinant"},
    {loop::slot_scan, "slot_scan", 8, "one LUT slot visited by a search"},
    {loop::match_test, "match_test", 8, "one training/learned model match test (eq. 13)"},
    {loop::update_model, "update_model", 8, "one learned model updated by a training model"},
    {loop::halve_model, "halve_model", 8, "one weight-cap halving of a learned model"},
    {loop::refresh_inverse, "refresh_inverse", 8,
     "one updated learned model's adjugate and determinant"},
    {loop::ground_pixel, "ground_pixel", 9, "one decimated pixel's ground test"},
    {loop::horizon_row, "horizon_row", 9, "one adjacent-row difference of the row sums"},
    {loop::score_pixel, "score_pixel", 10, "one full-resolution pixel scored"},
    {loop::score_model, "score_model", 10, "one learned model tested against a pixel"},
};

constexpr bool loop_infos_in_order() {
    for (std::size_t i = 0; i < loop_count; ++i)
        if (static_cast<std::size_t>(loop_infos[i].id) != i) return false;
    return true;
}
static_assert(loop_infos_in_order(), "loop_infos must follow the order of `loop`");

constexpr const loop_info& info(loop l) {
    return loop_infos[static_cast<std::size_t>(l)];
}

} // namespace lnt
