// AC: S5's cluster assignment against the spec (lnt-algorithm.md S5 step 1: the L1-nearest
// centroid, lowest index on ties), on random and extreme inputs, and its cycles against the
// schedule in ac.hpp worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/ac.hpp"

#include <gtest/gtest.h>

#include <array>
#include <climits>
#include <cstdlib>
#include <random>

using lnt::models::coproc::ac;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

using colour = std::array<int, 3>; // R, G, B

uint32_t key_of(const colour& t, unsigned bits) {
    return (uint32_t(t[0]) << (2 * bits)) | (uint32_t(t[1]) << bits) | uint32_t(t[2]);
}

// The spec: argmin_k sum_ch |t_ch - c_k,ch|, the lowest k on ties.
unsigned nearest(const colour& t, const std::vector<colour>& c) {
    unsigned best = 0;
    int best_d = INT_MAX;
    for (unsigned k = 0; k < c.size(); ++k) {
        int d = 0;
        for (int ch = 0; ch < 3; ++ch) d += std::abs(t[ch] - c[k][ch]);
        if (d < best_d) best_d = d, best = k;
    }
    return best;
}

struct call {
    std::vector<colour> entries;
    std::vector<colour> centroids;
    unsigned bits = 5;
};

// One assign call's words; `spacing` > 0 puts each word that many cycles after the one before,
// from cycle `at` on (which it advances).
void script(std::vector<scripted_word>& s, const call& c, uint64_t spacing, uint64_t& at) {
    const auto next = [&] { return spacing ? (at += spacing) : 0; };
    const uint32_t depth = uint32_t(c.entries.size());
    s.push_back(lnt::test::command(ac::op_assign, depth, next()));
    s.push_back(lnt::test::data(ac::config_word(unsigned(c.centroids.size()), c.bits), next()));
    for (const colour& k : c.centroids)
        s.push_back(lnt::test::data(
            ac::centroid_word(uint32_t(k[0]), uint32_t(k[1]), uint32_t(k[2])), next()));
    for (uint32_t e = 0; e < depth; e += 2) {
        uint32_t w = key_of(c.entries[e], c.bits);
        // An odd depth's last high half is ignored: fill it with a key that is not zero.
        w |= (e + 1 < depth ? key_of(c.entries[e + 1], c.bits) : 0x5a5a) << 16;
        s.push_back(lnt::test::data(w, next()));
    }
}

std::size_t result_words(const call& c) {
    return (c.entries.size() + 7) / 8;
}

// Checks the clusters of `calls`, whose results are `run`'s words in order, and the end signal
// on each call's last word.
void expect_clusters(const lnt::test::coproc_run& run, const std::vector<call>& calls) {
    std::size_t w = 0;
    for (std::size_t ci = 0; ci < calls.size(); ++ci) {
        const call& c = calls[ci];
        const std::size_t words = result_words(c);
        ASSERT_LE(w + words, run.results.size());
        for (std::size_t e = 0; e < c.entries.size(); ++e) {
            const uint32_t word = run.results[w + e / 8].word.data;
            EXPECT_EQ((word >> (4 * (e % 8))) & 0xf, nearest(c.entries[e], c.centroids))
                << "call " << ci << " entry " << e;
        }
        for (std::size_t i = 0; i < words; ++i)
            EXPECT_EQ(run.results[w + i].word.control, i + 1 == words) << "call " << ci;
        // The unused nibbles of a short last word are 0.
        if (c.entries.size() % 8) {
            EXPECT_EQ(run.results[w + words - 1].word.data >> (4 * (c.entries.size() % 8)), 0u);
        }
        w += words;
    }
    EXPECT_EQ(w, run.results.size());
}

colour random_colour(std::mt19937& rng, unsigned bits) {
    std::uniform_int_distribution<int> v(0, (1 << bits) - 1);
    return {v(rng), v(rng), v(rng)};
}

call random_call(std::mt19937& rng, std::size_t depth, unsigned k, unsigned bits = 5) {
    call c;
    c.bits = bits;
    for (unsigned i = 0; i < k; ++i) c.centroids.push_back(random_colour(rng, bits));
    for (std::size_t i = 0; i < depth; ++i) c.entries.push_back(random_colour(rng, bits));
    return c;
}

lnt::test::coproc_run run_calls(ac& cp, const std::vector<call>& calls, uint64_t spacing = 0) {
    std::vector<scripted_word> s;
    uint64_t at = 0;
    std::size_t words = 0;
    for (const call& c : calls) {
        script(s, c, spacing, at);
        words += result_words(c);
    }
    return lnt::test::drive(cp, s, words);
}

TEST(ac, random_entries_for_k_2_to_6_match_the_spec) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    std::mt19937 rng(5);
    std::vector<call> calls;
    for (unsigned k = 2; k <= 6; ++k) calls.push_back(random_call(rng, 100 + 13 * k, k));
    const auto run = run_calls(cp, calls);
    expect_clusters(run, calls);
    EXPECT_EQ(cp.calls(), calls.size());
    // Per entry: K SUB and K L1 operations; the tournament's CMP operations: one a round.
    uint64_t entries = 0, subs = 0, cmps = 0;
    const unsigned rounds[7] = {0, 0, 1, 2, 2, 3, 3};
    for (const call& c : calls) {
        entries += c.entries.size();
        subs += c.entries.size() * c.centroids.size();
        cmps += c.entries.size() * rounds[c.centroids.size()];
    }
    EXPECT_EQ(cp.slice_ops(ac::sub), subs);
    EXPECT_EQ(cp.slice_ops(ac::l1), subs);
    EXPECT_EQ(cp.slice_ops(ac::cmp), cmps);
}

TEST(ac, larger_k_up_to_16_and_other_channel_widths) {
    // K = 7..16 (two CMP operations in the first round from K = 9); 8-bit channels (shift 0:
    // distances up to 765, R of a 16-bit key always 0) and 3-bit ones.
    coproc_registry reg;
    ac cp("ac", reg.scope());
    std::mt19937 rng(9);
    std::vector<call> calls;
    for (unsigned k : {7u, 8u, 9u, 12u, 16u}) calls.push_back(random_call(rng, 61, k));
    call wide = random_call(rng, 200, 4, 8);
    for (colour& t : wide.entries) t[0] = 0; // a 16-bit key has no R bits left at 8 bits
    wide.centroids = {{255, 0, 0}, {0, 255, 255}, {0, 0, 0}, {128, 128, 128}};
    calls.push_back(wide);
    calls.push_back(random_call(rng, 77, 3, 3));
    const auto run = run_calls(cp, calls);
    expect_clusters(run, calls);
}

TEST(ac, extremes_and_ties) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    std::vector<call> calls;
    // Depth 1, colour 31 against the corners and the centre.
    calls.push_back({{{31, 31, 31}}, {{0, 0, 0}, {16, 16, 16}, {31, 31, 31}}});
    // Colours 0 and 31 only, centroids at the corners: every distance is 0 or 93.
    call corners;
    corners.centroids = {{31, 31, 31}, {0, 0, 0}, {31, 0, 31}, {0, 31, 0}, {31, 31, 0}, {0, 0, 31}};
    for (int i = 0; i < 64; ++i)
        corners.entries.push_back({(i & 1) ? 31 : 0, (i & 2) ? 31 : 0, (i & 4) ? 31 : 0});
    calls.push_back(corners);
    // Ties: equal centroids (always the lowest index), and entries equidistant from two.
    call ties;
    ties.centroids = {{10, 10, 10}, {10, 10, 10}, {20, 10, 10}, {20, 10, 10}, {0, 0, 0}};
    for (int r = 0; r < 32; ++r) ties.entries.push_back({r, 10, 10}); // r = 15 ties 0 and 2
    for (int g = 0; g < 32; ++g) ties.entries.push_back({15, g, 10});
    ties.entries.push_back({5, 5, 5}); // 15 from c0, 15 from c4
    calls.push_back(ties);
    // All distances equal to the first centroid's: the last centroids never win.
    call same;
    same.centroids = {{7, 7, 7}, {7, 7, 7}, {7, 7, 7}};
    for (int i = 0; i < 9; ++i) same.entries.push_back({i, 31 - i, 3 * i});
    calls.push_back(same);
    const auto run = run_calls(cp, calls);
    expect_clusters(run, calls);
    // The spec's answer on the tie cases, independently of `nearest`.
    const std::size_t first_tie_word = result_words(calls[0]) + result_words(calls[1]);
    EXPECT_EQ((run.results[first_tie_word + 15 / 8].word.data >> (4 * (15 % 8))) & 0xf, 0u);
    EXPECT_EQ((run.results[first_tie_word + 64 / 8].word.data >> 0) & 0xf, 0u);
}

TEST(ac, full_depth_8192_back_to_back) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    std::mt19937 rng(13);
    const std::vector<call> calls{random_call(rng, 8192, 3)};
    const auto run = run_calls(cp, calls);
    expect_clusters(run, calls);
    EXPECT_EQ(run.results.size(), 1024u);
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
}

// ac.hpp: an entry whose first SUB issues at s has L_k ready at r_k = s + k + lat0 + lat1; its
// winner is ready at r_j + m * lat2, (j, m) by K: the rounds pair (0,1), (2,3), (4,5) and let
// the odd last one through, each round lat2 after the one before (the bye is ready by then).
//   K = 2: one pair, at r_1.                         (1, 1)
//   K = 3: (0,1) at r_1; (w, 2) at r_1 + lat2.       (1, 2)
//   K = 4: (0,1), (2,3) at r_3; then one more.       (3, 2)
//   K = 5: (0,1), (2,3) at r_3; (w, w); (w, 4).      (3, 3)
//   K = 6: three pairs at r_5; (w, w) bye w; final.  (5, 3)
uint64_t winner_ready(const ac& cp, unsigned k, uint64_t s) {
    const unsigned j[7] = {0, 0, 1, 1, 3, 3, 5}, m[7] = {0, 0, 1, 2, 2, 3, 3};
    const uint64_t r = s + j[k] + cp.latency(ac::sub) + cp.latency(ac::l1);
    return r + m[k] * cp.latency(ac::cmp);
}

TEST(ac, cycles_follow_the_schedule_when_the_pu_is_slower) {
    // Words 60 cycles apart: the FSM is idle when each arrives. A key word latched at L (its
    // put + the link's latency) starts its low entry at L + 1 and its high one at L + 1 + K;
    // a call's result word leaves when its last entry's winner is ready.
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_EQ(cp.latency(ac::sub), 2u); // AREG + PREG (C: CREG + PREG, OPMODEREG + PREG)
    EXPECT_EQ(cp.latency(ac::l1), 4u);  // DREG + ADREG + MREG + PREG
    EXPECT_EQ(cp.latency(ac::cmp), 2u);
    std::mt19937 rng(21);
    std::vector<call> calls;
    for (unsigned k = 2; k <= 6; ++k) calls.push_back(random_call(rng, k % 2 ? 5 : 8, k));
    const auto run = run_calls(cp, calls, 60);
    expect_clusters(run, calls);
    const uint64_t in = cp.from_pu().latency_cycles(), out = cp.to_pu().latency_cycles();
    std::size_t word = 0, result = 0;
    for (const call& c : calls) {
        const unsigned k = unsigned(c.centroids.size());
        const std::size_t depth = c.entries.size();
        word += 2 + k + (depth + 1) / 2; // this call's last word is word - 1
        const uint64_t L = run.put_cycles[word - 1] + in;
        const uint64_t s = L + 1 + (depth % 2 ? 0 : k); // the last entry: high half if even
        result += result_words(c);
        EXPECT_EQ(run.results[result - 1].readable_cycle, winner_ready(cp, k, s) + out)
            << "K = " << k;
    }
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
}

// Back to back: the first key word is latched when it is readable (head words take a cycle
// each); the FSM then takes a key word every 2K cycles, so entry e starts at L0 + 1 + K e,
// and result word j leaves when entry 8j + 7's winner is ready (the output is free: words are
// 8K cycles apart).
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets, unsigned k,
                  std::size_t depth) {
    coproc_registry reg(sets);
    ac cp("ac", reg.scope());
    std::mt19937 rng(k * 100 + unsigned(depth));
    const std::vector<call> calls{random_call(rng, depth, k)};
    const auto run = run_calls(cp, calls);
    expect_clusters(run, calls);
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t in = cp.from_pu().latency_cycles(), out = cp.to_pu().latency_cycles();
    const uint64_t L0 = run.put_cycles[2 + k] + in;
    for (std::size_t j = 0; j < run.results.size(); ++j) {
        const uint64_t last = std::min(8 * j + 7, depth - 1);
        EXPECT_EQ(run.results[j].readable_cycle, winner_ready(cp, k, L0 + 1 + k * last) + out)
            << "word " << j;
    }
}

TEST(ac, back_to_back_puts_take_k_cycles_an_entry_and_stall_the_writer) {
    back_to_back({}, 3, 256);
}

TEST(ac, back_to_back_schedule_holds_for_k_6_and_an_odd_depth) {
    back_to_back({}, 6, 101);
}

TEST(ac, back_to_back_schedule_holds_without_mreg) {
    back_to_back({{"cp.dsp.mreg", "0"}}, 4, 120); // L1 latency 3
}

TEST(ac, back_to_back_schedule_holds_without_preg) {
    back_to_back({{"cp.dsp.preg", "0"}}, 5, 64); // nothing feeds P back; CMP latency 1
}

TEST(ac, rejects_depth_0) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(ac::op_assign, 0)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(ac, rejects_depth_above_8192) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(ac::op_assign, 8193)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(ac, rejects_k_1) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_THROW(
        lnt::test::drive(
            cp, {lnt::test::command(ac::op_assign, 4), lnt::test::data(ac::config_word(1, 5))}, 0),
        lnt::models::coproc::protocol_error);
}

TEST(ac, rejects_a_command_inside_a_call) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(ac::op_assign, 4),
                                   lnt::test::data(ac::config_word(2, 5)),
                                   lnt::test::command(ac::op_assign, 4)},
                                  0),
                 lnt::models::coproc::protocol_error);
}

TEST(ac, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    ac cp("ac", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0),
                 lnt::models::coproc::protocol_error);
}

} // namespace
