#include "models/coproc/ac.hpp"

#include "models/dsp48e1/four12.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

constexpr dsp::simd_mode four12 = dsp::simd_mode::four12;

// Four 12-bit lanes into a 48-bit bus (lane 0 least significant).
uint64_t lanes(const int32_t (&v)[4]) {
    uint64_t bus = 0;
    for (unsigned i = 0; i < 4; ++i) bus |= dsp::bits(v[i], 12) << (12 * i);
    return bus;
}

// Slice 1: |d_R| + |d_G| + |d_B| as s_R C + B (D +- A), the signs chosen by the lanes' sign bits.
dsp::inputs l1_distance(int32_t dr, int32_t dg, int32_t db) {
    const bool nr = dr < 0, ng = dg < 0, nb = db < 0;
    dsp::inputs op;
    op.c = dsp::bits(dr, 48);
    op.d = uint32_t(dsp::bits(dg, 25));
    op.a = uint32_t(dsp::bits(db, 30));
    op.b = uint32_t(dsp::bits(ng ? -1 : 1, 18));
    op.inmode = dsp::inmode::d_en | (nb != ng ? dsp::inmode::sub : 0);
    op.opmode = dsp::opmode::m | dsp::opmode::z_c;
    op.alumode = nr ? dsp::alumode::minus_z_minus1 : dsp::alumode::add;
    op.carryin = nr; // -C + M + 1 - 1
    return op;
}

struct candidate {
    int32_t distance;
    unsigned index;
    uint64_t ready;
};
} // namespace

ac::ac(const sc_core::sc_module_name& name, const config::scope& params)
    : clustering_coprocessor(name, params, slice_attributes()) {}

std::vector<dsp48e1::attributes> ac::slice_attributes() {
    dsp::attributes simd;
    simd.use_mult = dsp::mult_usage::none;
    simd.use_simd = four12;
    dsp::attributes dist;
    dist.use_mult = dsp::mult_usage::multiply;
    dist.use_dport = true;
    return {simd, dist, simd};
}

void ac::on_word(const fsl_word& w) {
    if (w.control) {
        depth_ = open_call(w, state_ == state::idle, op_assign, "assign");
        entry_ = 0;
        out_word_ = 0;
        out_ready_ = 0;
        state_ = state::config;
        return;
    }
    switch (state_) {
    case state::idle:
        reject(w, "(no assign in progress)");
    case state::config:
        take_config(w.data);
        state_ = state::centroids;
        return;
    case state::centroids:
        if (take_centroid(w.data)) state_ = state::keys;
        return;
    case state::keys: {
        uint64_t last_sub = cycle();
        for (unsigned half = 0; half < 2 && entry_ < depth_; ++half) {
            uint64_t ready = 0;
            const unsigned c = assign((w.data >> (16 * half)) & 0xffff, cycle(), ready, last_sub);
            emit(c, ready);
        }
        busy_until(last_sub); // data_in is free once the last SUB has read it
        if (entry_ == depth_) state_ = state::idle;
        return;
    }
    }
}

unsigned ac::assign(uint32_t key, uint64_t at, uint64_t& ready, uint64_t& last_sub) {
    const uint64_t t_lanes = key_lanes(key);
    std::array<candidate, max_k> cand{};
    for (unsigned k = 0; k < centroids(); ++k) {
        uint64_t r0 = 0, r1 = 0;
        const dsp::outputs d = issue(sub, dsp::lanes_minus(t_lanes, centroid(k)), at, r0);
        last_sub = r0 - latency(sub);
        const dsp::outputs l = issue(
            l1, l1_distance(dsp::lane_of(d, 2), dsp::lane_of(d, 1), dsp::lane_of(d, 0)), r0, r1);
        cand[k] = {int32_t(l.p_signed()), k, r1};
    }
    // The tournament: pairs of neighbours, four a CMP operation; an odd last one passes.
    std::size_t n = centroids();
    while (n > 1) {
        const std::size_t pairs = n / 2;
        std::array<candidate, max_k> next{};
        for (std::size_t p0 = 0; p0 < pairs; p0 += 4) {
            const std::size_t np = std::min<std::size_t>(4, pairs - p0);
            int32_t first[4] = {0, 0, 0, 0}, second[4] = {0, 0, 0, 0};
            uint64_t when = 0;
            for (std::size_t j = 0; j < np; ++j) {
                const candidate& a = cand[2 * (p0 + j)];
                const candidate& b = cand[2 * (p0 + j) + 1];
                first[j] = a.distance;
                second[j] = b.distance;
                when = std::max({when, a.ready, b.ready});
            }
            uint64_t r2 = 0;
            const dsp::outputs o =
                issue(cmp, dsp::lanes_minus(lanes(second), lanes(first)), when, r2);
            for (std::size_t j = 0; j < np; ++j) {
                const bool second_nearer = dsp::lane_of(o, unsigned(j)) < 0;
                candidate win = cand[2 * (p0 + j) + (second_nearer ? 1 : 0)];
                win.ready = r2;
                next[p0 + j] = win;
            }
        }
        if (n % 2) next[pairs] = cand[n - 1];
        n = pairs + n % 2;
        cand = next;
    }
    ++entry_;
    ready = cand[0].ready;
    return cand[0].index;
}

void ac::emit(unsigned cluster, uint64_t ready) {
    const uint32_t i = (entry_ - 1) % entries_per_result;
    out_word_ |= uint32_t(cluster) << (4 * i);
    out_ready_ = std::max(out_ready_, ready);
    const bool last = entry_ == depth_;
    if (i + 1 < entries_per_result && !last) return;
    send(out_word_, last, out_ready_);
    out_word_ = 0;
    out_ready_ = 0;
}

} // namespace lnt::models::coproc
