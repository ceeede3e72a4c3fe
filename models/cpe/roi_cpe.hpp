// CPE1, V3's element for all the ROI work, S2-S8 (paper 5.3, Figures 18, 19, 21, 22): mean and
// variance of the ROI in M, the histogram by the two-array method, K-means, CMS, ACMS and
// DCMS, and the LUT. It reads the ROI through a timed port on M (port A; the CDMA fills port
// B) and keeps the histogram, the LUT and the statistics of the last valid ROI in its own
// BRAMs (`unit_bram`s, children of this element), so faults can hit them and the testbench
// reads them back.
//
// Each method is one stage's job: called by the controller with the cycle the job starts, it
// computes through the ports and slices and returns the cycle it ends (processing_element).
// Results are bit-exact with the golden kernels (src/lnt/kernels.hpp) on every input the spec
// allows.
#pragma once

#include "lnt/kernels.hpp"
#include "lnt/params.hpp"
#include "models/cpe/processing_element.hpp"
#include "models/memory/bram.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace lnt::models::cpe {

class roi_cpe : public processing_element {
  public:
    // Statistics memory layout (32-bit words): valid, mu'[3], sigma'^2[3], mu[3], var[3].
    static constexpr unsigned stats_words = 13;
    // `m`: the ROI memory (p.roi_pixels() RGB pixels from offset 0). Parameters under
    // `params` (the element's own, e.g. `v3.cpe1.*`); its memories are `<name>.hist_keys`,
    // `.hist_counts`, `.lut`, `.stats`.
    roi_cpe(const sc_core::sc_module_name& name, const config::scope& params, const lnt_params& p,
            memory& m);

    // S2: the ROI's mean and its histogram (keys and counts into the histogram memories,
    // entries in order of first appearance); `depth` entries, `probes` key comparisons.
    uint64_t mean_and_histogram(uint64_t start, rgb3& mu, uint32_t& depth, uint64_t& probes);
    // S3: the variance after the mean, mu and sigma^2 shifted; all stored in the statistics
    // memory with valid = 1.
    uint64_t variance(uint64_t start, const rgb3& mu, rgb3& var);
    // S4: the initial centroids from mu' in the statistics memory.
    uint64_t initial_centroids(uint64_t start, std::vector<rgb3>& c0);
    // S5: K-means over the histogram S2 left (`depth` entries).
    uint64_t kmeans(uint64_t start, const std::vector<rgb3>& c0, kmeans_result& km);
    // S6: the covariance matrix sums of the clusters.
    uint64_t covariance_sums(uint64_t start, const kmeans_result& km,
                             std::vector<training_model>& training);
    // S7: DCMS and ACMS of each training model.
    uint64_t invert(uint64_t start, std::vector<training_model>& training);
    // S8: the LUT in the LUT memory (variants/common/bsp.hpp's serialize_lut format, p.n slots)
    // matched, updated, added to, replaced or discarded.
    uint64_t update_lut(uint64_t start, const std::vector<training_model>& training,
                        lut_actions& actions);

    // The memories, for the controller (which sends the statistics and the LUT word by word
    // through `stats_port()` and `lut_port()`), the testbench and fault injection.
    unit_bram& hist_keys() { return *keys_; }
    unit_bram& hist_counts() { return *counts_; }
    unit_bram& lut() { return *lut_; }
    unit_bram& stats() { return *stats_; }
    bram_port& stats_port() { return *stats_port_; }
    bram_port& lut_port() { return *lut_port_; }

  private:
    lnt_params p_;
    std::unique_ptr<unit_bram> keys_, counts_, lut_, stats_;
    bram_port* stats_port_ = nullptr;
    bram_port* lut_port_ = nullptr;
};

} // namespace lnt::models::cpe
