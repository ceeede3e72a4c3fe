// V2's S5 and S6 on PU1: the firmware that drives the AC and CMS co-processors
// (models/coproc/ac.hpp, cms.hpp) and returns exactly what V1's pu1_compute::kmeans and
// covariance_sums return (the golden kernels lnt::kmeans, lnt::covariance_sums).
//
// S5, each K-means iteration: one AC `assign` call (config, the K centroids, the keys two a
// word, read as words from the key array) streamed group by group of eight entries; after
// putting group g's keys the PU gets group g - 1's cluster word (so the co-processor holds at
// most two) and runs the update step's accumulation for those eight entries in software (W_k
// += n_i, sum_k += n_i t_i), as V1 does, storing the cluster word for S6. Then the rounded
// division per cluster, as V1 (lnt::loop::update_cluster), and the stop test.
// S6: one CMS `cms` call: config, centroids, then per group the cluster word S5 stored and the
// key and count arrays read as words (two entries a word each); then per cluster W_k, and its
// six regularised sums back. Clusters with W_k = 0 give no model (their zero sums are read and
// dropped).
#pragma once

#include "variants/common/processing_firmware.hpp"

#include <vector>

namespace lnt::variants::v2 {

class cluster_engine {
  public:
    // FSL ports of PU1 that AC and CMS are on (master p puts into the co-processor's
    // from_pu(), slave p gets from its to_pu()).
    cluster_engine(unsigned ac_port, unsigned cms_port);

    kmeans_result kmeans(pu_ctx& ctx, half_view keys, half_view counts, uint32_t depth, int shift,
                         std::vector<rgb3> c0, int max_iters);
    std::vector<training_model> covariance_sums(pu_ctx& ctx, half_view keys, half_view counts,
                                                uint32_t depth, int shift, const kmeans_result& km);

  private:
    unsigned ac_port_, cms_port_;
    std::vector<uint32_t> words_; // one burst of words to put, reused
};

} // namespace lnt::variants::v2
