// CMS: S6's covariance matrix sums against the spec (lnt-algorithm.md S6: CMS_k[a][b] =
// sum_{C(i)=k} n_i d_a d_b with d = t - c_k, then CMS_k[a][a] += W_k), on random and extreme
// inputs, and its cycles against the schedule in cms.hpp worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/cms.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

using lnt::models::coproc::cms;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

using colour = std::array<int, 3>;   // R, G, B
using sums = std::array<int64_t, 6>; // [00, 01, 02, 11, 12, 22]

struct entry {
    colour t;
    unsigned cluster;
    uint32_t n;
};

struct call {
    std::vector<entry> entries;
    std::vector<colour> centroids;
    unsigned bits = 5;
};

uint32_t key_of(const colour& t, unsigned bits) {
    return (uint32_t(t[0]) << (2 * bits)) | (uint32_t(t[1]) << bits) | uint32_t(t[2]);
}

std::vector<int64_t> weights(const call& c) {
    std::vector<int64_t> w(c.centroids.size(), 0);
    for (const entry& e : c.entries) w[e.cluster] += e.n;
    return w;
}

// The spec, with the regularisation.
std::vector<sums> expected(const call& c) {
    std::vector<sums> s(c.centroids.size(), sums{});
    const int pa[6] = {0, 0, 0, 1, 1, 2}, pb[6] = {0, 1, 2, 1, 2, 2};
    for (const entry& e : c.entries) {
        int64_t d[3];
        for (int ch = 0; ch < 3; ++ch) d[ch] = e.t[ch] - c.centroids[e.cluster][ch];
        for (int i = 0; i < 6; ++i) s[e.cluster][i] += int64_t(e.n) * d[pa[i]] * d[pb[i]];
    }
    const auto w = weights(c);
    for (std::size_t k = 0; k < s.size(); ++k)
        for (int i : {0, 3, 5}) s[k][i] += w[k];
    return s;
}

// Where the words of a call are in the script: the first cluster word and each weight word.
struct layout {
    std::size_t first_cluster_word = 0;
    std::vector<std::size_t> weight_word;
};

// One call: the entry words back to back; the weight words each 60 cycles after an upper bound
// of the entries' end (`clock`, advanced), so that each readout finds the FSM idle and the
// reader drains the output between them; with `first_weight_now` weight 0 follows at once.
layout script(std::vector<scripted_word>& s, const call& c, uint64_t& clock,
              bool first_weight_now = false) {
    layout l;
    const uint32_t depth = uint32_t(c.entries.size());
    s.push_back(lnt::test::command(cms::op_cms, depth));
    s.push_back(lnt::test::data(cms::config_word(unsigned(c.centroids.size()), c.bits)));
    for (const colour& k : c.centroids)
        s.push_back(
            lnt::test::data(cms::centroid_word(uint32_t(k[0]), uint32_t(k[1]), uint32_t(k[2]))));
    l.first_cluster_word = s.size();
    std::size_t words = 2 + c.centroids.size();
    for (uint32_t g = 0; g < depth; g += 8) {
        uint32_t clusters = 0;
        for (uint32_t i = g; i < std::min(depth, g + 8); ++i)
            clusters |= uint32_t(c.entries[i].cluster) << (4 * (i - g));
        s.push_back(lnt::test::data(clusters));
        for (uint32_t i = g; i < std::min(depth, g + 8); i += 2) {
            const bool two = i + 1 < depth;
            s.push_back(
                lnt::test::data(key_of(c.entries[i].t, c.bits) |
                                (two ? key_of(c.entries[i + 1].t, c.bits) << 16 : 0x7a7au << 16)));
            s.push_back(
                lnt::test::data(c.entries[i].n | (two ? c.entries[i + 1].n << 16 : 0x1234u << 16)));
            words += 2;
        }
        ++words;
    }
    clock += 2 * words + 100;
    const auto w = weights(c);
    for (std::size_t k = 0; k < w.size(); ++k) {
        l.weight_word.push_back(s.size());
        const bool now = first_weight_now && k == 0;
        if (!now) clock += 60;
        s.push_back(lnt::test::data(uint32_t(w[k]), now ? 0 : clock));
    }
    clock += 60;
    return l;
}

void expect_sums(const lnt::test::coproc_run& run, const std::vector<call>& calls) {
    std::size_t r = 0;
    for (std::size_t ci = 0; ci < calls.size(); ++ci) {
        const auto want = expected(calls[ci]);
        ASSERT_LE(r + 6 * want.size(), run.results.size());
        for (std::size_t k = 0; k < want.size(); ++k)
            for (int i = 0; i < 6; ++i, ++r) {
                EXPECT_EQ(int64_t(int32_t(run.results[r].word.data)), want[k][std::size_t(i)])
                    << "call " << ci << " cluster " << k << " element " << i;
                EXPECT_EQ(run.results[r].word.control, k + 1 == want.size() && i == 5);
            }
    }
    EXPECT_EQ(r, run.results.size());
}

call random_call(std::mt19937& rng, std::size_t depth, unsigned k, unsigned bits = 5,
                 uint32_t max_n = 40) {
    std::uniform_int_distribution<int> v(0, (1 << bits) - 1);
    std::uniform_int_distribution<unsigned> cl(0, k - 1);
    std::uniform_int_distribution<uint32_t> n(1, max_n);
    call c;
    c.bits = bits;
    for (unsigned i = 0; i < k; ++i) c.centroids.push_back({v(rng), v(rng), v(rng)});
    for (std::size_t i = 0; i < depth; ++i)
        c.entries.push_back({{v(rng), v(rng), v(rng)}, cl(rng), n(rng)});
    return c;
}

std::vector<layout> script_calls(std::vector<scripted_word>& s, const std::vector<call>& calls,
                                 bool first_weight_now = false) {
    std::vector<layout> l;
    uint64_t clock = 0;
    for (const call& c : calls) l.push_back(script(s, c, clock, first_weight_now));
    return l;
}

lnt::test::coproc_run run_calls(cms& cp, const std::vector<call>& calls) {
    std::vector<scripted_word> s;
    script_calls(s, calls);
    std::size_t words = 0;
    for (const call& c : calls) words += 6 * c.centroids.size();
    return lnt::test::drive(cp, s, words);
}

TEST(cms, random_entries_for_k_2_to_6_match_the_spec) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    std::mt19937 rng(3);
    std::vector<call> calls;
    for (unsigned k = 2; k <= 6; ++k) calls.push_back(random_call(rng, 90 + 7 * k, k));
    const auto run = run_calls(cp, calls);
    expect_sums(run, calls);
    EXPECT_EQ(cp.calls(), calls.size());
    uint64_t entries = 0, clusters = 0;
    for (const call& c : calls) entries += c.entries.size(), clusters += c.centroids.size();
    EXPECT_EQ(cp.slice_ops(cms::sub), entries);
    for (unsigned e = 0; e < cms::elements; ++e) {
        EXPECT_EQ(cp.slice_ops(cms::prod(e)), entries);
        EXPECT_EQ(cp.slice_ops(cms::macc(e)), entries + clusters); // + one readout a cluster
    }
}

TEST(cms, clusters_in_runs_alternating_and_empty) {
    // Runs of one cluster (P accumulates), alternation every entry (the partial-sum registers
    // every time), K = 6 with clusters 1 and 4 empty, and K up to 16.
    coproc_registry reg;
    cms cp("cms", reg.scope());
    std::mt19937 rng(17);
    std::vector<call> calls;
    call runs = random_call(rng, 120, 3);
    for (std::size_t i = 0; i < runs.entries.size(); ++i)
        runs.entries[i].cluster = unsigned(i / 40);
    calls.push_back(runs);
    call alt = random_call(rng, 77, 2);
    for (std::size_t i = 0; i < alt.entries.size(); ++i) alt.entries[i].cluster = unsigned(i % 2);
    calls.push_back(alt);
    call empty = random_call(rng, 50, 6);
    for (entry& e : empty.entries)
        if (e.cluster == 1 || e.cluster == 4) e.cluster = 5;
    calls.push_back(empty);
    calls.push_back(random_call(rng, 99, 16));
    calls.push_back(random_call(rng, 33, 4, 3));
    const auto run = run_calls(cp, calls);
    expect_sums(run, calls);
}

TEST(cms, extremes_fit_the_result_words) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    std::vector<call> calls;
    // All 8192 pixels in one bin, colour 31, centroid 0 (and the other cluster empty).
    calls.push_back({{{{31, 31, 31}, 0, 8192}}, {{0, 0, 0}, {31, 31, 31}}});
    // 8-bit channels (shift 0): |d| = 255 with the largest count, signs mixed. A 16-bit key has
    // no R bits left: t_R = 0.
    calls.push_back({{{{0, 255, 0}, 1, 8192}}, {{0, 0, 0}, {255, 0, 255}}, 8});
    // Depth 8192, one pixel each, colours 0 and 31 against centroids 31 and 0.
    call full;
    full.centroids = {{31, 31, 31}, {0, 0, 0}, {0, 31, 0}};
    for (int i = 0; i < 8192; ++i)
        full.entries.push_back(
            {{(i & 1) ? 31 : 0, (i & 2) ? 31 : 0, (i & 4) ? 31 : 0}, unsigned((i >> 3) % 3), 1});
    calls.push_back(full);
    const auto run = run_calls(cp, calls);
    expect_sums(run, calls);
    // Independently of `expected`: 8192 * 31^2 + 8192 on the first diagonal.
    EXPECT_EQ(run.results[0].word.data, 8192u * 961u + 8192u);
    EXPECT_EQ(int32_t(run.results[12 + 6 + 1].word.data), -8192 * 65025); // [01] = (-255)(255)
}

// The six words of a readout from result `r` on: readable one a cycle from `first`; the bench's
// reader starts each get when the word is readable, or when its previous get has ended.
void expect_six(cms& cp, const lnt::test::coproc_run& run, std::size_t r, uint64_t first) {
    uint64_t start = 0;
    for (uint64_t e = 0; e < 6; ++e) {
        start = std::max(first + e, e ? start + cp.to_pu().get_cycles() : 0);
        EXPECT_EQ(run.results[r + e].readable_cycle, start) << "word " << r + e;
    }
}

// A weight word latched at L, the FSM idle and the entries long done: the six readout
// operations issue at L + 1 and are ready lat M later; the words leave one a cycle from then
// and are readable a link latency after.
TEST(cms, readout_follows_the_schedule) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    EXPECT_EQ(cp.latency(cms::sub), 2u);
    EXPECT_EQ(cp.latency(cms::prod(0)), 3u); // AREG + MREG + PREG
    EXPECT_EQ(cp.latency(cms::macc(0)), 3u);
    std::mt19937 rng(23);
    const std::vector<call> calls{random_call(rng, 3, 2), random_call(rng, 20, 5)};
    std::vector<scripted_word> s;
    const auto layouts = script_calls(s, calls);
    const auto run = lnt::test::drive(cp, s, 6 * (2 + 5));
    expect_sums(run, calls);
    const uint64_t in = cp.from_pu().latency_cycles(), out = cp.to_pu().latency_cycles();
    const uint64_t lm = cp.latency(cms::macc(0));
    std::size_t r = 0;
    for (const layout& l : layouts)
        for (std::size_t idx : l.weight_word) {
            const uint64_t L = run.put_cycles[idx] + in;
            expect_six(cp, run, r, L + 1 + lm + out);
            r += 6;
        }
}

// Back to back: the first cluster word is latched when readable (X0). A group of eight takes
// 13 cycles (cluster word; per pair: key, SUB, count), so group g's cluster word is latched at
// X0 + 13 g and its entry i's SUB issues at X + 2 + 3 (i / 2) + i % 2. The last entry's MACC
// issues lat0 + latP after its SUB (never waiting for a partial-sum register at this pace); when
// it is in cluster 0, the readout of cluster 0 (its weight word right behind) waits for that
// MACC's sum, lat M, then takes lat M itself.
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets,
                  std::size_t depth, unsigned k) {
    coproc_registry reg(sets);
    cms cp("cms", reg.scope());
    std::mt19937 rng(unsigned(depth) + k);
    call c = random_call(rng, depth, k, 5, 8192 / unsigned(depth));
    // The last three in clusters 0, 1, 0: the last one reads cluster 0's register in the cycle
    // it becomes final (3 cycles after the entry before the 1, the pair spacing), no later.
    c.entries[depth - 3].cluster = 0;
    c.entries[depth - 2].cluster = 1;
    c.entries[depth - 1].cluster = 0;
    std::vector<scripted_word> s;
    const auto l = script_calls(s, {c}, true);
    const auto run = lnt::test::drive(cp, s, 6 * k);
    expect_sums(run, {c});
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t in = cp.from_pu().latency_cycles(), out = cp.to_pu().latency_cycles();
    const uint64_t l0 = cp.latency(cms::sub), lp = cp.latency(cms::prod(0)),
                   lm = cp.latency(cms::macc(0));
    const uint64_t X0 = run.put_cycles[l[0].first_cluster_word] + in;
    const uint64_t last = depth - 1, i = last % 8;
    const uint64_t sub_last = X0 + 13 * (last / 8) + 2 + 3 * (i / 2) + i % 2;
    const uint64_t macc_ready = sub_last + l0 + lp + lm;
    expect_six(cp, run, 0, macc_ready + lm + out);
}

TEST(cms, back_to_back_puts_take_13_cycles_a_group_and_stall_the_writer) {
    back_to_back({}, 256, 3);
}

TEST(cms, back_to_back_schedule_holds_for_a_short_last_group) {
    back_to_back({}, 101, 6); // the last group's last pair has one entry
}

TEST(cms, back_to_back_schedule_holds_without_mreg) {
    back_to_back({{"cp.dsp.mreg", "0"}}, 64, 4);
}

TEST(cms, rejects_a_cluster_outside_k) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(cms::op_cms, 2),
                                   lnt::test::data(cms::config_word(3, 5)), lnt::test::data(0),
                                   lnt::test::data(0), lnt::test::data(0), lnt::test::data(0x30),
                                   lnt::test::data(0)},
                                  0),
                 lnt::models::coproc::protocol_error);
}

TEST(cms, rejects_depth_0) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(cms::op_cms, 0)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(cms, rejects_a_weight_wider_than_a) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(cms::op_cms, 1),
                                   lnt::test::data(cms::config_word(2, 5)), lnt::test::data(0),
                                   lnt::test::data(0), lnt::test::data(0), lnt::test::data(1),
                                   lnt::test::data(1), lnt::test::data(1u << 24)},
                                  0),
                 lnt::models::coproc::protocol_error);
}

TEST(cms, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    cms cp("cms", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0),
                 lnt::models::coproc::protocol_error);
}

} // namespace
