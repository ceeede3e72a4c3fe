// The LNT kernels, stage by stage (lnt-algorithm.md S1-S10): the one source of arithmetic.
//
// Every kernel is a template on an execution context `Ctx` and memory views (exec.hpp). The
// golden model runs them on plain arrays with `free_ctx`; a variant runs the same code with a
// context that costs each named loop (loops.hpp) on its processing unit and views that go
// through the modelled memories. Trip counts therefore come from the data in both.
#pragma once

#include "lnt/exec.hpp"
#include "lnt/params.hpp"
#include "lnt/types.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace lnt {

// Reflect-101 border indexing: -1 -> 1, -2 -> 2, n -> n-2, n+1 -> n-3.
constexpr int clamp101(int i, int n) {
    return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i);
}

inline uint32_t key_bits(int shift) {
    return uint32_t(8 - shift);
}
inline uint32_t pack_key(uint32_t r, uint32_t g, uint32_t b, int shift) {
    const uint32_t bits = key_bits(shift);
    return (r << (2 * bits)) | (g << bits) | b;
}
inline rgb3 unpack_key(uint32_t key, int shift) {
    const uint32_t bits = key_bits(shift), m = (1u << bits) - 1;
    return {int32_t(key >> (2 * bits)), int32_t((key >> bits) & m), int32_t(key & m)};
}

// ---------------------------------------------------------------------------------------------
// S1: decimation. One decimated row from the five source rows 2i-2 .. 2i+2 (border rows
// already resolved by clamp101), `width` source pixels each; `vsum` is scratch of width*3.
template <class Ctx, class Row, class Scratch, class Out>
void decimate_row(Ctx& ctx, const Row (&rows)[5], int width, Scratch vsum, Out out) {
    const int elems = width * 3;
    for (int e = 0; e < elems; ++e) {
        const uint32_t centre = rows[2].load(e); // weight 6 = 4 + 2: one load, two taps
        const uint32_t s = uint32_t(rows[0].load(e)) + rows[4].load(e) +
                           ((uint32_t(rows[1].load(e)) + rows[3].load(e)) << 2) + (centre << 2) +
                           (centre << 1);
        vsum.store(e, uint16_t(s));
    }
    ctx.loop(loop::decimate_vertical, uint64_t(elems));
    const int out_w = width / 2;
    for (int j = 0; j < out_w; ++j) {
        const int x = 2 * j;
        const int xm2 = clamp101(x - 2, width), xm1 = clamp101(x - 1, width);
        const int xp1 = clamp101(x + 1, width), xp2 = clamp101(x + 2, width);
        for (int c = 0; c < 3; ++c) {
            const uint32_t v0 = vsum.load(xm2 * 3 + c), v1 = vsum.load(xm1 * 3 + c);
            const uint32_t v2 = vsum.load(x * 3 + c), v3 = vsum.load(xp1 * 3 + c);
            const uint32_t v4 = vsum.load(xp2 * 3 + c);
            const uint32_t s = v0 + v4 + ((v1 + v3) << 2) + (v2 << 2) + (v2 << 1);
            out.store(std::size_t(j) * 3 + c, uint8_t((s + 128) >> 8));
        }
    }
    ctx.loop(loop::decimate_horizontal, uint64_t(out_w) * 3);
}

// ---------------------------------------------------------------------------------------------
// S2: ROI sums (for the mean) over n interleaved RGB pixels.
template <class Ctx, class Px>
rgb3 roi_mean(Ctx& ctx, Px roi, int n, int log2_n) {
    uint32_t a[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) a[c] += roi.load(std::size_t(i) * 3 + c);
    ctx.loop(loop::roi_sum, uint64_t(n));
    return {int32_t(a[0] >> log2_n), int32_t(a[1] >> log2_n), int32_t(a[2] >> log2_n)};
}

// S2: sparse histogram by linear search (section 5.1.1). Keys/Counts are views of capacity n.
template <class Ctx, class Px, class Keys, class Counts>
void build_histogram(Ctx& ctx, Px roi, int n, int shift, Keys keys, Counts counts, uint32_t& depth,
                     uint64_t& probes) {
    depth = 0;
    probes = 0;
    uint64_t found = 0;
    for (int i = 0; i < n; ++i) {
        const uint32_t key = pack_key(uint32_t(roi.load(std::size_t(i) * 3)) >> shift,
                                      uint32_t(roi.load(std::size_t(i) * 3 + 1)) >> shift,
                                      uint32_t(roi.load(std::size_t(i) * 3 + 2)) >> shift, shift);
        uint32_t e = 0;
        while (e < depth && keys.load(e) != key) ++e;
        probes += (e < depth) ? e + 1 : depth;
        if (e < depth) {
            counts.store(e, counts.load(e) + 1);
            ++found;
        } else {
            keys.store(depth, key);
            counts.store(depth, 1);
            ++depth;
        }
    }
    ctx.loop(loop::hist_pixel, uint64_t(n));
    ctx.loop(loop::hist_probe, probes);
    ctx.loop(loop::hist_found, found);
    ctx.loop(loop::hist_new, uint64_t(n) - found);
}

// ---------------------------------------------------------------------------------------------
// S3: ROI variance around the 8-bit mean.
template <class Ctx, class Px>
rgb3 roi_variance(Ctx& ctx, Px roi, int n, int log2_n, const rgb3& mu) {
    uint64_t s[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            const int64_t d = int64_t(roi.load(std::size_t(i) * 3 + c)) - mu[c];
            s[c] += uint64_t(d * d);
        }
    ctx.loop(loop::roi_var, uint64_t(n) * 3);
    return {int32_t(s[0] >> log2_n), int32_t(s[1] >> log2_n), int32_t(s[2] >> log2_n)};
}

// S3: statistics in the perception sub-space (eq. 6-7 as written).
template <class Ctx>
void shift_stats(Ctx& ctx, const rgb3& mu, const rgb3& var, int shift, rgb3& mu_s, rgb3& var_s) {
    for (int c = 0; c < 3; ++c) {
        mu_s[c] = mu[c] >> shift;
        var_s[c] = var[c] >> shift;
    }
    ctx.loop(loop::shift_stats);
}

// ---------------------------------------------------------------------------------------------
// S4: initial centroids on the grey diagonal, the one nearest mu' (L1) replaced by mu'.
template <class Ctx>
std::vector<rgb3> initial_centroids(Ctx& ctx, int k, int levels, const rgb3& mu_s) {
    std::vector<rgb3> c(static_cast<std::size_t>(k));
    const int top = levels - 1;
    int best = 0;
    int32_t best_d = INT32_MAX;
    for (int i = 0; i < k; ++i) {
        const int32_t v = (2 * top * i + k - 1) / (2 * (k - 1));
        c[i] = {v, v, v};
        const int32_t d = std::abs(v - mu_s[0]) + std::abs(v - mu_s[1]) + std::abs(v - mu_s[2]);
        if (d < best_d) best_d = d, best = i;
    }
    c[std::size_t(best)] = mu_s;
    ctx.loop(loop::init_centroid, uint64_t(k));
    return c;
}

// ---------------------------------------------------------------------------------------------
// S5: K-means on the histogram entries (L1 assignment, count-weighted rounded update).
struct kmeans_result {
    std::vector<rgb3> centroids;
    std::vector<int64_t> weights; // W_k of the last update
    std::vector<uint8_t> assign;  // cluster of each histogram entry (last assignment)
    int iterations = 0;
    std::vector<std::vector<rgb3>> history; // centroids after each iteration's update
};

template <class Ctx, class Keys, class Counts>
kmeans_result kmeans(Ctx& ctx, Keys keys, Counts counts, uint32_t depth, int shift,
                     std::vector<rgb3> centroids, int max_iters) {
    const int k = int(centroids.size());
    kmeans_result r;
    r.assign.assign(depth, 0);
    r.weights.assign(std::size_t(k), 0);
    std::vector<int64_t> sums(std::size_t(k) * 3);
    for (int it = 0; it < max_iters; ++it) {
        ++r.iterations;
        for (uint32_t e = 0; e < depth; ++e) {
            const rgb3 t = unpack_key(keys.load(e), shift);
            int best = 0;
            int32_t best_d = INT32_MAX;
            for (int c = 0; c < k; ++c) {
                const int32_t d = std::abs(t[0] - centroids[c][0]) +
                                  std::abs(t[1] - centroids[c][1]) +
                                  std::abs(t[2] - centroids[c][2]);
                if (d < best_d) best_d = d, best = c;
            }
            r.assign[e] = uint8_t(best);
        }
        ctx.loop(loop::assign_entry, depth);
        ctx.loop(loop::assign_centroid, uint64_t(depth) * k);

        std::fill(r.weights.begin(), r.weights.end(), 0);
        std::fill(sums.begin(), sums.end(), 0);
        for (uint32_t e = 0; e < depth; ++e) {
            const rgb3 t = unpack_key(keys.load(e), shift);
            const int64_t n = counts.load(e);
            const int c = r.assign[e];
            r.weights[c] += n;
            for (int ch = 0; ch < 3; ++ch) sums[std::size_t(c) * 3 + ch] += n * t[ch];
        }
        ctx.loop(loop::accumulate_entry, depth);

        bool changed = false;
        for (int c = 0; c < k; ++c) {
            const int64_t w = r.weights[c];
            if (w == 0) continue;
            for (int ch = 0; ch < 3; ++ch) {
                const int32_t v = int32_t((sums[std::size_t(c) * 3 + ch] + (w >> 1)) / w);
                changed = changed || v != centroids[c][ch];
                centroids[c][ch] = v;
            }
        }
        ctx.loop(loop::update_cluster, uint64_t(k));
        r.history.push_back(centroids);
        if (!changed) break;
    }
    r.centroids = std::move(centroids);
    return r;
}

// ---------------------------------------------------------------------------------------------
// S6: covariance matrix sums per cluster, regularised (+W on the diagonal).
template <class Ctx, class Keys, class Counts>
std::vector<training_model> covariance_sums(Ctx& ctx, Keys keys, Counts counts, uint32_t depth,
                                            int shift, const kmeans_result& km) {
    const int k = int(km.centroids.size());
    std::vector<sym3> cms(static_cast<std::size_t>(k));
    for (uint32_t e = 0; e < depth; ++e) {
        const rgb3 t = unpack_key(keys.load(e), shift);
        const int64_t n = counts.load(e);
        const int c = km.assign[e];
        const int64_t d[3] = {t[0] - km.centroids[c][0], t[1] - km.centroids[c][1],
                              t[2] - km.centroids[c][2]};
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b) cms[c].e[sym_index(a, b)] += n * d[a] * d[b];
    }
    ctx.loop(loop::cms_entry, depth);
    std::vector<training_model> models;
    for (int c = 0; c < k; ++c) {
        const int64_t w = km.weights[c];
        if (w == 0) continue;
        for (int a = 0; a < 3; ++a) cms[c].e[sym_index(a, a)] += w;
        models.push_back(training_model{km.centroids[c], cms[c], w, {}, 0});
    }
    return models;
}

// ---------------------------------------------------------------------------------------------
// S7: adjugate and determinant, exact.
inline sym3 adjugate(const sym3& m) {
    const int64_t c00 = m.e[0], c01 = m.e[1], c02 = m.e[2], c11 = m.e[3], c12 = m.e[4],
                  c22 = m.e[5];
    sym3 a;
    a.e[0] = c11 * c22 - c12 * c12;
    a.e[1] = c02 * c12 - c01 * c22;
    a.e[2] = c01 * c12 - c02 * c11;
    a.e[3] = c00 * c22 - c02 * c02;
    a.e[4] = c01 * c02 - c00 * c12;
    a.e[5] = c00 * c11 - c01 * c01;
    return a;
}
inline i128 determinant(const sym3& m, const sym3& adj) {
    return i128(m.e[0]) * adj.e[0] + i128(m.e[1]) * adj.e[1] + i128(m.e[2]) * adj.e[2];
}

// S7 for each training model; S8 copies the result into a slot on addition or replacement.
template <class Ctx>
void invert_training_models(Ctx& ctx, std::vector<training_model>& models) {
    for (training_model& t : models) {
        t.acms = adjugate(t.cms);
        t.dcms = determinant(t.cms, t.acms);
    }
    ctx.loop(loop::invert_model, models.size());
}

// lhs <= th * rhs, exactly, also when th * rhs would not fit in 127 bits (then it holds).
inline bool le_scaled(i128 lhs, int64_t th, i128 rhs) {
    i128 scaled;
    if (mul_overflow(rhs, i128(th), &scaled)) return rhs > 0;
    return lhs <= scaled;
}

// ---------------------------------------------------------------------------------------------
// S8: LUT update (eq. 13-17, 23-28).

// Does training model t match learned model l (eq. 13 without division)?
inline bool models_match(const learned_model& l, const training_model& t, int64_t th_match) {
    sym3 s;
    for (int i = 0; i < 6; ++i) s.e[i] = l.cms.e[i] * t.w + t.cms.e[i] * l.w;
    // adj(S) and det(S) in 128 bits: entries of S reach ~2^41.
    const i128 s00 = s.e[0], s01 = s.e[1], s02 = s.e[2], s11 = s.e[3], s12 = s.e[4], s22 = s.e[5];
    const i128 a00 = s11 * s22 - s12 * s12, a01 = s02 * s12 - s01 * s22,
               a02 = s01 * s12 - s02 * s11, a11 = s00 * s22 - s02 * s02,
               a12 = s01 * s02 - s00 * s12, a22 = s00 * s11 - s01 * s01;
    const i128 det = s00 * a00 + s01 * a01 + s02 * a02;
    const i128 d0 = l.mu[0] - t.mu[0], d1 = l.mu[1] - t.mu[1], d2 = l.mu[2] - t.mu[2];
    const i128 q = d0 * (a00 * d0 + a01 * d1 + a02 * d2) + d1 * (a01 * d0 + a11 * d1 + a12 * d2) +
                   d2 * (a02 * d0 + a12 * d1 + a22 * d2);
    return le_scaled(i128(l.w) * t.w * q, th_match, det);
}

template <class Ctx>
lut_actions update_lut(Ctx& ctx, std::vector<learned_model>& lut,
                       const std::vector<training_model>& training, const lnt_params& p) {
    lut_actions act;
    std::vector<std::size_t> aside;
    for (std::size_t ti = 0; ti < training.size(); ++ti) {
        const training_model& t = training[ti];
        std::size_t slot = lut.size();
        for (std::size_t s = 0; s < lut.size() && slot == lut.size(); ++s) {
            ctx.loop(loop::slot_scan);
            if (!lut[s].used) continue;
            ctx.loop(loop::match_test);
            if (models_match(lut[s], t, p.th_match)) slot = s;
        }
        if (slot < lut.size()) {
            learned_model& l = lut[slot];
            const int64_t wsum = l.w + t.w;
            for (int c = 0; c < 3; ++c)
                l.mu[c] =
                    int32_t((int64_t(l.mu[c]) * l.w + int64_t(t.mu[c]) * t.w + (wsum >> 1)) / wsum);
            for (int i = 0; i < 6; ++i) l.cms.e[i] += t.cms.e[i];
            l.w = wsum;
            ctx.loop(loop::update_model);
            while (l.w > p.w_cap) {
                l.w >>= 1;
                for (auto& v : l.cms.e) v >>= 1;
                ++act.halvings;
                ctx.loop(loop::halve_model);
            }
            l.acms = adjugate(l.cms); // the slot changed: refresh its cached inverse (S8 step 4)
            l.dcms = determinant(l.cms, l.acms);
            ctx.loop(loop::refresh_inverse);
            ++act.updates;
            continue;
        }
        std::size_t empty = lut.size();
        for (std::size_t s = 0; s < lut.size() && empty == lut.size(); ++s) {
            ctx.loop(loop::slot_scan);
            if (!lut[s].used) empty = s;
        }
        if (empty < lut.size()) {
            lut[empty] = learned_model{true, t.mu, t.cms, t.w, t.acms, t.dcms};
            ++act.additions;
        } else {
            aside.push_back(ti);
        }
    }
    while (!aside.empty()) {
        std::size_t heaviest = 0;
        for (std::size_t i = 1; i < aside.size(); ++i)
            if (training[aside[i]].w > training[aside[heaviest]].w) heaviest = i;
        std::size_t lightest = 0;
        for (std::size_t s = 1; s < lut.size(); ++s)
            if (lut[s].w < lut[lightest].w) lightest = s;
        ctx.loop(loop::slot_scan, aside.size() + lut.size());
        const training_model& t = training[aside[heaviest]];
        if (lut[lightest].w < t.w) {
            lut[lightest] = learned_model{true, t.mu, t.cms, t.w, t.acms, t.dcms};
            ++act.replacements;
            aside.erase(aside.begin() + std::ptrdiff_t(heaviest));
        } else {
            act.discards += int(aside.size());
            aside.clear();
        }
    }
    return act;
}

// ---------------------------------------------------------------------------------------------
// S9: horizon detection. Ground-like test per decimated pixel; row sums; max adjacent drop.
template <class Ctx, class Px>
uint32_t nonground_row_sum(Ctx& ctx, Px row, int cols, int shift, const rgb3& mu_s,
                           const rgb3& var_s) {
    uint32_t sum = 0;
    for (int x = 0; x < cols; ++x) {
        bool ground = true;
        for (int c = 0; c < 3; ++c) {
            const int32_t d = int32_t(row.load(std::size_t(x) * 3 + c) >> shift) - mu_s[c];
            ground = ground && d * d <= var_s[c];
        }
        sum += ground ? 0 : 1;
    }
    ctx.loop(loop::ground_pixel, uint64_t(cols));
    return sum;
}

// h = argmax_r (S[r-1] - S[r]), lowest r on ties; 0 when no drop is positive. Each sum is
// loaded once: the previous row's is kept.
template <class Ctx, class Sums>
int horizon_from_row_sums(Ctx& ctx, Sums sums, int rows) {
    if (rows < 1) return 0;
    int best = 0;
    int64_t best_d = 0;
    int64_t previous = sums.load(0);
    for (int r = 1; r < rows; ++r) {
        const int64_t current = sums.load(std::size_t(r));
        const int64_t d = previous - current;
        if (d > best_d) best_d = d, best = r;
        previous = current;
    }
    ctx.loop(loop::horizon_row, uint64_t(rows - 1));
    return best;
}

// ---------------------------------------------------------------------------------------------
// S10: scoring. The occupied slots in slot order, tested until one accepts the pixel.
struct score_model {
    rgb3 mu{};
    int64_t w = 0;
    sym3 acms;
    i128 dcms = 0;
    bool operator==(const score_model& o) const {
        return mu == o.mu && w == o.w && acms == o.acms && dcms == o.dcms;
    }
    bool operator!=(const score_model& o) const { return !(*this == o); }
};
std::vector<score_model> scoring_models(const std::vector<learned_model>& lut);

// Whether a shifted colour is navigable; `tests` counts the models evaluated.
inline bool pixel_navigable(const std::vector<score_model>& models, const rgb3& p, int64_t th,
                            uint32_t& tests) {
    tests = 0;
    for (const score_model& m : models) {
        ++tests;
        const i128 d0 = p[0] - m.mu[0], d1 = p[1] - m.mu[1], d2 = p[2] - m.mu[2];
        const i128 q = d0 * (m.acms.e[0] * d0 + m.acms.e[1] * d1 + m.acms.e[2] * d2) +
                       d1 * (m.acms.e[1] * d0 + m.acms.e[3] * d1 + m.acms.e[4] * d2) +
                       d2 * (m.acms.e[2] * d0 + m.acms.e[4] * d1 + m.acms.e[5] * d2);
        if (le_scaled(q * m.w, th, m.dcms)) return true;
    }
    return false;
}

// Scores one full-resolution row (y >= 2h): mask bytes 255/0; returns the model tests made.
// `navigable(p, tests)` decides a shifted colour: pixel_navigable over the models, or a cache
// of its answers (it is a pure function of the colour and the models).
template <class Ctx, class Px, class Mask, class Navigable>
uint64_t score_row_with(Ctx& ctx, Px row, int width, int shift, Navigable&& navigable, Mask mask) {
    uint64_t tests = 0;
    for (int x = 0; x < width; ++x) {
        const rgb3 p{int32_t(row.load(std::size_t(x) * 3) >> shift),
                     int32_t(row.load(std::size_t(x) * 3 + 1) >> shift),
                     int32_t(row.load(std::size_t(x) * 3 + 2) >> shift)};
        uint32_t t = 0;
        mask.store(std::size_t(x), navigable(p, t) ? 255 : 0);
        tests += t;
    }
    ctx.loop(loop::score_pixel, uint64_t(width));
    ctx.loop(loop::score_model, tests);
    return tests;
}

template <class Ctx, class Px, class Mask>
uint64_t score_row(Ctx& ctx, Px row, int width, int shift, const std::vector<score_model>& models,
                   int64_t th, Mask mask) {
    return score_row_with(
        ctx, row, width, shift,
        [&](const rgb3& p, uint32_t& t) { return pixel_navigable(models, p, th, t); }, mask);
}

} // namespace lnt
