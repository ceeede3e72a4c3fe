#include "models/coproc/cms.hpp"

#include "models/dsp48e1/four12.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

constexpr dsp::simd_mode four12 = dsp::simd_mode::four12;

// The unique entries' channels, in sym3 order [00, 01, 02, 11, 12, 22].
constexpr unsigned elem_a[cms::elements] = {0, 0, 0, 1, 1, 2};
constexpr unsigned elem_b[cms::elements] = {0, 1, 2, 1, 2, 2};
constexpr bool diagonal(unsigned e) {
    return elem_a[e] == elem_b[e];
}

dsp::inputs multiply(int64_t a, int64_t b, uint8_t z) {
    dsp::inputs op;
    op.a = uint32_t(dsp::bits(a, 30));
    op.b = uint32_t(dsp::bits(b, 18));
    op.opmode = dsp::opmode::m | z;
    op.alumode = dsp::alumode::add;
    return op;
}

constexpr unsigned no_cluster = cms::max_k;
} // namespace

cms::cms(const sc_core::sc_module_name& name, const config::scope& params)
    : clustering_coprocessor(name, params, slice_attributes()) {
    require_preg("the CMS co-processor's MACC slices");
}

std::vector<dsp48e1::attributes> cms::slice_attributes() {
    dsp::attributes simd;
    simd.use_mult = dsp::mult_usage::none;
    simd.use_simd = four12;
    std::vector<dsp::attributes> s{simd};
    s.resize(1 + 2 * elements, dsp::attributes{}); // ONE48, MULTIPLY
    return s;
}

void cms::on_word(const fsl_word& w) {
    if (w.control) {
        depth_ = open_call(w, state_ == state::idle, op_cms, "cms");
        entry_ = 0;
        pair_n_ = 0;
        readout_ = 0;
        for (auto& p : partial_) p.fill(0); // clear_reg
        for (auto& p : partial_ready_) p.fill(0);
        current_.fill(no_cluster);
        last_ready_.fill(0);
        state_ = state::config;
        return;
    }
    switch (state_) {
    case state::idle:
        reject(w, "(no cms in progress)");
    case state::config:
        take_config(w.data);
        state_ = state::centroids;
        return;
    case state::centroids:
        if (take_centroid(w.data)) state_ = state::clusters;
        return;
    case state::clusters:
        clusters_ = w.data;
        state_ = state::key;
        return;
    case state::key:
        key_word(w.data);
        return;
    case state::count:
        count_word(w.data);
        return;
    case state::weights:
        readout(w.data);
        return;
    }
}

void cms::key_word(uint32_t data) {
    pair_n_ = 0;
    uint64_t at = cycle();
    for (unsigned half = 0; half < 2 && entry_ < depth_; ++half) {
        const unsigned cluster = (clusters_ >> (4 * in_group())) & 0xf;
        if (cluster >= centroids())
            throw protocol_error(std::string(name()) + ": entry " + std::to_string(entry_) +
                                 " in cluster " + std::to_string(cluster) +
                                 " of K = " + std::to_string(centroids()));
        const uint32_t key = (data >> (16 * half)) & 0xffff;
        uint64_t ready = 0;
        const dsp::outputs d =
            issue(sub, dsp::lanes_minus(key_lanes(key), centroid(cluster)), at, ready);
        pending& p = pair_[pair_n_++];
        p.cluster = cluster;
        for (unsigned ch = 0; ch < 3; ++ch) p.d[ch] = dsp::lane_of(d, 2 - ch);
        p.ready = ready;
        at = ready - latency(sub); // its issue cycle
        ++entry_;
    }
    busy_until(at); // data_in is free once the last SUB has read it
    state_ = state::count;
}

void cms::count_word(uint32_t data) {
    for (unsigned i = 0; i < pair_n_; ++i) accumulate(pair_[i], (data >> (16 * i)) & 0xffff);
    if (entry_ == depth_)
        state_ = state::weights;
    else
        state_ = in_group() == 0 ? state::clusters : state::key;
}

void cms::accumulate(const pending& p, uint32_t n) {
    for (unsigned e = 0; e < elements; ++e) {
        uint64_t prod_ready = 0;
        const dsp::outputs pr =
            issue(prod(e), multiply(p.d[elem_a[e]], p.d[elem_b[e]], dsp::opmode::z_0), p.ready,
                  prod_ready);
        // The count is in its register from the cycle after its word was latched.
        uint64_t at = std::max(prod_ready, cycle());
        dsp::inputs op = multiply(pr.p_signed(), n, dsp::opmode::z_p);
        const std::size_t s = macc(e);
        if (current_[e] != p.cluster) {
            if (current_[e] != no_cluster) {
                partial_[current_[e]][e] = p_of(s);
                partial_ready_[current_[e]][e] = last_ready_[e];
            }
            op.opmode = dsp::opmode::m | dsp::opmode::z_c;
            op.c = partial_[p.cluster][e];
            at = std::max(at, partial_ready_[p.cluster][e]);
            current_[e] = p.cluster;
        }
        issue(s, op, at, last_ready_[e]);
    }
}

void cms::readout(uint32_t w) {
    if (w >= (1u << 24))
        throw protocol_error(std::string(name()) + ": weight " + std::to_string(w) +
                             " does not fit A[24:0]");
    const unsigned k = readout_++;
    if (k == 0) // the clusters in P go to their registers
        for (unsigned e = 0; e < elements; ++e) {
            if (current_[e] == no_cluster) continue;
            partial_[current_[e]][e] = p_of(macc(e));
            partial_ready_[current_[e]][e] = last_ready_[e];
            current_[e] = no_cluster;
        }
    uint64_t ready[elements];
    uint32_t result[elements];
    for (unsigned e = 0; e < elements; ++e) {
        dsp::inputs op = multiply(diagonal(e) ? int64_t(w) : 0, 1, dsp::opmode::z_c);
        op.c = partial_[k][e];
        const dsp::outputs o =
            issue(macc(e), op, std::max(cycle(), partial_ready_[k][e]), ready[e]);
        result[e] = uint32_t(o.p);
    }
    for (unsigned e = 0; e < elements; ++e)
        send(result[e], k + 1 == centroids() && e + 1 == elements, ready[e]);
    if (readout_ == centroids()) state_ = state::idle;
}

} // namespace lnt::models::coproc
