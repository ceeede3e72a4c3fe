// CPE1 (roi_cpe): S2-S8 on ROIs poked into M against the golden kernels (random, uniform,
// maximal-depth and extreme ROIs, a sequence of frames through the LUT), each job's cycles
// against the schedule in models/README.md ("CPE1") worked out here, faults planted in the
// histogram and LUT memories between stages, and bad parameters.
#include "lnt/kernels.hpp"
#include "lnt/lut_words.hpp"
#include "models/cpe/roi_cpe.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

using lnt::histogram;
using lnt::kmeans_result;
using lnt::learned_model;
using lnt::lut_actions;
using lnt::rgb3;
using lnt::training_model;
using lnt::models::dual_port_bram;
using lnt::models::cpe::roi_cpe;

namespace {

using roi_bytes = std::vector<uint8_t>;

struct bench {
    lnt::config::registry reg;
    lnt::lnt_params p;
    std::unique_ptr<dual_port_bram> m;
    std::unique_ptr<roi_cpe> cpe;
    explicit bench(const lnt::lnt_params& params = {},
                   std::initializer_list<std::pair<const char*, const char*>> sets = {})
        : p(params) {
        for (const auto& [k, v] : sets) reg.set(k, v, "test");
        m = std::make_unique<dual_port_bram>("m", lnt::config::scope(reg, "v3.m"));
        cpe = std::make_unique<roi_cpe>("cpe1", lnt::config::scope(reg, "v3.cpe1"), p, *m);
    }
};

// Everything the golden kernels make of one ROI, given the LUT before S8.
struct golden_frame {
    rgb3 mu{}, var{}, mu_s{}, var_s{};
    histogram h;
    std::vector<rgb3> c0;
    kmeans_result km;
    std::vector<training_model> training;
    lut_actions actions;
    std::vector<learned_model> lut;
};

golden_frame golden(const lnt::lnt_params& p, const roi_bytes& roi,
                    std::vector<learned_model> lut) {
    lnt::free_ctx ctx;
    golden_frame g;
    const int n = p.roi_pixels(), log2_n = p.roi_rows_log2 + p.roi_cols_log2;
    const lnt::direct_view<const uint8_t> px{roi.data()};
    g.mu = lnt::roi_mean(ctx, px, n, log2_n);
    g.h.keys.resize(std::size_t(n));
    g.h.counts.resize(std::size_t(n));
    lnt::build_histogram(ctx, px, n, p.shift, lnt::direct_view<uint32_t>{g.h.keys.data()},
                         lnt::direct_view<uint32_t>{g.h.counts.data()}, g.h.depth, g.h.probes);
    g.h.keys.resize(g.h.depth);
    g.h.counts.resize(g.h.depth);
    g.var = lnt::roi_variance(ctx, px, n, log2_n, g.mu);
    lnt::shift_stats(ctx, g.mu, g.var, p.shift, g.mu_s, g.var_s);
    g.c0 = lnt::initial_centroids(ctx, p.k, p.levels(), g.mu_s);
    g.km = lnt::kmeans(ctx, lnt::direct_view<const uint32_t>{g.h.keys.data()},
                       lnt::direct_view<const uint32_t>{g.h.counts.data()}, g.h.depth, p.shift,
                       g.c0, p.kmeans_max_iters);
    g.training = lnt::covariance_sums(ctx, lnt::direct_view<const uint32_t>{g.h.keys.data()},
                                      lnt::direct_view<const uint32_t>{g.h.counts.data()},
                                      g.h.depth, p.shift, g.km);
    lnt::invert_training_models(ctx, g.training);
    g.actions = lnt::update_lut(ctx, lut, g.training, p);
    g.lut = lut;
    return g;
}

// What the element makes of it, with each job's cycles.
struct cpe_frame {
    golden_frame r;
    uint64_t cycles[7] = {}; // S2 .. S8
};

cpe_frame run(bench& b, const roi_bytes& roi, uint64_t start = 0) {
    b.m->poke(0, roi.data(), roi.size());
    cpe_frame f;
    uint64_t t = start, e = 0;
    e = b.cpe->mean_and_histogram(t, f.r.mu, f.r.h.depth, f.r.h.probes);
    f.cycles[0] = e - t;
    t = e;
    e = b.cpe->variance(t, f.r.mu, f.r.var);
    f.cycles[1] = e - t;
    t = e;
    e = b.cpe->initial_centroids(t, f.r.c0);
    f.cycles[2] = e - t;
    t = e;
    e = b.cpe->kmeans(t, f.r.c0, f.r.km);
    f.cycles[3] = e - t;
    t = e;
    e = b.cpe->covariance_sums(t, f.r.km, f.r.training);
    f.cycles[4] = e - t;
    t = e;
    e = b.cpe->invert(t, f.r.training);
    f.cycles[5] = e - t;
    t = e;
    e = b.cpe->update_lut(t, f.r.training, f.r.actions);
    f.cycles[6] = e - t;
    return f;
}

std::vector<uint32_t> words_of(lnt::models::memory& mem, std::size_t n) {
    std::vector<uint32_t> w(n);
    mem.peek(0, w.data(), n * 4);
    return w;
}
std::vector<uint16_t> halves_of(lnt::models::memory& mem, std::size_t n) {
    std::vector<uint16_t> w(n);
    mem.peek(0, w.data(), n * 2);
    return w;
}

std::vector<learned_model> lut_in(bench& b) {
    return lnt::deserialize_lut(words_of(b.cpe->lut(), std::size_t(b.p.n) * lnt::lut_slot_words),
                                b.p.n);
}

void expect_same(const golden_frame& g, const cpe_frame& f, bench& b) {
    EXPECT_EQ(f.r.mu, g.mu);
    EXPECT_EQ(f.r.h.depth, g.h.depth);
    EXPECT_EQ(f.r.h.probes, g.h.probes);
    const auto keys = halves_of(b.cpe->hist_keys(), g.h.depth);
    const auto counts = halves_of(b.cpe->hist_counts(), g.h.depth);
    EXPECT_EQ(std::vector<uint32_t>(keys.begin(), keys.end()), g.h.keys);
    EXPECT_EQ(std::vector<uint32_t>(counts.begin(), counts.end()), g.h.counts);
    EXPECT_EQ(f.r.var, g.var);
    const auto stats = words_of(b.cpe->stats(), roi_cpe::stats_words);
    EXPECT_EQ(stats[0], 1u);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(int32_t(stats[1 + c]), g.mu_s[c]);
        EXPECT_EQ(int32_t(stats[4 + c]), g.var_s[c]);
        EXPECT_EQ(int32_t(stats[7 + c]), g.mu[c]);
        EXPECT_EQ(int32_t(stats[10 + c]), g.var[c]);
    }
    EXPECT_EQ(f.r.c0, g.c0);
    EXPECT_EQ(f.r.km.centroids, g.km.centroids);
    EXPECT_EQ(f.r.km.weights, g.km.weights);
    EXPECT_EQ(f.r.km.assign, g.km.assign);
    EXPECT_EQ(f.r.km.iterations, g.km.iterations);
    EXPECT_EQ(f.r.km.history, g.km.history);
    ASSERT_EQ(f.r.training.size(), g.training.size());
    for (std::size_t i = 0; i < g.training.size(); ++i) {
        EXPECT_EQ(f.r.training[i].mu, g.training[i].mu) << i;
        EXPECT_EQ(f.r.training[i].cms, g.training[i].cms) << i;
        EXPECT_EQ(f.r.training[i].w, g.training[i].w) << i;
        EXPECT_EQ(f.r.training[i].acms, g.training[i].acms) << i;
        EXPECT_TRUE(f.r.training[i].dcms == g.training[i].dcms) << i;
    }
    EXPECT_EQ(f.r.actions.updates, g.actions.updates);
    EXPECT_EQ(f.r.actions.additions, g.actions.additions);
    EXPECT_EQ(f.r.actions.replacements, g.actions.replacements);
    EXPECT_EQ(f.r.actions.discards, g.actions.discards);
    EXPECT_EQ(f.r.actions.halvings, g.actions.halvings);
    EXPECT_EQ(words_of(b.cpe->lut(), std::size_t(b.p.n) * lnt::lut_slot_words),
              lnt::serialize_lut(g.lut));
}

// A ROI of `clusters` colour blobs (normal around random centres, `spread` wide).
roi_bytes clustered_roi(const lnt::lnt_params& p, std::mt19937& rng, int clusters, double spread) {
    std::uniform_int_distribution<int> centre(0, 255), pick(0, clusters - 1);
    std::vector<std::array<int, 3>> centres(static_cast<std::size_t>(clusters));
    for (auto& c : centres)
        for (int& v : c) v = centre(rng);
    std::normal_distribution<double> noise(0, spread);
    roi_bytes roi(std::size_t(p.roi_pixels()) * 3);
    for (std::size_t i = 0; i < roi.size(); i += 3) {
        const auto& c = centres[std::size_t(pick(rng))];
        for (int ch = 0; ch < 3; ++ch)
            roi[i + ch] = uint8_t(std::clamp(int(c[ch] + noise(rng)), 0, 255));
    }
    return roi;
}

lnt::lnt_params small_roi() {
    lnt::lnt_params p;
    p.roi_rows_log2 = 4;
    p.roi_cols_log2 = 5; // 512 pixels
    return p;
}

TEST(RoiCpe, RandomRoisMatchTheGoldenKernels) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 4; ++trial) {
        bench b;
        const roi_bytes roi = clustered_roi(b.p, rng, 2 + trial, 6.0 + 10 * trial);
        const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
        const cpe_frame f = run(b, roi);
        SCOPED_TRACE(trial);
        expect_same(g, f, b);
    }
}

TEST(RoiCpe, UniformRandomBytesMatchTheGoldenKernels) {
    std::mt19937 rng(3);
    bench b(small_roi());
    roi_bytes roi(std::size_t(b.p.roi_pixels()) * 3);
    for (auto& v : roi) v = uint8_t(rng());
    const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
    const cpe_frame f = run(b, roi);
    expect_same(g, f, b);
}

TEST(RoiCpe, UniformRoiHasDepthOne) {
    bench b;
    const roi_bytes roi(std::size_t(b.p.roi_pixels()) * 3, 77);
    const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
    const cpe_frame f = run(b, roi);
    EXPECT_EQ(f.r.h.depth, 1u);
    expect_same(g, f, b);
}

// Every pixel its own key: depth = n, n (n - 1) / 2 probes.
roi_bytes distinct_keys_roi(const lnt::lnt_params& p) {
    roi_bytes roi;
    for (int i = 0; i < p.roi_pixels(); ++i) {
        const rgb3 c = lnt::unpack_key(uint32_t(i * 3 % (1 << 15)), p.shift);
        for (int ch = 0; ch < 3; ++ch) roi.push_back(uint8_t((c[ch] << p.shift) | (i & 7)));
    }
    return roi;
}

TEST(RoiCpe, MaximalDepthRoi) {
    bench b;
    const roi_bytes roi = distinct_keys_roi(b.p);
    const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
    const cpe_frame f = run(b, roi);
    const uint64_t n = uint64_t(b.p.roi_pixels());
    EXPECT_EQ(f.r.h.depth, n);
    EXPECT_EQ(f.r.h.probes, n * (n - 1) / 2);
    expect_same(g, f, b);
}

TEST(RoiCpe, ExtremeValues) {
    std::mt19937 rng(11);
    for (int pattern = 0; pattern < 3; ++pattern) {
        bench b(small_roi());
        roi_bytes roi(std::size_t(b.p.roi_pixels()) * 3);
        for (std::size_t i = 0; i < roi.size(); ++i)
            roi[i] = pattern == 0 ? 0 : pattern == 1 ? 255 : ((rng() & 1) ? 255 : 0);
        const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
        const cpe_frame f = run(b, roi);
        SCOPED_TRACE(pattern);
        expect_same(g, f, b);
    }
}

// Frames in sequence: the LUT carries over, in the element's memory and in the golden model.
TEST(RoiCpe, FrameSequenceEvolvesTheLut) {
    std::mt19937 rng(5);
    bench b(small_roi());
    std::vector<learned_model> lut(std::size_t(b.p.n));
    lut_actions total;
    uint64_t t = 0;
    roi_bytes previous;
    for (int frame = 0; frame < 16; ++frame) {
        // Every other frame repeats the last (updates); the others bring new colours.
        const roi_bytes roi = (frame % 2 && !previous.empty())
                                  ? previous
                                  : clustered_roi(b.p, rng, 2 + frame % 3, 3.0 + frame % 4);
        previous = roi;
        const golden_frame g = golden(b.p, roi, lut);
        const cpe_frame f = run(b, roi, t);
        t = b.cpe->last_end() + 5;
        SCOPED_TRACE(frame);
        expect_same(g, f, b);
        lut = g.lut;
        total.updates += f.r.actions.updates;
        total.additions += f.r.actions.additions;
        total.replacements += f.r.actions.replacements;
        total.discards += f.r.actions.discards;
    }
    EXPECT_GT(total.updates, 0);
    EXPECT_GT(total.additions, 0);
    EXPECT_GT(total.replacements, 0);
    EXPECT_GT(total.discards, 0);
}

// The match threshold at its extremes: th * det overflowing 127 bits (the test then holds for
// det > 0, as lnt::le_scaled says) and th = 0.
TEST(RoiCpe, MatchThresholdExtremes) {
    for (const int64_t th : {int64_t(0), int64_t(1) << 40, INT64_MAX}) {
        lnt::lnt_params p = small_roi();
        p.th_match = th;
        bench b(p);
        std::mt19937 rng(12);
        std::vector<learned_model> lut(std::size_t(p.n));
        for (int frame = 0; frame < 4; ++frame) {
            const roi_bytes roi = clustered_roi(p, rng, 3, 8.0);
            const golden_frame g = golden(p, roi, lut);
            const cpe_frame f = run(b, roi, b.cpe->last_end());
            SCOPED_TRACE(frame);
            expect_same(g, f, b);
            lut = g.lut;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Schedules (models/README.md "CPE1"), default parameters: ports 4 bytes wide with a 1-cycle
// read latency, compare rate 2, slice latencies 2 without the multiplier (AREG/BREG or CREG +
// PREG) and 3 with it (TF: DSP48E1 latency from registers), divider 8 cycles, 4 wide slices.
constexpr uint64_t lat = 1, add_lat = 2, mul_lat = 3, rate = 2, div_cycles = 8, wide = 4;

// S2: pixel i's fetch asks at the cycle the previous pixel's search began for the words of M it
// lacks (the word register keeps the last); its search starts when its bytes are there and the
// search unit is free; `groups` = found ? e / rate + 1 : ceil(depth / rate) reads, one a cycle,
// decided `lat` after the last; a found count is read then and written `lat` later; a new key
// and count are written at the decision.
uint64_t s2_schedule(const roi_bytes& roi, int shift, uint64_t keys_a_cycle = rate,
                     uint64_t lk = lat) {
    const uint64_t n = roi.size() / 3;
    std::vector<uint32_t> keys;
    uint64_t words_read = 0, word_ready = 0, request = 0, search_free = 0, end = 0;
    for (uint64_t i = 0; i < n; ++i) {
        const uint64_t last = (3 * i + 2) / 4;
        if (last + 1 > words_read) {
            const uint64_t from = std::max(words_read, (3 * i) / 4);
            word_ready = request + (last - from) + lat;
            words_read = last + 1;
        }
        const uint64_t s = std::max(word_ready, search_free);
        request = s;
        const uint32_t key = lnt::pack_key(roi[3 * i] >> shift, roi[3 * i + 1] >> shift,
                                           roi[3 * i + 2] >> shift, shift);
        const auto it = std::find(keys.begin(), keys.end(), key);
        const uint64_t depth = keys.size();
        const bool found = it != keys.end();
        const uint64_t e = uint64_t(it - keys.begin());
        const uint64_t groups =
            found ? e / keys_a_cycle + 1 : (depth + keys_a_cycle - 1) / keys_a_cycle;
        const uint64_t decided = groups ? s + groups - 1 + lk : s;
        if (found) {
            end = std::max(end, decided + lk + 1);
        } else {
            end = std::max(end, decided + 1);
            keys.push_back(key);
        }
        search_free = decided + 1;
        end = std::max(end, word_ready + add_lat); // the mean accumulators
    }
    return end;
}

TEST(RoiCpeSchedule, MeanAndHistogram) {
    std::mt19937 rng(9);
    for (int trial = 0; trial < 3; ++trial) {
        bench b(small_roi());
        const roi_bytes roi = trial == 0 ? roi_bytes(std::size_t(b.p.roi_pixels()) * 3, 200)
                                         : clustered_roi(b.p, rng, 3, 4.0 * trial);
        b.m->poke(0, roi.data(), roi.size());
        rgb3 mu;
        uint32_t depth = 0;
        uint64_t probes = 0;
        const uint64_t start = 100;
        const uint64_t end = b.cpe->mean_and_histogram(start, mu, depth, probes);
        EXPECT_EQ(end - start, s2_schedule(roi, b.p.shift)) << trial;
        if (trial == 0) { // uniform: a group and lat a pixel, the first fetch, the last write
            const uint64_t n = uint64_t(b.p.roi_pixels());
            EXPECT_EQ(end - start, 2 * n + 1);
            // Ports m, keys, counts: each M word once; a key read a pixel after the first and
            // the first key's write; the first count's write, a read and a write a pixel after.
            EXPECT_EQ(b.cpe->port(0).accesses(), 3 * n / 4);
            EXPECT_EQ(b.cpe->port(1).accesses(), (n - 1) + 1);
            EXPECT_EQ(b.cpe->port(2).accesses(), 1 + 2 * (n - 1));
        }
        for (std::size_t i = 0; i < b.cpe->port_count(); ++i)
            EXPECT_EQ(b.cpe->port(i).delayed_cycles(), 0u) << b.cpe->port(i).name();
    }
}

// Other compare rates and histogram port latencies: the same schedule with their values.
TEST(RoiCpeSchedule, HistogramRateAndLatency) {
    std::mt19937 rng(10);
    const roi_bytes roi = clustered_roi(small_roi(), rng, 4, 6.0);
    uint64_t cycles[3] = {};
    const char* rates[3] = {"1", "2", "4"};
    for (int i = 0; i < 3; ++i) {
        bench b(small_roi(), {{"v3.cpe1.hist.compare_rate", rates[i]},
                              {"v3.cpe1.port.keys.width_bytes", "8"},
                              {"v3.cpe1.port.keys.latency_cycles", "2"},
                              {"v3.cpe1.port.counts.latency_cycles", "2"}});
        b.m->poke(0, roi.data(), roi.size());
        rgb3 mu;
        uint32_t depth = 0;
        uint64_t probes = 0;
        cycles[i] = b.cpe->mean_and_histogram(0, mu, depth, probes);
        EXPECT_EQ(cycles[i], s2_schedule(roi, b.p.shift, uint64_t(1) << i, 2)) << rates[i];
    }
    EXPECT_GT(cycles[0], cycles[1]);
    EXPECT_GT(cycles[1], cycles[2]);
}

TEST(RoiCpeSchedule, VarianceAndCentroids) {
    bench b;
    std::mt19937 rng(1);
    const roi_bytes roi = clustered_roi(b.p, rng, 3, 9.0);
    const cpe_frame f = run(b, roi);
    const uint64_t n = uint64_t(b.p.roi_pixels());
    // A pixel a cycle from lat, the subtract and a MACC, then the 13 statistics words.
    EXPECT_EQ(f.cycles[1], lat + (n - 1) + add_lat + mul_lat + roi_cpe::stats_words);
    // S2 and S3 each read M's 3n/4 words once; S3 writes 13 statistics words, S4 reads 3.
    EXPECT_EQ(b.cpe->port(0).accesses(), 2 * (3 * n / 4));
    EXPECT_EQ(b.cpe->port(4).accesses(), roi_cpe::stats_words + 3);
    // mu' (3 words), the distance units, the comparator tree of K = 3 (2 levels).
    EXPECT_EQ(f.cycles[2], 3 - 1 + lat + 1 + 2);
}

TEST(RoiCpeSchedule, KmeansAndCms) {
    bench b;
    std::mt19937 rng(2);
    const roi_bytes roi = clustered_roi(b.p, rng, 3, 5.0);
    const cpe_frame f = run(b, roi);
    const golden_frame g = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
    const uint64_t depth = g.h.depth;
    ASSERT_GT(depth, 0u);
    // Each iteration: an entry a cycle from lat, the distance cycle, the tree (2), a MACC; then
    // three divisions for each cluster its assignment left non-empty.
    uint64_t expected = 0;
    for (int it = 0; it < g.km.iterations; ++it) {
        lnt::free_ctx ctx;
        const kmeans_result upto =
            lnt::kmeans(ctx, lnt::direct_view<const uint32_t>{g.h.keys.data()},
                        lnt::direct_view<const uint32_t>{g.h.counts.data()}, g.h.depth, b.p.shift,
                        g.c0, it + 1);
        const auto nonempty = uint64_t(
            std::count_if(upto.weights.begin(), upto.weights.end(), [](int64_t w) { return w; }));
        expected += lat + (depth - 1) + 1 + 2 + mul_lat + 3 * nonempty * div_cycles;
    }
    EXPECT_EQ(f.cycles[3], expected);
    // CMS: an entry a cycle from lat, subtract, product, MACC; the last cluster's W a cycle on.
    EXPECT_EQ(f.cycles[4], lat + (depth - 1) + add_lat + mul_lat + mul_lat + 1);
}

// A level of the wide multiplier: `partials` on `wide` slices round-robin, the slice latency,
// the adder.
constexpr uint64_t level(uint64_t partials) {
    return (partials + wide - 1) / wide + mul_lat;
}

TEST(RoiCpeSchedule, InvertAndFirstLutFrame) {
    bench b;
    std::mt19937 rng(4);
    const roi_bytes roi = clustered_roi(b.p, rng, 3, 5.0);
    const cpe_frame f = run(b, roi);
    const uint64_t models = f.r.training.size();
    ASSERT_GT(models, 0u);
    // S7 per model: 12 adjugate products then 3 determinant products, 3 x 4 partials each.
    EXPECT_EQ(f.cycles[5], models * (level(12 * 12) + level(3 * 12)));
    // S8 on an empty LUT with distinct models: model i scans slots 0 .. i - 1 (used word,
    // 5 + 12 field words, the match test's five levels and the comparison) and the rest
    // (a used word each), the priority encoder, then writes its 34 words.
    ASSERT_EQ(f.r.actions.additions, int(models));
    const uint64_t match = level(6 * 2 * 12) + level(12 * 12) + level(3 * 24 + 9 * 12) +
                           level(3 * 12 + 12 + 24) + level(48) + 1;
    uint64_t expected = 0;
    for (uint64_t i = 0; i < models; ++i)
        expected += i * (lat + 17 + match) + (uint64_t(b.p.n) - i) * lat + 1 + 34;
    EXPECT_EQ(f.cycles[6], expected);
}

// A uniform ROI twice: one model, added, then matched in slot 0 and updated (weight 2n, no
// halving below w_cap): the used word, the fields, the match test, six 2 x 4-limb products,
// three divisions, S7's two levels, the 33 words from mu on written back.
TEST(RoiCpeSchedule, LutUpdate) {
    bench b;
    const roi_bytes roi(std::size_t(b.p.roi_pixels()) * 3, 120);
    const cpe_frame first = run(b, roi);
    ASSERT_EQ(first.r.training.size(), 1u);
    ASSERT_EQ(first.r.actions.additions, 1);
    EXPECT_EQ(first.cycles[6], uint64_t(b.p.n) * lat + 1 + 34);
    const cpe_frame second = run(b, roi, b.cpe->last_end());
    ASSERT_EQ(second.r.actions.updates, 1);
    ASSERT_LE(2 * b.p.roi_pixels(), b.p.w_cap);
    const uint64_t match = level(6 * 2 * 12) + level(12 * 12) + level(3 * 24 + 9 * 12) +
                           level(3 * 12 + 12 + 24) + level(48) + 1;
    EXPECT_EQ(second.cycles[6], lat + 17 + match + level(6 * 8) + 3 * div_cycles + level(12 * 12) +
                                    level(3 * 12) + 33);
}

// A full LUT of tight black models that match nothing: the uniform ROI's model scans every
// slot, is set aside, then replaces the lightest slot (weights 100) or is discarded (weights
// above its own): after the scan and the encoder, the slots' weights (2 words each) into the
// comparator, then a replacement's 34 words.
TEST(RoiCpeSchedule, LutReplacementAndDiscard) {
    for (const int64_t slot_w : {int64_t(100), int64_t(1) << 20}) {
        bench b;
        std::vector<learned_model> lut(std::size_t(b.p.n));
        for (std::size_t s = 0; s < lut.size(); ++s) {
            learned_model& l = lut[s];
            l.used = true;
            l.mu = {int32_t(s), 0, 0};
            l.w = slot_w + int64_t(s);
            l.cms.e = {l.w, 0, 0, l.w, 0, l.w};
            l.acms = lnt::adjugate(l.cms);
            l.dcms = lnt::determinant(l.cms, l.acms);
        }
        const std::vector<uint32_t> words = lnt::serialize_lut(lut);
        b.cpe->lut().poke(0, words.data(), words.size() * 4);
        const roi_bytes roi(std::size_t(b.p.roi_pixels()) * 3, 200);
        const golden_frame g = golden(b.p, roi, lut);
        const cpe_frame f = run(b, roi);
        expect_same(g, f, b);
        const bool replaced = slot_w < b.p.roi_pixels();
        EXPECT_EQ(f.r.actions.replacements, replaced ? 1 : 0);
        EXPECT_EQ(f.r.actions.discards, replaced ? 0 : 1);
        const uint64_t match = level(6 * 2 * 12) + level(12 * 12) + level(3 * 24 + 9 * 12) +
                               level(3 * 12 + 12 + 24) + level(48) + 1;
        const auto n = uint64_t(b.p.n);
        EXPECT_EQ(f.cycles[6], n * (lat + 17 + match) + 1 + 2 * n + lat + (replaced ? 34 : 0));
    }
}

// ---------------------------------------------------------------------------------------------
// Faults between stages.
TEST(RoiCpeFaults, HistogramCountChangesKmeans) {
    bench b;
    std::mt19937 rng(6);
    const roi_bytes roi = clustered_roi(b.p, rng, 3, 5.0);
    const golden_frame clean = golden(b.p, roi, std::vector<learned_model>(std::size_t(b.p.n)));
    b.m->poke(0, roi.data(), roi.size());
    rgb3 mu, var;
    uint32_t depth = 0;
    uint64_t probes = 0;
    uint64_t t = b.cpe->mean_and_histogram(0, mu, depth, probes);
    t = b.cpe->variance(t, mu, var);
    std::vector<rgb3> c0;
    t = b.cpe->initial_centroids(t, c0);
    // The last entry's count becomes 60000: the centroids move towards its colour.
    const uint16_t fault = 60000;
    b.cpe->hist_counts().poke(2 * (depth - 1), &fault, 2);
    kmeans_result km;
    t = b.cpe->kmeans(t, c0, km);
    histogram h = clean.h;
    h.counts[depth - 1] = fault;
    lnt::free_ctx ctx;
    const kmeans_result expected = lnt::kmeans(ctx, lnt::direct_view<const uint32_t>{h.keys.data()},
                                               lnt::direct_view<const uint32_t>{h.counts.data()},
                                               depth, b.p.shift, c0, b.p.kmeans_max_iters);
    EXPECT_EQ(km.centroids, expected.centroids);
    EXPECT_EQ(km.weights, expected.weights);
    EXPECT_NE(km.weights, clean.km.weights);
    // A key fault: S6 reads the faulty key back.
    const uint16_t key_fault = uint16_t(h.keys[0] ^ 0x4210);
    b.cpe->hist_keys().poke(0, &key_fault, 2);
    std::vector<training_model> training;
    b.cpe->covariance_sums(t, km, training);
    h.keys[0] = key_fault;
    const auto expected_training = lnt::covariance_sums(
        ctx, lnt::direct_view<const uint32_t>{h.keys.data()},
        lnt::direct_view<const uint32_t>{h.counts.data()}, depth, b.p.shift, km);
    ASSERT_EQ(training.size(), expected_training.size());
    for (std::size_t i = 0; i < training.size(); ++i)
        EXPECT_EQ(training[i].cms, expected_training[i].cms) << i;
}

TEST(RoiCpeFaults, LutWordChangesTheUpdate) {
    bench b(small_roi());
    std::mt19937 rng(8);
    const roi_bytes roi = clustered_roi(b.p, rng, 3, 4.0);
    const cpe_frame first = run(b, roi);
    ASSERT_GT(first.r.actions.additions, 0);
    // Slot 0's mean red channel is moved far away: the repeated frame no longer matches it.
    std::vector<learned_model> lut = lut_in(b);
    const uint32_t far = uint32_t(lut[0].mu[0] > 15 ? 0 : 31);
    b.cpe->lut().poke(4, &far, 4);
    std::vector<learned_model> faulty = lut_in(b);
    const golden_frame clean = golden(b.p, roi, lut);
    const golden_frame expected = golden(b.p, roi, faulty);
    const cpe_frame second = run(b, roi, b.cpe->last_end());
    EXPECT_EQ(second.r.actions.updates, expected.actions.updates);
    EXPECT_EQ(second.r.actions.additions, expected.actions.additions);
    EXPECT_EQ(words_of(b.cpe->lut(), std::size_t(b.p.n) * lnt::lut_slot_words),
              lnt::serialize_lut(expected.lut));
    EXPECT_NE(lnt::serialize_lut(expected.lut), lnt::serialize_lut(clean.lut));
}

// ---------------------------------------------------------------------------------------------
// Bad parameters.
void expect_error(std::initializer_list<std::pair<const char*, const char*>> sets,
                  const lnt::lnt_params& p, const std::string& key) {
    try {
        bench b(p, sets);
        ADD_FAILURE() << "no error for " << key;
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
}

TEST(RoiCpeParameters, BadValuesNameTheKey) {
    const lnt::lnt_params p;
    expect_error({{"v3.cpe1.hist.compare_rate", "3"}}, p, "v3.cpe1.hist.compare_rate");
    expect_error({{"v3.cpe1.hist.compare_rate", "4"}}, p, "v3.cpe1.hist.compare_rate");
    expect_error({{"v3.cpe1.hist.compare_rate", "0"}}, p, "v3.cpe1.hist.compare_rate");
    expect_error({{"v3.cpe1.port.keys.width_bytes", "1"}}, p, "v3.cpe1.port.keys.width_bytes");
    expect_error({{"v3.cpe1.divider.cycles", "0"}}, p, "v3.cpe1.divider.cycles");
    expect_error({{"v3.cpe1.wide.slices", "40"}}, p, "v3.cpe1.wide.slices");
    expect_error({{"v3.cpe1.dsp.preg", "0"}}, p, "v3.cpe1.dsp.preg = 0");
    lnt::lnt_params shallow = p;
    shallow.shift = 2;
    expect_error({}, shallow, "lnt.shift");
    expect_error({{"v3.cpe1.lut.size_bytes", "100"}}, p, "v3.cpe1.lut.size_bytes");
    // A wider keys port allows 4 keys a cycle.
    bench b(p, {{"v3.cpe1.hist.compare_rate", "4"}, {"v3.cpe1.port.keys.width_bytes", "8"}});
    EXPECT_EQ(b.cpe->compare_rate(), 4u);
}

} // namespace
