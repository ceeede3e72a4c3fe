// RGBfil: one channel's S1 filter row against the spec's formula (lnt-algorithm.md S1), on
// random and extreme rows, and its cycles against the schedule in rgbfil.hpp worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/rgbfil.hpp"
#include "models/memory/bram.hpp"
#include "models/microblaze/microblaze.hpp"

#include <gtest/gtest.h>

#include <random>

using lnt::models::coproc::rgbfil;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

int reflect(int i, int n) {
    if (i < 0) return -i;
    if (i >= n) return 2 * n - 2 - i;
    return i;
}

// rows[t][x]: the five tap rows of one channel. The spec: (sum w[a] w[b] f + 128) >> 8.
std::vector<uint8_t> expected_row(const std::vector<std::vector<uint8_t>>& rows) {
    const int w[5] = {1, 4, 6, 4, 1};
    const int W = int(rows[0].size());
    std::vector<uint8_t> out(std::size_t(W / 2));
    for (int j = 0; j < W / 2; ++j) {
        int sum = 0;
        for (int a = 0; a < 5; ++a)
            for (int b = 0; b < 5; ++b) sum += w[a] * w[b] * rows[a][reflect(2 * j - 2 + b, W)];
        out[std::size_t(j)] = uint8_t((sum + 128) >> 8);
    }
    return out;
}

// The words of one filter_row call: per group of four columns, five tap words.
std::vector<scripted_word> script(const std::vector<std::vector<uint8_t>>& rows, uint64_t spacing) {
    const int W = int(rows[0].size());
    std::vector<scripted_word> s{lnt::test::command(rgbfil::op_filter_row, uint32_t(W))};
    uint64_t at = 0;
    for (int g = 0; g < W / 4; ++g)
        for (int t = 0; t < 5; ++t) {
            uint32_t word = 0;
            for (int k = 0; k < 4; ++k)
                word |= uint32_t(rows[t][std::size_t(4 * g + k)]) << (8 * k);
            at += spacing;
            s.push_back(lnt::test::data(word, spacing ? at : 0));
        }
    return s;
}

std::vector<uint8_t> unpack(const lnt::test::coproc_run& r) {
    std::vector<uint8_t> out;
    for (const auto& w : r.results)
        for (int k = 0; k < 4; ++k) out.push_back(uint8_t(w.word.data >> (8 * k)));
    return out;
}

std::vector<std::vector<uint8_t>> random_rows(int W, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::vector<uint8_t>> rows(5, std::vector<uint8_t>(std::size_t(W)));
    for (auto& r : rows)
        for (auto& v : r) v = uint8_t(rng());
    return rows;
}

TEST(rgbfil, random_row_matches_the_spec_and_ends_with_the_end_signal) {
    coproc_registry reg;
    rgbfil cp("rgbfil", reg.scope());
    const auto rows = random_rows(64, 7);
    const auto run = lnt::test::drive(cp, script(rows, 0), 64 / 8);
    EXPECT_EQ(unpack(run), expected_row(rows));
    for (std::size_t i = 0; i < run.results.size(); ++i)
        EXPECT_EQ(run.results[i].word.control, i + 1 == run.results.size()) << i;
    EXPECT_EQ(cp.calls(), 1u);
    // 18 operations a group of four columns, 6 for the drain, on the one slice.
    EXPECT_EQ(cp.slice_ops(0), 18u * (64 / 4) + 6);
}

TEST(rgbfil, extreme_rows_full_width) {
    // All 255 gives the largest sums (4080 a column, 65408 with rounding a lane); alternating
    // 0/255 columns and rows exercise the borders' reflection.
    coproc_registry reg;
    rgbfil cp("rgbfil", reg.scope());
    const int W = 640;
    std::vector<std::vector<uint8_t>> full(5, std::vector<uint8_t>(W, 255));
    std::vector<std::vector<uint8_t>> checker(5, std::vector<uint8_t>(W));
    for (int t = 0; t < 5; ++t)
        for (int x = 0; x < W; ++x) checker[t][std::size_t(x)] = uint8_t(((x + t) % 2) * 255);
    auto s = script(full, 0);
    const auto s2 = script(checker, 0);
    s.insert(s.end(), s2.begin(), s2.end());
    const auto run = lnt::test::drive(cp, s, 2 * W / 8);
    auto want = expected_row(full);
    const auto want2 = expected_row(checker);
    want.insert(want.end(), want2.begin(), want2.end());
    EXPECT_EQ(unpack(run), want);
    EXPECT_EQ(cp.calls(), 2u);
}

TEST(rgbfil, cycles_follow_the_schedule_when_the_pu_is_slower) {
    // Words 40 cycles apart: every group is done before the next word. After the last word is
    // latched at cycle L (its put start + the link's latency), chain 2 issues its last
    // operation at L + 12, the last pair of outputs at L + 12 + lat .. L + 17 + lat, the drain
    // at L + 18 + lat .. L + 23 + lat, ready `lat` later; the last word leaves then and is
    // readable a link latency after.
    coproc_registry reg;
    rgbfil cp("rgbfil", reg.scope());
    const int W = 32;
    const auto rows = random_rows(W, 11);
    const auto run = lnt::test::drive(cp, script(rows, 40), W / 8);
    ASSERT_EQ(run.results.size(), std::size_t(W / 8));
    const unsigned lat = cp.latency(0);
    EXPECT_EQ(lat, 2u); // AREG + PREG: no multiplier in this slice
    const uint64_t link = cp.from_pu().latency_cycles();
    const uint64_t L = run.put_cycles.back() + link;
    const uint64_t sent = L + 23 + 2 * lat;
    EXPECT_EQ(run.results.back().readable_cycle, sent + cp.to_pu().latency_cycles());
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
}

// Put as fast as the link allows, so the slice is the bottleneck and the writer stalls on the
// full FIFO. The schedule (rgbfil.hpp): group n's chain 1 starts at s_n, chain 2 ends at
// s_n + 11, its sums are ready `lat` later and the horizontal pair runs s_n + 11 + lat ..
// s_n + 16 + lat; the FSM latches the next five words from s_n + 11 (the taps are free), so
// chain 1 of group n + 1 waits for the slice: s_{n+1} = s_n + 17 + lat. Group 0's chain 1
// starts after its five words are latched (one a cycle from the first). The drain follows the
// last pair: s + 17 + lat .. s + 22 + lat, ready `lat` later, readable a link latency after.
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets) {
    coproc_registry reg(sets);
    rgbfil cp("rgbfil", reg.scope());
    const int W = 256;
    const auto rows = random_rows(W, 3);
    const auto run = lnt::test::drive(cp, script(rows, 0), W / 8);
    EXPECT_EQ(unpack(run), expected_row(rows));
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t lat = cp.latency(0), groups = W / 4;
    const uint64_t first_word = run.put_cycles[1] + cp.from_pu().latency_cycles();
    const uint64_t s_last = first_word + 5 + (17 + lat) * (groups - 1);
    EXPECT_EQ(run.results.back().readable_cycle,
              s_last + 22 + 2 * lat + cp.to_pu().latency_cycles());
}

TEST(rgbfil, back_to_back_puts_are_slice_bound_and_stall_the_writer) {
    back_to_back({});
}

TEST(rgbfil, back_to_back_schedule_holds_without_the_input_registers) {
    // Latency 1 (PREG only): A:B, C and the controls all unregistered.
    back_to_back({{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}, {"cp.dsp.ctrlreg", "0"}});
}

TEST(rgbfil, rejects_a_width_it_cannot_pack_and_data_without_a_command) {
    coproc_registry reg;
    rgbfil cp("rgbfil", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(rgbfil::op_filter_row, 12)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(rgbfil, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    rgbfil cp("rgbfil", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0),
                 lnt::models::coproc::protocol_error);
}

// A PU streaming rows with put_stream hands the co-processor bursts (on_burst, chains
// evaluated a configuration at a time); one putting word by word takes the FSM's word path.
// Both must give the same results, times and statistics: the co-processor's, its links' and
// the PU's. Rows of two widths, a PU loop of two cycles a word (the slice sets the pace, the
// FIFO fills and puts stall; bursts of the depth, 8, straddle groups of 5 words) and results
// got only after each row.
TEST(rgbfil, bursts_from_put_stream_are_the_word_path) {
    coproc_registry reg({{"stream.fsl_in.depth", "8"}, {"words.fsl_in.depth", "8"}});
    rgbfil stream("stream", reg.scope("stream")), words("words", reg.scope("words"));
    using lnt::models::microblaze;
    microblaze pa("pa", reg.scope("pa")), pb("pb", reg.scope("pb"));
    lnt::models::axi_bram sa("sa", reg.scope("sa")), sb("sb", reg.scope("sb"));
    pa.dp().socket.bind(sa.socket());
    pb.dp().socket.bind(sb.socket());
    pa.connect_fsl_master(0, stream.from_pu());
    pa.connect_fsl_slave(0, stream.to_pu());
    pb.connect_fsl_master(0, words.from_pu());
    pb.connect_fsl_slave(0, words.to_pu());
    const std::vector<int> widths = {64, 32, 64};
    std::vector<std::vector<std::vector<uint8_t>>> rows;
    for (std::size_t r = 0; r < widths.size(); ++r)
        rows.push_back(random_rows(widths[r], unsigned(100 + r)));
    const lnt::models::op_mix trip{1, 0, 0, 0, 0, 0, 0, 0}; // 2 cycles a word: the slice is slower
    std::vector<uint32_t> got_a, got_b;
    uint64_t end_a = 0, end_b = 0;
    const auto firmware = [&](bool burst, std::vector<uint32_t>& got, uint64_t& end) {
        return [&, burst](microblaze& m) {
            for (const auto& row : rows) {
                const auto s = script(row, 0);
                m.put(0, s[0].word.data, true);
                std::vector<uint32_t> data;
                for (std::size_t k = 1; k < s.size(); ++k) data.push_back(s[k].word.data);
                if (burst) {
                    m.put_stream(0, data.data(), data.size(), trip);
                } else {
                    for (const uint32_t w : data) {
                        m.charge(trip);
                        m.put(0, w);
                    }
                }
                for (std::size_t k = 0; k < row[0].size() / 8; ++k) got.push_back(m.get(0).data);
            }
            end = m.cycle();
        };
    };
    pa.run(firmware(true, got_a, end_a));
    pb.run(firmware(false, got_b, end_b));
    sc_core::sc_start();
    std::vector<uint32_t> want;
    for (const auto& row : rows) {
        const auto out = expected_row(row);
        for (std::size_t k = 0; k < out.size(); k += 4)
            want.push_back(uint32_t(out[k]) | uint32_t(out[k + 1]) << 8 |
                           uint32_t(out[k + 2]) << 16 | uint32_t(out[k + 3]) << 24);
    }
    EXPECT_EQ(got_a, want);
    EXPECT_EQ(got_b, want);
    EXPECT_EQ(end_a, end_b);
    EXPECT_GT(stream.from_pu().full_stall_cycles(), 0u); // the FIFO filled within bursts
    const auto same_stats = [](const lnt::models::component& x, const lnt::models::component& y) {
        EXPECT_EQ(x.statistics(), y.statistics()) << x.name() << " vs " << y.name();
    };
    same_stats(stream, words);
    same_stats(stream.from_pu(), words.from_pu());
    same_stats(stream.to_pu(), words.to_pu());
    same_stats(pa, pb);
    EXPECT_EQ(stream.slice_ops(0), words.slice_ops(0));
    EXPECT_EQ(stream.slice_ops(0), 18u * (64 + 32 + 64) / 4 + 6 * 3);
}

} // namespace
