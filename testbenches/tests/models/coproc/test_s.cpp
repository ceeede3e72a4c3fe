// S: S10's verdicts against eq. 25 computed here with __int128 (lnt-algorithm.md S10) for
// random and extreme models and pixels, and its cycles against the schedule written in s.hpp,
// worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/s.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

using lnt::models::coproc::scorer;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

__extension__ typedef __int128 i128;
using rgb = std::array<int32_t, 3>;

struct model {
    rgb mu{};
    std::array<int64_t, 6> acms{}; // 00 01 02 11 12 22
    int64_t w = 1;
    i128 dcms = 0;
};

i128 form(const model& m, const rgb& p) {
    const i128 d0 = p[0] - m.mu[0], d1 = p[1] - m.mu[1], d2 = p[2] - m.mu[2];
    const auto& a = m.acms;
    return d0 * (a[0] * d0 + a[1] * d1 + a[2] * d2) + d1 * (a[1] * d0 + a[3] * d1 + a[4] * d2) +
           d2 * (a[2] * d0 + a[4] * d1 + a[5] * d2);
}

// Eq. 25: W q <= th DCMS, exactly; th > 0 here, so a product beyond 127 bits has DCMS's sign.
bool navigable(const std::vector<model>& models, const rgb& p, int64_t th) {
    for (const model& m : models) {
        i128 rhs;
        if (__builtin_mul_overflow(m.dcms, i128(th), &rhs)) {
            if (m.dcms > 0) return true;
            continue;
        }
        if (form(m, p) * m.w <= rhs) return true;
    }
    return false;
}

// The PU's part (spec S10's allowance): bound = floor(th DCMS / W), clamped to +-2^68, and
// K = -(bound + 1) into the 16 words of s.hpp.
void add_models(std::vector<scripted_word>& s, const std::vector<model>& models, int64_t th,
                int shift) {
    s.push_back(
        lnt::test::command(scorer::op_load_models, uint32_t(models.size()) | uint32_t(shift) << 8));
    const i128 limit = i128(1) << 68;
    for (const model& m : models) {
        i128 bound, x;
        if (__builtin_mul_overflow(m.dcms, i128(th), &x)) {
            bound = m.dcms > 0 ? limit : -limit;
        } else {
            bound = x / m.w;
            if (x % m.w != 0 && x < 0) --bound;
            bound = bound > limit ? limit : bound < -limit ? -limit : bound;
        }
        const i128 k = -(bound + 1);
        s.push_back(
            lnt::test::data(uint32_t(m.mu[0]) | uint32_t(m.mu[1]) << 8 | uint32_t(m.mu[2]) << 16));
        for (int64_t a : m.acms) {
            s.push_back(lnt::test::data(uint32_t(a & 0xffffff)));
            s.push_back(lnt::test::data(uint32_t(a >> 24)));
        }
        const int64_t k_hi = int64_t(k >> 24);
        s.push_back(lnt::test::data(uint32_t(k & 0xffffff)));
        s.push_back(lnt::test::data(uint32_t(k_hi)));
        s.push_back(lnt::test::data(uint32_t(k_hi >> 32) & 0xffff));
    }
}

// A score_row call: the command and the row's bytes four a word, `spacing` cycles apart.
void add_row(std::vector<scripted_word>& s, const std::vector<uint8_t>& row, uint64_t spacing,
             uint64_t start = 0) {
    s.push_back(lnt::test::command(scorer::op_score_row, uint32_t(row.size() / 3), start));
    uint64_t at = start;
    for (std::size_t i = 0; i < row.size(); i += 4) {
        uint32_t word = 0;
        for (std::size_t k = 0; k < 4 && i + k < row.size(); ++k)
            word |= uint32_t(row[i + k]) << (8 * k);
        at += spacing;
        s.push_back(lnt::test::data(word, spacing ? at : 0));
    }
}

std::vector<uint8_t> expected_mask(const std::vector<model>& models, int64_t th, int shift,
                                   const std::vector<uint8_t>& row) {
    std::vector<uint8_t> mask;
    for (std::size_t x = 0; x < row.size() / 3; ++x) {
        const rgb p{row[3 * x] >> shift, row[3 * x + 1] >> shift, row[3 * x + 2] >> shift};
        mask.push_back(navigable(models, p, th) ? 255 : 0);
    }
    while (mask.size() % 4) mask.push_back(0);
    return mask;
}

std::vector<uint8_t> unpack(const lnt::test::coproc_run& r, std::size_t from = 0,
                            std::size_t count = ~std::size_t(0)) {
    std::vector<uint8_t> out;
    for (std::size_t i = from; i < r.results.size() && i - from < count; ++i)
        for (int k = 0; k < 4; ++k) out.push_back(uint8_t(r.results[i].word.data >> (8 * k)));
    return out;
}

std::vector<uint8_t> random_row(std::size_t n, std::mt19937& rng) {
    std::vector<uint8_t> row(n * 3);
    for (auto& v : row) v = uint8_t(rng());
    return row;
}

// A learned-model-like model: CMS = sum of weighted outer products + W I (S6), ACMS = adj,
// DCMS = det (S7), in 5-bit units.
model learned(std::mt19937& rng) {
    model m;
    for (auto& c : m.mu) c = int32_t(rng() % 32);
    i128 cms[3][3] = {};
    int64_t w = 0;
    for (int i = 0; i < 40; ++i) {
        const int64_t n = 1 + int64_t(rng() % 400);
        int64_t d[3];
        for (auto& v : d) v = int64_t(rng() % 13) - 6;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) cms[a][b] += n * d[a] * d[b];
        w += n;
    }
    for (int a = 0; a < 3; ++a) cms[a][a] += w;
    m.w = w;
    const auto minor = [&](int r0, int r1, int c0, int c1) {
        return cms[r0][c0] * cms[r1][c1] - cms[r0][c1] * cms[r1][c0];
    };
    const i128 a00 = minor(1, 2, 1, 2), a01 = -minor(0, 2, 1, 2), a02 = minor(0, 1, 1, 2),
               a11 = minor(0, 2, 0, 2), a12 = -minor(0, 1, 0, 2), a22 = minor(0, 1, 0, 1);
    m.acms = {int64_t(a00), int64_t(a01), int64_t(a02), int64_t(a11), int64_t(a12), int64_t(a22)};
    m.dcms = cms[0][0] * a00 + cms[0][1] * a01 + cms[0][2] * a02;
    return m;
}

// A model with random entries anywhere in the spec's range, and a DCMS that puts the bound
// near q of a random colour, so both verdicts and ties occur.
model wild(std::mt19937_64& rng, int64_t th, rgb& p) {
    model m;
    for (auto& c : m.mu) c = int32_t(rng() % 32);
    for (auto& a : m.acms) a = int64_t(rng() % (uint64_t(1) << 48)) - (int64_t(1) << 47);
    m.w = 1 + int64_t(rng() % 32768);
    p = {int32_t(rng() % 32), int32_t(rng() % 32), int32_t(rng() % 32)};
    const i128 target = form(m, p) * m.w;
    m.dcms = target / th + i128(int64_t(rng() % 5) - 2);
    return m;
}

TEST(s, learned_models_match_the_spec_on_random_rows) {
    coproc_registry reg;
    scorer cp("s", reg.scope());
    std::mt19937 rng(3);
    std::vector<scripted_word> s;
    std::vector<uint8_t> want;
    std::size_t results = 0;
    // Operations per slice of the two pipes (D, E, L, H each): model k runs on pipe k % 2,
    // 1 + 6 + 6 + 7 operations a pixel.
    std::vector<uint64_t> ops(8, 0);
    // One to six models, each set replacing the last; th 9 (the default) and 1.
    for (std::size_t m = 1; m <= 6; ++m) {
        for (std::size_t k = 0; k < m; ++k)
            for (const auto& [slice, n] : {std::pair{0, 1}, {1, 6}, {2, 6}, {3, 7}})
                ops[(k % 2) * 4 + std::size_t(slice)] += uint64_t(n) * 2 * 20;
        std::vector<model> models;
        for (std::size_t i = 0; i < m; ++i) models.push_back(learned(rng));
        const int64_t th = m % 2 ? 9 : 1;
        add_models(s, models, th, 3);
        for (int r = 0; r < 2; ++r) {
            // Colours near the models' means, so that both verdicts occur.
            std::vector<uint8_t> row;
            for (int x = 0; x < 20; ++x) {
                const model& near = models[rng() % m];
                for (int c = 0; c < 3; ++c) {
                    const int v = std::clamp(near.mu[std::size_t(c)] + int(rng() % 9) - 4, 0, 31);
                    row.push_back(uint8_t(v << 3 | (rng() & 7)));
                }
            }
            add_row(s, row, 0);
            const auto e = expected_mask(models, th, 3, row);
            want.insert(want.end(), e.begin(), e.end());
            results += 5;
        }
    }
    const auto run = lnt::test::drive(cp, s, results);
    EXPECT_EQ(unpack(run), want);
    std::size_t navigable = 0;
    for (uint8_t v : want) navigable += v != 0;
    EXPECT_GT(navigable, 0u);
    EXPECT_LT(navigable, want.size());
    for (std::size_t i = 0; i < run.results.size(); ++i)
        EXPECT_EQ(run.results[i].word.control, i % 5 == 4) << i;
    EXPECT_EQ(cp.calls(), 12u);
    ASSERT_EQ(cp.slice_count(), 8u);
    for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(cp.slice_ops(k), ops[k]) << "slice " << k;
}

TEST(s, wide_random_models_and_every_colour_match_the_spec) {
    // Entries anywhere in +-2^47, bounds near q (ties within +-2): every 5-bit colour of a
    // cube corner region, six models on three pipes.
    coproc_registry reg({{"cp.pipes", "3"}});
    scorer cp("s", reg.scope());
    EXPECT_EQ(cp.pipes(), 3u);
    EXPECT_EQ(cp.slice_count(), 12u);
    std::mt19937_64 rng(17);
    const int64_t th = 9;
    std::vector<scripted_word> s;
    std::vector<uint8_t> want;
    std::size_t results = 0;
    std::vector<uint8_t> row;
    std::vector<model> models;
    const auto flush = [&] {
        add_row(s, row, 0);
        const auto e = expected_mask(models, th, 3, row);
        want.insert(want.end(), e.begin(), e.end());
        results += (row.size() / 3 + 3) / 4;
        row.clear();
    };
    // Sets of six models, each scored on the colours near its ties (the colours that set the
    // bounds, and their neighbours).
    for (int set = 0; set < 20; ++set) {
        models.clear();
        std::vector<rgb> targets;
        for (int i = 0; i < 6; ++i) {
            rgb p;
            models.push_back(wild(rng, th, p));
            targets.push_back(p);
        }
        add_models(s, models, th, 3);
        for (const rgb& p : targets)
            for (int k = 0; k < 7; ++k) {
                const int dc = k == 0 ? -1 : (k - 1) / 2, dv = k % 2 ? 1 : -1;
                rgb q = p;
                if (k > 0) q[std::size_t(dc)] = std::clamp(q[std::size_t(dc)] + dv, 0, 31);
                for (int c = 0; c < 3; ++c) row.push_back(uint8_t(q[std::size_t(c)] << 3 | 5));
            }
        flush();
    }
    // The last set on a grid of the colour cube.
    for (int r = 0; r < 32; r += 3)
        for (int g = 0; g < 32; g += 3)
            for (int b = 0; b < 32; ++b) {
                row.insert(row.end(), {uint8_t(r << 3), uint8_t(g << 3 | 7), uint8_t(b << 3)});
                if (row.size() == 64 * 3) flush();
            }
    if (!row.empty()) flush();
    const auto run = lnt::test::drive(cp, s, results);
    EXPECT_EQ(unpack(run), want);
}

// Extreme models (single, so that each verdict is one model's): entries at +-2^47, colours 0
// and 31 against means 31 and 0 (|d| = 31), the bound at q exactly (navigable) and at q - 1
// (not), DCMS near +-2^127 (th DCMS beyond 127 bits), huge W, and with shift 0 |d| = 255 and
// entries at +-2^48 (the design's limit).
TEST(s, extreme_models_and_ties_at_the_threshold) {
    coproc_registry reg({{"cp.pipes", "1"}});
    scorer cp("s", reg.scope());
    std::vector<scripted_word> s;
    std::vector<uint8_t> want;
    std::size_t results = 0;
    const auto run_case = [&](const std::vector<model>& models, int64_t th, int shift,
                              const std::vector<uint8_t>& row) {
        add_models(s, models, th, shift);
        add_row(s, row, 0);
        const auto e = expected_mask(models, th, shift, row);
        want.insert(want.end(), e.begin(), e.end());
        results += (row.size() / 3 + 3) / 4;
    };
    const int64_t big = (int64_t(1) << 47) - 1, small = -(int64_t(1) << 47);
    const std::array<std::array<int64_t, 6>, 4> entries = {
        {{big, big, big, big, big, big},
         {small, small, small, small, small, small},
         {big, small, big, small, big, small},
         {big, small, small, big, small, big}}};
    std::vector<uint8_t> corners;
    for (int i = 0; i < 8; ++i)
        for (int c = 0; c < 3; ++c) corners.push_back(uint8_t(((i >> c) & 1) ? 255 : 0));
    for (const rgb& mu : {rgb{0, 0, 0}, rgb{31, 31, 31}, rgb{31, 0, 16}})
        for (const auto& a : entries)
            for (int p = 0; p < 8; ++p) {
                // The tie on corner p: W = 1, th = 1, DCMS = q (holds) and q - 1 (fails).
                model m;
                m.mu = mu;
                m.acms = a;
                const rgb px{(p & 1) ? 31 : 0, (p & 2) ? 31 : 0, (p & 4) ? 31 : 0};
                const i128 q = form(m, px);
                for (int off = 0; off < 2; ++off) {
                    m.dcms = q - off;
                    run_case({m}, 1, 3, corners);
                }
            }
    // th DCMS beyond 127 bits: holds for a positive DCMS whatever q, fails for a negative one.
    model m;
    m.acms = entries[0];
    m.dcms = (i128(1) << 126) + 12345;
    run_case({m}, 9, 3, corners);
    m.dcms = -(i128(1) << 126);
    run_case({m}, 9, 3, corners);
    // A bound far beyond q either way, and W near 2^62.
    m.dcms = i128(1) << 100;
    run_case({m}, 9, 3, corners);
    m.dcms = -(i128(1) << 100);
    run_case({m}, 9, 3, corners);
    m.acms = {5, 0, 0, 5, 0, 5};
    m.w = int64_t(1) << 62;
    m.dcms = i128(15) << 62; // bound = 15 * th ... ties on q = 5 |d|^2
    run_case({m}, 1, 3, {0, 0, 0, 8, 0, 0, 8, 8, 8, 16, 8, 8});
    // shift 0: |d| = 255, entries at the design's limit +-2^48, ties.
    for (const auto& a : std::array<std::array<int64_t, 6>, 2>{
             {{(int64_t(1) << 48) - 1, (int64_t(1) << 48) - 1, -(int64_t(1) << 48),
               (int64_t(1) << 48) - 1, -(int64_t(1) << 48), (int64_t(1) << 48) - 1},
              {-(int64_t(1) << 48), -(int64_t(1) << 48), -(int64_t(1) << 48), -(int64_t(1) << 48),
               -(int64_t(1) << 48), -(int64_t(1) << 48)}}})
        for (int off = 0; off < 2; ++off) {
            model w0;
            w0.mu = {0, 255, 0};
            w0.acms = a;
            w0.dcms = form(w0, {255, 0, 255}) - off;
            run_case({w0}, 1, 0, {255, 0, 255, 0, 255, 0, 255, 255, 255, 0, 0, 0});
        }
    const auto run = lnt::test::drive(cp, s, results);
    const auto got = unpack(run);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(got[i], want[i]) << "pixel " << i;
    // The ties did go both ways.
    std::size_t navigable = 0;
    for (uint8_t v : want) navigable += v != 0;
    EXPECT_GT(navigable, 0u);
    EXPECT_LT(navigable, want.size());
}

TEST(s, no_models_score_nothing_navigable) {
    coproc_registry reg;
    scorer cp("s", reg.scope());
    std::mt19937 rng(4);
    std::vector<scripted_word> s;
    add_models(s, {}, 9, 3);
    add_row(s, random_row(20, rng), 0);
    const auto run = lnt::test::drive(cp, s, 5);
    EXPECT_EQ(unpack(run), std::vector<uint8_t>(20, 0));
    EXPECT_EQ(cp.slice_ops(0), 0u);
}

// Words 400 cycles apart, so each word's pixels are done before the next comes. The last word
// (3j + 2), taken at T, completes two pixels ready at T + 1: the first takes c = ceil(m / pipes)
// slots from T + 1, the second c slots after them; its last slot starts at T + 1 + (2c - 1) II,
// its flag is final V later, data_out takes the word a cycle after, readable a link latency
// later. With no model the flags are final at T + 1.
void slow_pu(std::size_t m, unsigned pipes) {
    const std::string p = std::to_string(pipes);
    coproc_registry reg({{"cp.pipes", p.c_str()}});
    scorer cp("s", reg.scope());
    std::mt19937 rng(6);
    std::vector<model> models;
    for (std::size_t i = 0; i < m; ++i) models.push_back(learned(rng));
    std::vector<scripted_word> s;
    add_models(s, models, 9, 3);
    const auto row = random_row(20, rng);
    add_row(s, row, 400, 200);
    const auto run = lnt::test::drive(cp, s, 5);
    ASSERT_EQ(run.results.size(), 5u);
    EXPECT_EQ(unpack(run), expected_mask(models, 9, 3, row));
    const uint64_t lD = cp.latency(0), lE = cp.latency(1), lL = cp.latency(2), lH = cp.latency(3);
    EXPECT_EQ(lD, 2u);
    EXPECT_EQ(lE + lL + lH, 9u);
    const uint64_t V = lD + lE + lL + lH + 5, ii = 7;
    EXPECT_EQ(cp.verdict_cycles(), V);
    const uint64_t c = (m + pipes - 1) / pipes;
    const uint64_t T = run.put_cycles.back() + cp.from_pu().latency_cycles();
    const uint64_t f = c ? T + 1 + (2 * c - 1) * ii + V : T + 1;
    EXPECT_EQ(run.results.back().readable_cycle, f + 1 + cp.to_pu().latency_cycles());
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
    EXPECT_EQ(cp.stat("slots"), 20 * c);
    EXPECT_EQ(cp.stat("model_tests"), 20 * m);
}

TEST(s, cycles_one_model_one_slot) {
    slow_pu(1, 2);
}
TEST(s, cycles_three_models_two_slots_on_two_pipes) {
    slow_pu(3, 2);
}
TEST(s, cycles_six_models_on_one_pipe) {
    slow_pu(6, 1);
}
TEST(s, cycles_without_models) {
    slow_pu(0, 2);
}

// Words put as fast as the link takes them: the pipes are the bottleneck and the writer stalls
// on the full FIFO. The first data word is taken at T0 (the FSM is free); pixel i's first slot
// starts at T0 + 1 + i c II (each word is taken at its last pixel's last slot start, so the
// next pixel is ready before its slot), so word j of the mask (pixels 4j .. 4j + 3) leaves at
// T0 + 1 + (4 (j + 1) c - 1) II + V + 1. The reader gets each as it comes.
void back_to_back(std::size_t m, std::initializer_list<std::pair<const char*, const char*>> sets) {
    coproc_registry reg(sets);
    scorer cp("s", reg.scope());
    std::mt19937 rng(8);
    std::vector<model> models;
    for (std::size_t i = 0; i < m; ++i) models.push_back(learned(rng));
    std::vector<scripted_word> s;
    add_models(s, models, 9, 3);
    const std::size_t first_data = s.size() + 1;
    const auto row = random_row(64, rng); // 48 words: three FIFOs' worth; 16 results
    add_row(s, row, 0);
    const auto run = lnt::test::drive(cp, s, 16);
    ASSERT_EQ(run.results.size(), 16u);
    EXPECT_EQ(unpack(run), expected_mask(models, 9, 3, row));
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t V = cp.verdict_cycles(), ii = 7, c = (m + cp.pipes() - 1) / cp.pipes();
    const uint64_t T0 = run.put_cycles[first_data] + cp.from_pu().latency_cycles();
    for (uint64_t j = 0; j < 16; ++j)
        EXPECT_EQ(run.results[j].readable_cycle,
                  T0 + 1 + (4 * (j + 1) * c - 1) * ii + V + 1 + cp.to_pu().latency_cycles())
            << "word " << j;
}

TEST(s, back_to_back_puts_are_slot_bound_and_stall_the_writer) {
    back_to_back(2, {});
}

TEST(s, back_to_back_five_models_without_input_registers) {
    back_to_back(5, {{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}, {"cp.dsp.ctrlreg", "0"}});
}

TEST(s, score_row_before_load_models_is_a_protocol_error) {
    coproc_registry reg;
    scorer cp("s", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(scorer::op_score_row, 4)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(s, more_models_than_registers_is_a_protocol_error) {
    coproc_registry reg;
    scorer cp("s", reg.scope());
    EXPECT_THROW(lnt::test::drive(
                     cp, {lnt::test::command(scorer::op_load_models, scorer::max_models + 1)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(s, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    scorer cp("s", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0),
                 lnt::models::coproc::protocol_error);
}

} // namespace
