// HD: S9's non-ground row sums against the spec's test (lnt-algorithm.md S9) on random and
// extreme rows, and its cycles against the schedule written in hd.hpp, worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/hd.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

using lnt::models::coproc::hd;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

using rgb = std::array<int32_t, 3>;

// The spec: g = 0 when (t_k - mu'_k)^2 <= sigma^2'_k for every channel, t = z >> shift.
uint32_t expected_sum(const std::vector<uint8_t>& row, int shift, const rgb& mu, const rgb& var) {
    uint32_t sum = 0;
    for (std::size_t x = 0; x < row.size() / 3; ++x) {
        bool ground = true;
        for (int c = 0; c < 3; ++c) {
            const int64_t d = int64_t(row[3 * x + std::size_t(c)] >> shift) - mu[std::size_t(c)];
            ground = ground && d * d <= var[std::size_t(c)];
        }
        sum += ground ? 0 : 1;
    }
    return sum;
}

void add_stats(std::vector<scripted_word>& s, int shift, const rgb& mu, const rgb& var,
               uint64_t at = 0) {
    s.push_back(lnt::test::command(hd::op_set_stats, uint32_t(shift), at));
    s.push_back(lnt::test::data(uint32_t(mu[0]) | uint32_t(mu[1]) << 8 | uint32_t(mu[2]) << 16));
    for (int c = 0; c < 3; ++c) s.push_back(lnt::test::data(uint32_t(var[std::size_t(c)])));
}

// A row_sum call: the command, then the row's bytes four a word, each word `spacing` cycles
// after the previous (0: as fast as the link takes them).
void add_row(std::vector<scripted_word>& s, const std::vector<uint8_t>& row, uint64_t spacing,
             uint64_t start = 0) {
    const std::size_t cols = row.size() / 3;
    s.push_back(lnt::test::command(hd::op_row_sum, uint32_t(cols), start));
    uint64_t at = start;
    for (std::size_t i = 0; i < row.size(); i += 4) {
        uint32_t word = 0;
        for (std::size_t k = 0; k < 4 && i + k < row.size(); ++k)
            word |= uint32_t(row[i + k]) << (8 * k);
        at += spacing;
        s.push_back(lnt::test::data(word, spacing ? at : 0));
    }
}

std::vector<uint8_t> random_row(std::size_t cols, std::mt19937& rng) {
    std::vector<uint8_t> row(cols * 3);
    for (auto& v : row) v = uint8_t(rng());
    return row;
}

TEST(hd, random_rows_match_the_spec) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    std::mt19937 rng(5);
    std::vector<scripted_word> s;
    std::vector<uint32_t> want;
    // Statistics in the spec's ranges: mu' 0..31, sigma^2' 0..2032 (16256 >> 3); small
    // variances so that both outcomes occur. Several sets: each must replace the last.
    for (int set = 0; set < 4; ++set) {
        const rgb mu{int32_t(rng() % 32), int32_t(rng() % 32), int32_t(rng() % 32)};
        const rgb var{int32_t(rng() % 120), int32_t(rng() % 300), int32_t(rng() % 2033)};
        add_stats(s, 3, mu, var);
        for (int r = 0; r < 3; ++r) {
            const auto row = random_row(320, rng);
            add_row(s, row, 0);
            want.push_back(expected_sum(row, 3, mu, var));
        }
    }
    const auto run = lnt::test::drive(cp, s, want.size());
    ASSERT_EQ(run.results.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
        EXPECT_EQ(run.results[i].word.data, want[i]) << "row " << i;
        EXPECT_TRUE(run.results[i].word.control) << "row " << i;
    }
    EXPECT_EQ(cp.calls(), want.size());
    EXPECT_EQ(cp.stat("pixels"), 320u * want.size());
    // One subtract and three squares a pixel, whether the simulator evaluated or remembered
    // the colour's verdict.
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(cp.slice_ops(k), 320u * want.size()) << k;
}

TEST(hd, extreme_colours_variances_and_ties) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    std::vector<scripted_word> s;
    std::vector<uint32_t> want;
    const auto run_case = [&](int shift, const rgb& mu, const rgb& var,
                              const std::vector<uint8_t>& row) {
        add_stats(s, shift, mu, var);
        add_row(s, row, 0);
        want.push_back(expected_sum(row, shift, mu, var));
    };
    // Colours 0 and 31 (bytes 0..7 and 248..255) against mu' at both ends.
    std::vector<uint8_t> corners;
    for (int i = 0; i < 8 * 4; ++i)
        for (int c = 0; c < 3; ++c)
            corners.push_back(uint8_t(((i >> c) & 1) ? 248 + (i & 7) : (i & 7)));
    for (const rgb& mu : {rgb{0, 0, 0}, rgb{31, 31, 31}, rgb{0, 31, 16}})
        for (const rgb& var : {rgb{0, 0, 0}, rgb{2032, 2032, 2032}, rgb{961, 960, 0}})
            run_case(3, mu, var, corners);
    // Ties: d^2 == sigma^2' is ground-like, one more is not. d = 31 - 0, then d = -5.
    run_case(3, {0, 0, 0}, {961, 961, 961}, std::vector<uint8_t>(12, 255));
    run_case(3, {0, 0, 0}, {960, 961, 961}, std::vector<uint8_t>(12, 255));
    run_case(3, {10, 10, 10}, {25, 25, 25}, std::vector<uint8_t>(12, 5 << 3));
    run_case(3, {10, 10, 10}, {25, 24, 25}, std::vector<uint8_t>(12, 5 << 3));
    // shift 0: t and mu' up to 255, d^2 up to 65025 against the largest 8-bit variance.
    for (const rgb& var :
         {rgb{16256, 16256, 16256}, rgb{65025, 65025, 65025}, rgb{65024, 65025, 65025}})
        run_case(0, {0, 255, 0}, var, {255, 255, 255, 0, 0, 0, 255, 0, 255, 0, 255, 0});
    // A negative sigma^2' (not reachable by the spec, but any int32 is taken): never ground.
    run_case(3, {4, 4, 4}, {-1, 100, 100}, std::vector<uint8_t>(12, 4 << 3));
    const auto run = lnt::test::drive(cp, s, want.size());
    ASSERT_EQ(run.results.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i)
        EXPECT_EQ(run.results[i].word.data, want[i]) << "case " << i;
}

TEST(hd, a_row_whose_bytes_end_inside_a_word) {
    // 5 columns: 15 bytes in four words, the last byte of the last word ignored.
    coproc_registry reg;
    hd cp("hd", reg.scope());
    std::mt19937 rng(9);
    std::vector<scripted_word> s;
    const rgb mu{12, 13, 7}, var{20, 30, 10};
    add_stats(s, 3, mu, var);
    const auto row = random_row(5, rng);
    add_row(s, row, 0);
    s.back().word.data |= 0xab000000u; // garbage in the unused byte
    const auto run = lnt::test::drive(cp, s, 1);
    ASSERT_EQ(run.results.size(), 1u);
    EXPECT_EQ(run.results[0].word.data, expected_sum(row, 3, mu, var));
}

// Words 40 cycles apart: every pixel is done before the next word comes. The last word
// (3j + 2) is taken at T = its put start + the link's latency; its two pixels' D operations
// issue at T + 1 and T + 2, g of the last is ready lD + lQ later, the counter loads it there,
// data_out takes the counter one cycle after, readable a link latency later.
TEST(hd, cycles_follow_the_schedule_when_the_pu_is_slower) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    std::mt19937 rng(1);
    std::vector<scripted_word> s;
    add_stats(s, 3, {10, 11, 12}, {40, 40, 40});
    add_row(s, random_row(320, rng), 40, 100);
    const auto run = lnt::test::drive(cp, s, 1);
    ASSERT_EQ(run.results.size(), 1u);
    const uint64_t lD = cp.latency(0), lQ = cp.latency(1);
    EXPECT_EQ(lD, 2u); // AREG/CREG + PREG, no multiplier
    EXPECT_EQ(lQ, 3u); // AREG/BREG + MREG + PREG
    const uint64_t T = run.put_cycles.back() + cp.from_pu().latency_cycles();
    EXPECT_EQ(run.results[0].readable_cycle, T + 2 + lD + lQ + 1 + cp.to_pu().latency_cycles());
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
}

// Words put as fast as the link takes them: the FSM takes words 3j and 3j+1 a cycle each and
// word 3j+2 in two (its second pixel's D operation is a cycle later), so D issues one pixel a
// cycle from the first data word's take T0: pixel i at T0 + 1 + i. The writer, one word a
// cycle, runs ahead until the FIFO is full and then stalls. The sum leaves at the last issue
// + lD + lQ + 1.
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets) {
    coproc_registry reg(sets);
    hd cp("hd", reg.scope());
    std::mt19937 rng(2);
    std::vector<scripted_word> s;
    const rgb mu{16, 16, 16}, var{50, 60, 70};
    add_stats(s, 3, mu, var);
    const std::size_t first_data = s.size() + 1;
    const auto row = random_row(320, rng);
    add_row(s, row, 0);
    const auto run = lnt::test::drive(cp, s, 1);
    ASSERT_EQ(run.results.size(), 1u);
    EXPECT_EQ(run.results[0].word.data, expected_sum(row, 3, mu, var));
    EXPECT_GT(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t lD = cp.latency(0), lQ = cp.latency(1);
    const uint64_t T0 = run.put_cycles[first_data] + cp.from_pu().latency_cycles();
    const uint64_t last_issue = T0 + 320;
    EXPECT_EQ(run.results[0].readable_cycle,
              last_issue + lD + lQ + 1 + cp.to_pu().latency_cycles());
}

TEST(hd, back_to_back_puts_are_slice_bound_and_stall_the_writer) {
    back_to_back({});
}

TEST(hd, back_to_back_schedule_holds_without_the_input_registers) {
    back_to_back({{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}, {"cp.dsp.ctrlreg", "0"}});
}

TEST(hd, row_sum_before_set_stats_is_a_protocol_error) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(hd::op_row_sum, 4)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(hd, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0),
                 lnt::models::coproc::protocol_error);
}

TEST(hd, a_shift_above_7_is_a_protocol_error) {
    coproc_registry reg;
    hd cp("hd", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(hd::op_set_stats, 8)}, 0),
                 lnt::models::coproc::protocol_error);
}

} // namespace
