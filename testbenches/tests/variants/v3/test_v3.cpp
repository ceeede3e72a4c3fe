// Variant V3 beyond what every variant is checked for (variants/common): PU0 is V2's (the same
// S1, cycle for cycle), the control FSMs keep PU0's protocol (a corrupted word is detected, not
// a crash), a fault in an element's own memory reaches the results, and every element reports
// its statistics.
#include "testbench/faults.hpp"
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>

#include <map>

using namespace lnt;
using namespace lnt::test;

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

variant_run run_v3(const std::vector<streams::frame>& in, const std::vector<std::string>& faults) {
    config::registry reg;
    testbench::run_options o;
    for (const std::string& s : faults) o.faults.push_back(testbench::parse_fault(s));
    std::size_t next = 0;
    return run_variant(
        "v3", reg, lnt_params{},
        [&](streams::frame& f) {
            if (next == in.size()) return false;
            f = in[next++];
            return true;
        },
        o);
}

std::map<std::pair<std::string, std::string>, uint64_t> stats_of(const variant_run& run) {
    std::map<std::pair<std::string, std::string>, uint64_t> stats;
    for (const models::stat_row& r : run.components) stats[{r.component, r.stat}] = r.value;
    return stats;
}

const stage_record& record(const variant_run& run, int frame, const std::string& stage) {
    for (const stage_record& r : run.stages)
        if (r.frame == frame && r.stage == stage) return r;
    throw std::runtime_error("no " + stage + " record for frame " + std::to_string(frame));
}

} // namespace

TEST(v3, s1_takes_v2s_cycles) {
    // PU0, its RGBfil co-processors, the CDMA and the crossbar are V2's, and during S1 neither
    // processing system touches the bus (V2's PUs sleep on their mailboxes, V3's elements are on
    // no bus): S1 is the same computation on the same data, so the same cycles, frame by frame.
    const stream_input in = synthetic_input(3);
    child_run v2([&] { return run_summary(in, {}, "v2"); });
    const std::string v3 = run_summary(in, {}, "v3");
    bool ok = false;
    const std::string v2_summary = v2.result(ok);
    ASSERT_TRUE(ok) << v2_summary;
    const auto a = stage_cycles(v2_summary), b = stage_cycles(v3);
    int compared = 0;
    for (const auto& [key, cycles] : a) {
        if (std::get<1>(key) != "S1") continue;
        const auto it = b.find(key);
        ASSERT_NE(it, b.end()) << "S1 of frame " << std::get<0>(key) << " missing in V3";
        EXPECT_EQ(it->second, cycles) << "S1 of frame " << std::get<0>(key);
        ++compared;
    }
    EXPECT_EQ(compared, 3);
    EXPECT_TRUE(summary_mismatches(v3).empty());
}

TEST(v3, every_element_reports_its_work) {
    const stream_input in = synthetic_input(2);
    const variant_run run = run_v3(in.frames, {});
    ASSERT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    const auto stats = stats_of(run);
    // CPE1: S2-S8 each a job, per valid frame; the scoring elements: a job per sub-image, the
    // horizon (first element), the models and a job per strip.
    int valid = 0;
    for (const streams::frame& f : in.frames) valid += f.roi_valid ? 1 : 0;
    EXPECT_EQ(stats.at({"v3.cpe1", "jobs"}), uint64_t(7 * valid));
    const uint64_t subs = uint64_t(in.p.dec_height()) / 30 / 2,
                   strips = uint64_t(in.p.width) / 20 / 2;
    EXPECT_EQ(stats.at({"v3.cpe2", "jobs"}), 2 * (subs + 1 + 1 + strips));
    EXPECT_EQ(stats.at({"v3.cpe3", "jobs"}), 2 * (subs + 1 + strips));
    for (const char* e : {"v3.cpe1", "v3.cpe2", "v3.cpe3"}) {
        SCOPED_TRACE(e);
        EXPECT_GT(stats.at({e, "busy_cycles"}), 0u);
        EXPECT_GT(stats.at({e, "idle_cycles"}), 0u);
        EXPECT_TRUE(stats.count({e, "stall_cycles"}));
    }
}

// PU0's first word to CPE1 is msg_roi_ready | valid; incremented, it says the ROI is invalid,
// so CPE1 never frees M and PU0 waits for it forever: the run stops and says who waits on what.
TEST(v3, a_corrupted_roi_ready_word_hangs_and_is_detected) {
    const stream_input in = synthetic_input(2);
    const variant_run r = run_v3(in.frames, {"mailbox:v3.mb_pu0_cpe1@0"});
    ASSERT_EQ(r.faults.size(), 1u);
    EXPECT_TRUE(r.faults[0].fired);
    EXPECT_EQ(r.outcome, "detected");
    EXPECT_TRUE(contains(r.detection, "stopped after 1 of 2 frames")) << r.detection;
    EXPECT_TRUE(contains(r.detection, "pu0 waits for")) << r.detection;
    EXPECT_TRUE(contains(r.detection, "cpe1 waits for")) << r.detection;
}

// Word 1 from PU0 to CPE2 is the sub-image message for buffer 1; incremented it names buffer 2,
// which the control FSM refuses instead of indexing past its buffers.
TEST(v3, a_corrupted_buffer_number_is_detected_not_a_crash) {
    const stream_input in = synthetic_input(1);
    const variant_run r = run_v3(in.frames, {"mailbox:v3.mb_pu0_cpe2@1"});
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "detected");
    EXPECT_TRUE(contains(r.detection, "v3.cpe2: buffer 2")) << r.detection;
}

TEST(v3, a_flip_in_cpe1s_histogram_reaches_the_results) {
    // Between S2 (which builds the histogram in CPE1's BRAMs) and S5 (which reads it back),
    // entry 0's count loses or gains 256 (bit 0 of its high byte): the histogram the testbench
    // reads back differs from golden's, and so does what K-means makes of it. The window comes
    // from a clean run of the same frame.
    const stream_input in = synthetic_input(1);
    ASSERT_TRUE(in.frames[0].roi_valid);
    child_run clean([&] {
        const variant_run r = run_v3(in.frames, {});
        return std::to_string(record(r, 0, "S2").end_cycle) + " " +
               std::to_string(record(r, 0, "S5").start_cycle);
    });
    bool ok = false;
    const std::string window = clean.result(ok);
    ASSERT_TRUE(ok) << window;
    const uint64_t s2_end = std::stoull(window.substr(0, window.find(' ')));
    const uint64_t s5_start = std::stoull(window.substr(window.find(' ') + 1));
    ASSERT_LT(s2_end, s5_start);
    const uint64_t at = (s2_end + s5_start) / 2;
    const variant_run r = run_v3(in.frames, {"flip:v3.cpe1.hist_counts:1:0@" + std::to_string(at)});
    ASSERT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "sdc");
    ASSERT_FALSE(r.mismatches.empty());
    EXPECT_TRUE(contains(join(r.mismatches), "v3.cpe1.hist_counts")) << join(r.mismatches);
}
