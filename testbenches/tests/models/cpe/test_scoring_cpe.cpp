// CPE2/CPE3 (scoring_cpe): row sums, horizon and scoring bit-exact with the golden kernels on
// random, uniform and extreme data; each job's cycles against the schedule of models/README.md
// ("CPE2, CPE3"), worked out here in closed form; faults; bad parameters.
#include "lnt/kernels.hpp"
#include "lnt/lut_words.hpp"
#include "models/cpe/scoring_cpe.hpp"
#include "models/memory/bram.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <ctime>
#include <random>
#include <utility>

using lnt::models::cpe::scoring_cpe;
namespace lm = lnt::models;

namespace {

constexpr int sub_rows = scoring_cpe::sub_rows, strip_cols = scoring_cpe::strip_cols;

// The element and its three buffers under `cpe.*`, `ma.*`, `mb.*`, `k.*`.
struct bench {
    lnt::config::registry reg;
    lnt::lnt_params p;
    std::unique_ptr<lm::dual_port_bram> ma, mb, k;
    std::unique_ptr<scoring_cpe> cpe;
    explicit bench(std::initializer_list<std::pair<const char*, const char*>> sets = {},
                   const char* name = "cpe") {
        for (const auto& [key, v] : sets) reg.set(key, v, "test");
        ma = std::make_unique<lm::dual_port_bram>((std::string(name) + "_ma").c_str(),
                                                  lnt::config::scope(reg, "ma"));
        mb = std::make_unique<lm::dual_port_bram>((std::string(name) + "_mb").c_str(),
                                                  lnt::config::scope(reg, "mb"));
        k = std::make_unique<lm::dual_port_bram>((std::string(name) + "_k").c_str(),
                                                 lnt::config::scope(reg, "k"));
        cpe = std::make_unique<scoring_cpe>(name, lnt::config::scope(reg, name), p, *ma, *mb, *k);
    }
    lm::dual_port_bram& buffer(int b) { return b ? *mb : *ma; }
    unsigned lat(std::size_t slice) const { return std::as_const(*cpe).slice(slice).latency(); }
};

std::vector<uint8_t> random_bytes(std::size_t n, std::mt19937& rng) {
    std::vector<uint8_t> v(n);
    for (auto& b : v) b = uint8_t(rng());
    return v;
}

// --- S9 ---------------------------------------------------------------------------------------

std::vector<uint32_t> golden_sums(const std::vector<uint8_t>& sub, int rows, int cols, int shift,
                                  const lnt::rgb3& mu, const lnt::rgb3& var) {
    lnt::free_ctx ctx;
    std::vector<uint32_t> s;
    for (int r = 0; r < rows; ++r)
        s.push_back(lnt::nonground_row_sum(
            ctx, lnt::direct_view<const uint8_t>{sub.data() + std::size_t(r) * cols * 3}, cols,
            shift, mu, var));
    return s;
}

std::vector<uint32_t> stored_sums(scoring_cpe& c, int first, int rows) {
    std::vector<uint32_t> s(static_cast<std::size_t>(rows));
    c.row_sums_memory().peek(uint64_t(first) * 4, s.data(), s.size() * 4);
    return s;
}

void check_sub_image(bench& b, int buf, int sub, const std::vector<uint8_t>& px,
                     const lnt::rgb3& mu, const lnt::rgb3& var) {
    b.buffer(buf).poke(0, px.data(), px.size());
    b.cpe->row_sums(b.cpe->last_end(), buf, sub, mu, var);
    EXPECT_EQ(stored_sums(*b.cpe, sub * sub_rows, sub_rows),
              golden_sums(px, sub_rows, b.p.dec_width(), b.p.shift, mu, var));
}

class hd_modules : public ::testing::TestWithParam<const char*> {};

TEST_P(hd_modules, row_sums_equal_golden_on_random_uniform_and_extreme_sub_images) {
    bench b({{"cpe.hd_modules", GetParam()}});
    std::mt19937 rng(7);
    const std::size_t n = std::size_t(sub_rows) * b.p.dec_width() * 3;
    // Random pixels against statistics near their middle, so both outcomes occur.
    const auto px = random_bytes(n, rng);
    check_sub_image(b, 0, 0, px, {16, 15, 17}, {60, 40, 80});
    const auto sums = stored_sums(*b.cpe, 0, sub_rows);
    EXPECT_GT(*std::max_element(sums.begin(), sums.end()), 0u);
    EXPECT_LT(*std::min_element(sums.begin(), sums.end()), uint32_t(b.p.dec_width()));
    check_sub_image(b, 1, 3, random_bytes(n, rng), {3, 28, 9}, {10, 200, 31});
    check_sub_image(b, 0, 7, std::vector<uint8_t>(n, 128), {16, 16, 16}, {0, 0, 0});
    check_sub_image(b, 1, 1, std::vector<uint8_t>(n, 128), {15, 16, 16}, {0, 5, 5});
    check_sub_image(b, 0, 2, std::vector<uint8_t>(n, 255), {0, 0, 0}, {960, 961, 962});
    check_sub_image(b, 1, 4, std::vector<uint8_t>(n, 0), {31, 31, 31}, {-1, INT32_MAX, 0});
    check_sub_image(b, 0, 5, random_bytes(n, rng), {255, 0, 255}, {INT32_MAX, INT32_MIN, 7});
}

// Closed forms of the schedule (README "CPE2, CPE3"), port A 4 bytes wide with latency L, a
// 320-pixel row 240 words, D's latency lD, the squares' lQ:
//  - one module: it asks a word so that it arrives as its last pixel issues, so its D issues
//    a pixel a cycle from s + L: pixel i at s + L + i, the last at s + L + 30 * 320 - 1;
//  - two or more modules: the port is the limit, busy every cycle from s: the last of the
//    7200 words issues at s + 7199; it completes the row's last two pixels (bytes 956..959),
//    whose D issue at s + 7199 + L and one later.
// Either way the row's sum is written at last D + lD + lQ + 1 and the job ends the cycle after.
TEST_P(hd_modules, cycles_follow_the_schedule) {
    bench b({{"cpe.hd_modules", GetParam()}});
    const int m = b.cpe->hd_modules();
    const uint64_t L = 1, lD = b.lat(0), lQ = b.lat(1), s = 1000;
    const uint64_t words = uint64_t(sub_rows) * b.p.dec_width() * 3 / 4;
    const uint64_t last_d =
        m == 1 ? s + L + uint64_t(sub_rows) * b.p.dec_width() - 1 : s + words - 1 + L + 1;
    EXPECT_EQ(b.cpe->row_sums(s, 0, 0, {16, 16, 16}, {9, 9, 9}), last_d + lD + lQ + 2);
    EXPECT_EQ(b.cpe->port(0).accesses(), words);
    EXPECT_EQ(b.cpe->port(3).accesses(), uint64_t(sub_rows)); // one row-sum write a row
    // Round robin: a module's word waits while the others take theirs; one module never
    // waits.
    if (m == 1) {
        EXPECT_EQ(b.cpe->port(0).delayed_cycles(), 0u);
    }
    if (m == 5) {
        // Exactly, for five: word w of a module issues at t = G + 5 w + j in its group and
        // arrives at t + 1, where its pixels' D issue (t + 1, and t + 2 for a two-pixel word);
        // the module wants its next word at the later of t + 1 (its previous access) and its
        // last D - L = t + 1 at most: t + 1, four cycles before its turn. So every word but a
        // job's first waits 4 (also across row groups: the next group's turn comes 5 after);
        // the first group's first words wait j cycles (all ask at s).
        const uint64_t words_per_module = uint64_t(sub_rows) * 240 / 5;
        EXPECT_EQ(b.cpe->port(0).delayed_cycles(),
                  5 * (words_per_module - 1) * 4 + (0 + 1 + 2 + 3 + 4));
        EXPECT_EQ(b.cpe->port(3).delayed_cycles(), 0u); // the row-sum writes never collide
    }
}

INSTANTIATE_TEST_SUITE_P(counts, hd_modules, ::testing::Values("1", "2", "5", "7", "30"));

TEST(scoring_cpe, hd_on_a_wider_port_halves_the_reads) {
    bench b({{"cpe.port.ma.width_bytes", "8"}});
    const uint64_t L = 1, lD = b.lat(0), lQ = b.lat(1), s = 0;
    // 8-byte words: each module takes at most 3 pixels a word in 3 cycles, less than the 5
    // cycles between its turns; the port is busy every cycle for 3600 words; the last
    // (bytes 952..959) completes pixels 317, 318 and 319, whose D issue from its arrival.
    const uint64_t words = uint64_t(sub_rows) * b.p.dec_width() * 3 / 8;
    EXPECT_EQ(b.cpe->row_sums(s, 0, 0, {16, 16, 16}, {9, 9, 9}),
              s + words - 1 + L + 2 + lD + lQ + 2);
    EXPECT_EQ(b.cpe->port(0).accesses(), words);
}

std::vector<uint32_t> golden_horizon_input(std::mt19937& rng, int rows, int drop_at) {
    std::vector<uint32_t> s(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) s[std::size_t(r)] = r < drop_at ? 300 + rng() % 20 : rng() % 20;
    return s;
}

int golden_horizon(const std::vector<uint32_t>& s, int rows) {
    lnt::free_ctx ctx;
    return lnt::horizon_from_row_sums(ctx, lnt::direct_view<const uint32_t>{s.data()}, rows);
}

TEST(scoring_cpe, horizon_equals_golden_at_zero_mid_and_last_row) {
    bench b;
    std::mt19937 rng(3);
    const int rows = b.p.dec_height();
    std::vector<std::vector<uint32_t>> cases;
    std::vector<uint32_t> rising(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) rising[std::size_t(r)] = uint32_t(r); // no positive drop
    cases.push_back(rising);
    cases.push_back(golden_horizon_input(rng, rows, rows / 2));
    cases.push_back(golden_horizon_input(rng, rows, rows - 1));
    cases.push_back(std::vector<uint32_t>(std::size_t(rows), 5)); // ties: none positive
    std::vector<uint32_t> extreme(std::size_t(rows), 0);
    extreme[10] = UINT32_MAX; // the largest drop a 32-bit sum allows, at row 11
    cases.push_back(extreme);
    std::vector<uint32_t> random(static_cast<std::size_t>(rows));
    for (auto& v : random) v = rng() % 321;
    cases.push_back(random);
    std::vector<int> seen;
    for (const auto& c : cases) {
        b.cpe->row_sums_memory().poke(0, c.data(), c.size() * 4);
        int h = -1;
        b.cpe->horizon(b.cpe->last_end(), rows, h);
        EXPECT_EQ(h, golden_horizon(c, rows));
        seen.push_back(h);
    }
    EXPECT_EQ(seen[0], 0);
    EXPECT_EQ(seen[1], rows / 2);
    EXPECT_EQ(seen[2], rows - 1);
    EXPECT_EQ(seen[4], 11);
}

// A sum a cycle from s: sum r's data at s + r + L; the difference register loads one cycle
// later, the comparator one after: the job ends at s + (rows - 1) + L + 3.
TEST(scoring_cpe, horizon_cycles_follow_the_schedule) {
    bench b;
    int h = 0;
    EXPECT_EQ(b.cpe->horizon(50, 240, h), 50 + 239 + 1 + 3u);
    EXPECT_EQ(b.cpe->horizon(400, 0, h), 400u);
    EXPECT_EQ(h, 0);
    EXPECT_EQ(b.cpe->horizon(400, 1, h), 400 + 0 + 1 + 3u);
}

TEST(scoring_cpe, consolidated_horizon_over_two_elements_equals_golden) {
    // CPE2 and CPE3 each take 4 of the 8 sub-images; the controller moves CPE3's sums into
    // CPE2's memory word by word; CPE2 finds the horizon across every border.
    bench b2({}, "cpe2");
    bench b3({}, "cpe3");
    std::mt19937 rng(11);
    const int w = b2.p.dec_width(), rows = b2.p.dec_height();
    const lnt::rgb3 mu{12, 14, 13}, var{30, 30, 30};
    std::vector<uint8_t> image(std::size_t(rows) * w * 3);
    for (int r = 0; r < rows; ++r)
        for (int i = 0; i < w * 3; ++i) // sky-like above row 137, ground-like below
            image[std::size_t(r) * w * 3 + i] =
                uint8_t(r < 137 ? 200 + rng() % 56 : 96 + rng() % 24);
    for (int sub = 0; sub < rows / sub_rows; ++sub) {
        bench& b = sub % 2 ? b3 : b2;
        const std::size_t bytes = std::size_t(sub_rows) * w * 3;
        b.ma->poke(0, image.data() + sub * bytes, bytes);
        b.cpe->row_sums(b.cpe->last_end(), 0, sub, mu, var);
    }
    uint64_t t = b3.cpe->last_end();
    for (int sub = 1; sub < rows / sub_rows; sub += 2)
        for (int r = sub * sub_rows; r < (sub + 1) * sub_rows; ++r) {
            uint64_t ready = 0;
            const auto v = b3.cpe->row_sums_port().read<uint32_t>(uint64_t(r) * 4, t, ready);
            t = b2.cpe->row_sums_port().write(uint64_t(r) * 4, v, ready);
        }
    int h = -1;
    b2.cpe->horizon(std::max(t + 1, b2.cpe->last_end()), rows, h);
    const auto sums = golden_sums(image, rows, w, b2.p.shift, mu, var);
    EXPECT_EQ(h, golden_horizon(sums, rows));
    EXPECT_EQ(h, 137);
}

TEST(scoring_cpe, a_fault_in_ma_changes_the_row_sum_as_derived) {
    bench b;
    std::vector<uint8_t> px(std::size_t(sub_rows) * b.p.dec_width() * 3, 128);
    const lnt::rgb3 mu{16, 16, 16}, var{0, 0, 0};
    b.ma->poke(0, px.data(), px.size());
    const std::size_t at = std::size_t(17) * b.p.dec_width() * 3 + 3 * 100 + 1; // G of (17, 100)
    px[at] ^= 0x40;
    b.ma->poke(at, &px[at], 1);
    b.cpe->row_sums(0, 0, 0, mu, var);
    const auto sums = stored_sums(*b.cpe, 0, sub_rows);
    EXPECT_EQ(sums, golden_sums(px, sub_rows, b.p.dec_width(), b.p.shift, mu, var));
    EXPECT_EQ(sums[17], 1u); // 192 >> 3 = 24 is 8 from 16: that pixel is not ground-like
}

// --- S10 --------------------------------------------------------------------------------------

// A learned model from a covariance C (diagonal c, off-diagonal o) of `w` pixels.
lnt::learned_model make_model(const lnt::rgb3& mu, int64_t w, int64_t c0, int64_t c1, int64_t c2,
                              int64_t o) {
    lnt::learned_model l;
    l.used = true;
    l.mu = mu;
    l.w = w;
    const int64_t e[6] = {c0 * w, o * w, -o * w, c1 * w, o * w, c2 * w};
    for (int i = 0; i < 6; ++i) l.cms.e[i] = e[i];
    l.acms = lnt::adjugate(l.cms);
    l.dcms = lnt::determinant(l.cms, l.acms);
    return l;
}

std::vector<lnt::learned_model> lut_with(int used, const lnt::lnt_params& p, std::mt19937& rng) {
    std::vector<lnt::learned_model> lut(std::size_t(p.n));
    for (int i = 0; i < used; ++i)
        lut[std::size_t(i)] =
            make_model({int32_t(rng() % 32), int32_t(rng() % 32), int32_t(rng() % 32)},
                       int64_t(100 + rng() % 30000), 6 + rng() % 30, 6 + rng() % 30, 6 + rng() % 30,
                       int64_t(rng() % 5) - 2);
    return lut;
}

void write_lut(bench& b, const std::vector<lnt::learned_model>& lut) {
    const auto words = lnt::serialize_lut(lut);
    uint64_t t = b.cpe->last_end();
    for (std::size_t i = 0; i < words.size(); ++i) t = b.cpe->lut_port().write(i * 4, words[i], t);
}

std::vector<lnt::learned_model> lut_in_memory(bench& b) {
    std::vector<uint32_t> w(std::size_t(b.p.n) * lnt::lut_slot_words);
    b.cpe->lut().peek(0, w.data(), w.size() * 4);
    return lnt::deserialize_lut(w, b.p.n);
}

// The golden mask strip: rows above y0 zero, the rest score_row over the strip's rows.
std::vector<uint8_t> golden_mask(const std::vector<uint8_t>& strip, int y0, int height,
                                 const std::vector<lnt::learned_model>& lut,
                                 const lnt::lnt_params& p) {
    std::vector<uint8_t> mask(std::size_t(height) * strip_cols, 0);
    const auto models = lnt::scoring_models(lut);
    lnt::free_ctx ctx;
    for (int y = y0; y < height; ++y)
        lnt::score_row(
            ctx,
            lnt::direct_view<const uint8_t>{strip.data() + std::size_t(y - y0) * strip_cols * 3},
            strip_cols, p.shift, models, p.th_score,
            lnt::direct_view<uint8_t>{mask.data() + std::size_t(y) * strip_cols});
    return mask;
}

std::vector<uint8_t> k_contents(bench& b) {
    std::vector<uint8_t> m(std::size_t(b.p.height) * strip_cols);
    b.k->peek(0, m.data(), m.size());
    return m;
}

// Random strip pixels: around the models' means often enough that both verdicts occur.
std::vector<uint8_t> strip_near(const std::vector<lnt::learned_model>& lut, int rows,
                                std::mt19937& rng) {
    std::vector<uint8_t> s(std::size_t(rows) * strip_cols * 3);
    for (std::size_t i = 0; i < s.size(); i += 3) {
        const auto& l = lut[rng() % lut.size()];
        for (int c = 0; c < 3; ++c) {
            const int v = (l.used ? l.mu[c] * 8 : 128) + int(rng() % 64) - 32;
            s[i + c] = uint8_t(std::clamp(v, 0, 255));
        }
    }
    return s;
}

void check_strip(bench& b, int buf, int y0, const std::vector<uint8_t>& strip,
                 const std::vector<lnt::learned_model>& lut) {
    std::vector<uint8_t> junk(std::size_t(b.p.height) * strip_cols, 0x5a); // K's old contents
    b.k->poke(0, junk.data(), junk.size());
    b.buffer(buf).poke(0, strip.data(), strip.size());
    b.cpe->score_strip(b.cpe->last_end(), buf, y0);
    EXPECT_EQ(k_contents(b), golden_mask(strip, y0, b.p.height, lut, b.p)) << "y0 " << y0;
}

class score_modules : public ::testing::TestWithParam<const char*> {};

TEST_P(score_modules, strips_equal_golden_for_0_1_and_n_models_and_several_horizons) {
    bench b({{"cpe.score_modules", GetParam()}});
    std::mt19937 rng(5);
    for (int used : {0, 1, b.p.n}) {
        const auto lut = lut_with(used, b.p, rng);
        write_lut(b, lut);
        b.cpe->load_models(b.cpe->last_end());
        EXPECT_EQ(b.cpe->loaded_models(), std::size_t(used));
        for (int y0 : {0, 240, 479, 480}) {
            const int rows = b.p.height - y0;
            check_strip(b, y0 % 2, y0, strip_near(lut, rows, rng), lut);
        }
        check_strip(b, 0, 100, std::vector<uint8_t>(std::size_t(380) * strip_cols * 3, 0), lut);
        check_strip(b, 1, 0, std::vector<uint8_t>(std::size_t(480) * strip_cols * 3, 255), lut);
        check_strip(b, 0, 0, random_bytes(std::size_t(480) * strip_cols * 3, rng), lut);
    }
    // Both verdicts occurred with models loaded: the test can tell a wrong datapath.
    const auto mask = k_contents(b);
    EXPECT_NE(std::count(mask.begin(), mask.end(), 255), 0);
    EXPECT_NE(std::count(mask.begin(), mask.end(), 0), 0);
}

// Closed forms (README "CPE2, CPE3"): Ma's port 4 bytes wide (latency L = 1), K's likewise;
// a slot II = 7, V = lD + lE + lL + lH + 5. Strip word k arrives at s + k + L while the
// modules keep up; pixel x of a row goes to module x mod m.
//  - c >= 1 models: each module runs its pixels back to back, c II cycles each, from its
//    first pixel's arrival; the last K word of the strip (pixels 16..19) is final when the
//    module with the latest first pixel finishes its last; the write is one cycle later, the
//    job ends the cycle after.
//  - no model: a pixel a cycle, the port is the limit: the strip's 15 R words issue from s;
//    the last completes pixels 18 and 19 at s + 15 R - 1 + L.
TEST_P(score_modules, cycles_follow_the_schedule) {
    bench b({{"cpe.score_modules", GetParam()}});
    const uint64_t m = uint64_t(b.cpe->score_modules());
    const std::size_t s0 = std::size_t(4 * b.cpe->hd_modules()); // the first scoring slice
    const uint64_t V = b.lat(s0) + b.lat(s0 + 1) + b.lat(s0 + 2) + b.lat(s0 + 3) + 5, L = 1;
    std::mt19937 rng(9);
    // The cycle the first pixel of module j arrives: pixel j's bytes 3j .. 3j + 2 complete
    // in word (3j + 2) / 4, at s + that + L.
    const auto first_arrival = [&](uint64_t j) { return (3 * j + 2) / 4 + L; };
    for (int used : {1, b.p.n}) {
        const uint64_t c = uint64_t(used);
        write_lut(b, lut_with(used, b.p, rng));
        b.cpe->load_models(b.cpe->last_end());
        for (int y0 : {0, 300}) {
            const uint64_t R = uint64_t(b.p.height - y0), s = b.cpe->last_end() + 10;
            b.ma->poke(0, random_bytes(R * 60, rng).data(), R * 60);
            // Per row, module j has ceil((20 - j) / m) pixels; the latest to finish is the one
            // whose last slot starts last: its first pixel's arrival + (count c - 1) II.
            uint64_t last_final = 0;
            for (uint64_t j = 0; j < m; ++j) {
                const uint64_t count = (20 - j + m - 1) / m * R;
                last_final = std::max(last_final, s + first_arrival(j) + (count * c - 1) * 7 + V);
            }
            // Unless the modules need a row in fewer cycles than the port's 15 words: then
            // the port is the limit and the last pixel starts as its word arrives.
            const bool port_bound = (20 + m - 1) / m * c * 7 < 15;
            const uint64_t end = port_bound ? s + 15 * R - 1 + L + V + 2 : last_final + 2;
            // Clearing y0 = 300 rows (1500 words) in the K port's free cycles ends before the
            // last mask write: the job is at least 15 R = 2700 cycles with 5 R = 900 writes.
            EXPECT_EQ(b.cpe->score_strip(s, 0, y0), end) << "models " << used << " y0 " << y0;
        }
    }
    // No model: a pixel a cycle on each module. One module is the limit (20 pixels a row
    // against the port's 15 words): pixel i starts at s + L + i. Several modules need fewer
    // than a pixel a cycle each, so the port is the limit.
    write_lut(b, lut_with(0, b.p, rng));
    b.cpe->load_models(b.cpe->last_end());
    uint64_t s = b.cpe->last_end();
    EXPECT_EQ(b.cpe->score_strip(s, 0, 0),
              m == 1 ? s + L + 20 * 480 - 1 + 2 : s + 15 * 480 - 1 + L + 2);
    // No model and most rows cleared (y0 = 400): the K port is the limit, busy every cycle from s
    // for the 5 y0 clearing words and the 5 R mask words.
    s = b.cpe->last_end();
    EXPECT_EQ(b.cpe->score_strip(s, 0, 400), s + 5 * 400 + 5 * 80);
}

INSTANTIATE_TEST_SUITE_P(counts, score_modules, ::testing::Values("1", "2", "5", "7", "20"));

// Fewer pipeline registers shorten the slices' latencies (lD, lE, lL, lH, lQ) and so V and the
// HD drain; the schedules above hold with them, and the results stay exact.
TEST(scoring_cpe, fewer_pipeline_registers_keep_results_and_schedules) {
    bench b({{"cpe.dsp.areg", "0"},
             {"cpe.dsp.creg", "0"},
             {"cpe.dsp.mreg", "0"},
             {"cpe.dsp.ctrlreg", "0"}});
    std::mt19937 rng(12);
    const uint64_t L = 1, lD = b.lat(0), lQ = b.lat(1);
    EXPECT_EQ(lD + lQ, 2u); // PREG only, against the defaults' 2 + 3
    const auto px = random_bytes(std::size_t(sub_rows) * b.p.dec_width() * 3, rng);
    b.ma->poke(0, px.data(), px.size());
    const uint64_t s = 10;
    EXPECT_EQ(b.cpe->row_sums(s, 0, 0, {16, 15, 17}, {60, 40, 80}),
              s + 7200 - 1 + L + 1 + lD + lQ + 2);
    EXPECT_EQ(stored_sums(*b.cpe, 0, sub_rows),
              golden_sums(px, sub_rows, b.p.dec_width(), b.p.shift, {16, 15, 17}, {60, 40, 80}));
    const auto lut = lut_with(3, b.p, rng);
    write_lut(b, lut);
    b.cpe->load_models(b.cpe->last_end());
    const std::size_t s0 = std::size_t(4 * b.cpe->hd_modules());
    const uint64_t V = b.lat(s0) + b.lat(s0 + 1) + b.lat(s0 + 2) + b.lat(s0 + 3) + 5;
    const auto strip = strip_near(lut, b.p.height, rng);
    b.ma->poke(0, strip.data(), strip.size());
    const uint64_t t = b.cpe->last_end();
    // Five modules, three models: module 4's first pixel arrives at t + 3 + L, its 4 * 480
    // pixels take 3 slots each.
    EXPECT_EQ(b.cpe->score_strip(t, 0, 0), t + 3 + L + (4 * 480 * 3 - 1) * 7 + V + 2);
    EXPECT_EQ(k_contents(b), golden_mask(strip, 0, b.p.height, lut, b.p));
}

// load_models: a slot's `used` word, and when it is set the 21 words after it (mu, W, ACMS,
// DCMS) in a burst; the next slot's `used` word is read when the previous burst is done, or
// L cycles after an unused `used` word (the FSM waits for its data). The divider (D cycles a
// model, one at a time) starts when the model's last word has arrived.
TEST(scoring_cpe, load_models_cycles_follow_the_schedule) {
    bench b;
    std::mt19937 rng(2);
    const uint64_t L = 1, D = b.cpe->divider_cycles(), n = uint64_t(b.p.n);
    write_lut(b, lut_with(0, b.p, rng));
    uint64_t s = b.cpe->last_end();
    EXPECT_EQ(b.cpe->load_models(s), s + n * L + 1); // n used words, each L after the last
    write_lut(b, lut_with(1, b.p, rng));
    s = b.cpe->last_end();
    // Slot 0: used word at s, burst s + L .. s + L + 20, data at s + 21 + L, divided by
    // s + 21 + L + D; the empty slots' reads are done long before.
    EXPECT_EQ(b.cpe->load_models(s), s + 21 + L + D + 1);
    write_lut(b, lut_with(int(n), b.p, rng));
    s = b.cpe->last_end();
    // Every slot used: slot i's data is there at s + 22 (i + 1) (L = 1), but the divider is
    // slower (D > 22): it runs back to back from the first model's data.
    EXPECT_EQ(b.cpe->load_models(s), s + 22 + n * D + 1);
    // The `lut` port over the three loads: n used words each, and 21 words a used slot.
    EXPECT_EQ(b.cpe->port(5).accesses(), 3 * n + 21 * (1 + n));
}

TEST(scoring_cpe, a_fault_in_the_lut_memory_changes_the_scores_as_derived) {
    bench b;
    std::mt19937 rng(4);
    const auto lut = lut_with(3, b.p, rng);
    write_lut(b, lut);
    const auto strip = strip_near(lut, b.p.height, rng);
    // Slot 1's `used` word cleared: its model is gone.
    uint32_t zero = 0;
    b.cpe->lut().poke(1 * lnt::lut_slot_words * 4, &zero, 4);
    b.cpe->load_models(b.cpe->last_end());
    EXPECT_EQ(b.cpe->loaded_models(), 2u);
    auto faulted = lut_in_memory(b);
    check_strip(b, 0, 0, strip, faulted);
    const auto without = k_contents(b);
    // Slot 0's mu_G moved by 4 (bit 2 flipped).
    const uint64_t mu_g = (0 * lnt::lut_slot_words + 2) * 4;
    uint32_t v = 0;
    b.cpe->lut().peek(mu_g, &v, 4);
    v ^= 4;
    b.cpe->lut().poke(mu_g, &v, 4);
    b.cpe->load_models(b.cpe->last_end());
    faulted = lut_in_memory(b);
    check_strip(b, 0, 0, strip, faulted);
    EXPECT_NE(k_contents(b), without); // the moved model decides some pixels differently
    EXPECT_NE(k_contents(b), golden_mask(strip, 0, b.p.height, lut, b.p));
}

TEST(scoring_cpe, a_fault_in_the_strip_changes_its_pixel_as_derived) {
    bench b;
    std::mt19937 rng(8);
    const auto lut = lut_with(2, b.p, rng);
    write_lut(b, lut);
    b.cpe->load_models(0 + b.cpe->last_end());
    std::vector<uint8_t> strip(std::size_t(480) * 60);
    for (std::size_t i = 0; i < strip.size(); i += 3)
        for (int c = 0; c < 3; ++c) strip[i + c] = uint8_t(lut[0].mu[c] * 8 + 4); // at the mean
    b.ma->poke(0, strip.data(), strip.size());
    const std::size_t at = 200 * 60 + 7 * 3; // R of (200, 7)
    strip[at] = uint8_t(strip[at] ^ 0x80);
    b.ma->poke(at, &strip[at], 1);
    b.cpe->score_strip(b.cpe->last_end(), 0, 0);
    const auto mask = k_contents(b);
    EXPECT_EQ(mask, golden_mask(strip, 0, b.p.height, lut, b.p));
    EXPECT_EQ(mask[200 * 20 + 6], 255); // its neighbour sits on the mean
}

TEST(scoring_cpe, misuse_is_an_error_naming_the_call) {
    bench b;
    EXPECT_THROW(b.cpe->score_strip(0, 0, 0), std::logic_error); // no models yet
    int h = 0;
    EXPECT_THROW(b.cpe->horizon(0, 241, h), std::invalid_argument);
    EXPECT_THROW(b.cpe->row_sums(0, 2, 0, {}, {}), std::invalid_argument);
    EXPECT_THROW(b.cpe->row_sums(0, 0, 8, {}, {}), std::invalid_argument);
    b.cpe->load_models(0);
    EXPECT_THROW(b.cpe->score_strip(b.cpe->last_end(), 0, 481), std::invalid_argument);
}

void expect_config_error(std::initializer_list<std::pair<const char*, const char*>> sets,
                         const std::string& key) {
    try {
        bench b(sets);
        ADD_FAILURE() << "no error for " << key;
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
}

TEST(scoring_cpe, bad_parameters_are_errors_naming_the_key) {
    expect_config_error({{"cpe.hd_modules", "0"}}, "cpe.hd_modules");
    expect_config_error({{"cpe.hd_modules", "31"}}, "cpe.hd_modules");
    expect_config_error({{"cpe.score_modules", "21"}}, "cpe.score_modules");
    expect_config_error({{"cpe.divider_cycles", "0"}}, "cpe.divider_cycles");
    expect_config_error({{"cpe.port.ma.width_bytes", "3"}}, "cpe.port.ma.width_bytes = 3");
    expect_config_error({{"cpe.port.k.latency_cycles", "9"}}, "cpe.port.k.latency_cycles");
    expect_config_error({{"cpe.lut.size_bytes", "64"}}, "cpe.lut.size_bytes");
    expect_config_error({{"cpe.row_sums.size_bytes", "100"}}, "cpe.row_sums.size_bytes");
    expect_config_error({{"cpe.dsp.preg", "0"}}, "cpe.dsp.preg");
    expect_config_error({{"k.size_bytes", "4096"}}, "k.size_bytes");
    expect_config_error({{"mb.size_bytes", "16384"}}, "mb.size_bytes");
}

// The default configuration (640 x 480, two elements): each element's frame is 4 sub-images
// and 16 strips. Checks the results and prints cycles per job and the simulation cost.
TEST(scoring_cpe, default_frame_per_element) {
    bench b;
    std::mt19937 rng(1);
    const auto lut = lut_with(b.p.n, b.p, rng);
    write_lut(b, lut);
    const std::size_t sub_bytes = std::size_t(sub_rows) * b.p.dec_width() * 3;
    std::vector<std::vector<uint8_t>> subs, strips;
    for (int i = 0; i < 4; ++i) subs.push_back(random_bytes(sub_bytes, rng));
    const int h = 100, y0 = 2 * h;
    for (int i = 0; i < 16; ++i) strips.push_back(strip_near(lut, b.p.height - y0, rng));
    uint64_t hd = 0, load = 0, score = 0, frames = 0;
    // The element's calls only (not the test's pokes standing in for the CDMA), in CPU time
    // (the machine is shared).
    std::clock_t spent = 0;
    const auto timed = [&](auto&& call) {
        const std::clock_t t0 = std::clock();
        const uint64_t s = b.cpe->last_end();
        const uint64_t e = call(s);
        spent += std::clock() - t0;
        return e - s;
    };
    for (int f = 0; f < 20; ++f, ++frames) {
        for (int i = 0; i < 4; ++i) {
            b.buffer(i % 2).poke(0, subs[std::size_t(i)].data(), sub_bytes);
            hd += timed([&](uint64_t s) {
                return b.cpe->row_sums(s, i % 2, 2 * i, {16, 15, 17}, {60, 40, 80});
            });
        }
        load += timed([&](uint64_t s) { return b.cpe->load_models(s); });
        for (int i = 0; i < 16; ++i) {
            b.buffer(i % 2).poke(0, strips[std::size_t(i)].data(), strips[std::size_t(i)].size());
            score += timed([&](uint64_t s) { return b.cpe->score_strip(s, i % 2, y0); });
        }
    }
    const double ms = 1000.0 * double(spent) / CLOCKS_PER_SEC;
    EXPECT_EQ(k_contents(b), golden_mask(strips[15], y0, b.p.height, lut, b.p));
    EXPECT_EQ(
        stored_sums(*b.cpe, 6 * sub_rows, sub_rows),
        golden_sums(subs[3], sub_rows, b.p.dec_width(), b.p.shift, {16, 15, 17}, {60, 40, 80}));
    std::printf("per element and frame: row_sums %llu cycles a sub-image, load_models %llu, "
                "score_strip %llu a strip (6 models, h = %d); simulation %.3f ms a frame\n",
                (unsigned long long)(hd / frames / 4), (unsigned long long)(load / frames),
                (unsigned long long)(score / frames / 16), h, ms / double(frames));
}

} // namespace
