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
// allows. The datapaths, their schedules and parameters: models/README.md, "CPE1".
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
    // S8: the LUT in the LUT memory (lnt::serialize_lut's words, src/lnt/lut_words.hpp, p.n slots)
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

    // Histogram keys compared a cycle (parameter `hist.compare_rate`).
    unsigned compare_rate() const { return compare_rate_; }
    // Slices of the wide multiplier (S7, S8) and the cycles of one division (S5, S8).
    unsigned wide_slices() const { return unsigned(wide_.size()); }
    unsigned divide_cycles() const { return divide_cycles_; }

  private:
    // One level of the wide multiplier: products whose operands are ready at `at`, their
    // partial products issued round-robin on the wide slices; `ready` is the cycle the last
    // product's sum (a fabric adder after the slices) is usable.
    struct wide_level {
        uint64_t at = 0;
        uint64_t ready = 0;
        std::size_t next = 0;
    };
    // The product mod 2^128; `fits` (when given) says whether the exact product fits in
    // a signed 128-bit value.
    i128 wide_multiply(wide_level& lv, i128 a, unsigned a_limbs, i128 b, unsigned b_limbs,
                       bool* fits = nullptr);
    // S7's datapath on one matrix: adjugate, then determinant; returns the cycle both are ready.
    uint64_t adjugate_and_determinant(uint64_t at, const sym3& m, sym3& adj, i128& det);
    // S8's match test (eq. 13) of learned `l` against `t` through the wide multiplier.
    bool match_test(uint64_t at, const learned_model& l, const training_model& t, uint64_t& ready);
    // A division of the K-means and LUT updates (a sequential divider in the fabric).
    uint64_t divide(uint64_t at, int64_t num, int64_t den, int64_t& q) const;
    // Histogram entry e's key and count through their ports, the word read when the
    // entry stream reaches its first entry; returns the cycle both are available.
    uint64_t entry(uint64_t at, uint32_t e, uint32_t& key, uint32_t& count);
    // ROI pixel i from M through the word register (only words not yet read are read, from
    // `at`); returns the cycle its three bytes are available.
    uint64_t fetch_pixel(uint64_t i, uint64_t at, uint8_t (&px)[3]);

    lnt_params p_;
    std::unique_ptr<unit_bram> keys_, counts_, lut_, stats_;
    bram_port* stats_port_ = nullptr;
    bram_port* lut_port_ = nullptr;
    bram_port* m_port_ = nullptr;
    bram_port* keys_port_ = nullptr;
    bram_port* counts_port_ = nullptr;
    unsigned compare_rate_ = 2;
    unsigned divide_cycles_ = 8;
    unsigned min_tree_cycles_ = 0; // comparator tree of the K-means assignment
    uint32_t depth_ = 0;           // the histogram's depth register, set by S2
    uint64_t entry_key_ready_ = 0, entry_count_ready_ = 0; // the entry stream's last words
    uint64_t fetched_words_ = 0, pixel_ready_ = 0;         // M's word register
    std::size_t mean_[3] = {0, 0, 0};                      // S2: ONE48 accumulators, one a channel
    std::size_t var_sub_ = 0, var_macc_[3] = {0, 0, 0};    // S3: FOUR12 subtract, three MACC
    std::vector<std::size_t> kmeans_macc_;                 // S5: 3 a cluster (count x channel)
    std::size_t cms_sub_ = 0;                              // S6: FOUR12 subtract,
    std::size_t cms_prod_[6] = {0, 0, 0, 0, 0, 0};         // six products d_a d_b,
    std::vector<std::size_t> cms_macc_;                    // six count-weighted MACC a cluster
    std::vector<std::size_t> wide_;                        // S7, S8: the wide multiplier's slices
};

} // namespace lnt::models::cpe
