// Reports computed from a hand-made run log: `all` rows, summary statistics, compare.
#include "report/compare.hpp"
#include "testbench/reports.hpp"

#include <gtest/gtest.h>

using namespace lnt;
using namespace lnt::testbench;

namespace {
variant_run two_frame_run() {
    variant_run r;
    r.variant = "vx";
    r.clock_mhz = 100;
    r.frame_period_us = 1000;
    r.stages = {{0, "S9", "pu3", 120, 200}, {0, "S9", "pu2", 100, 180}, {0, "S1", "pu0", 0, 100},
                {1, "S1", "pu0", 300, 500}, {1, "S9", "pu2", 500, 520}, {1, "S9", "pu3", 510, 600}};
    r.timing[0].written_cycle = 0;
    r.timing[0].mask_cycle = 90000; // 900 us: within the 1000 us period
    r.timing[1].written_cycle = 300;
    r.timing[1].mask_cycle = 200300; // 2000 us: missed
    r.frames.resize(2);
    return r;
}
} // namespace

TEST(reports, all_row_spans_first_start_to_last_end_and_sorts) {
    const auto rows = stage_rows(two_frame_run());
    ASSERT_EQ(rows.size(), 8u);
    // frame 0: S1 pu0, S9 pu2, S9 pu3, S9 all
    EXPECT_EQ(rows[0].stage, "S1");
    EXPECT_EQ(rows[1].unit, "pu2");
    EXPECT_EQ(rows[3].unit, "all");
    EXPECT_EQ(rows[3].start_cycle, 100u);
    EXPECT_EQ(rows[3].end_cycle, 200u);
    EXPECT_EQ(rows[7].unit, "all");
    EXPECT_EQ(rows[7].end_cycle - rows[7].start_cycle, 100u);
    const std::string csv = stages_csv(two_frame_run());
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,stage,unit,start_cycle,end_cycle,cycles");
    EXPECT_NE(csv.find("0,S9,all,100,200,100\n"), std::string::npos) << csv;
}

TEST(reports, summary_statistics_and_deadlines) {
    const nlohmann::json s = summary_json({two_frame_run()});
    const auto& v = s["variants"][0];
    // S9 spans: 100 and 100 cycles; S1: 100 and 200.
    EXPECT_DOUBLE_EQ(v["stages"]["S9"]["mean_cycles"].get<double>(), 100.0);
    EXPECT_DOUBLE_EQ(v["stages"]["S1"]["mean_cycles"].get<double>(), 150.0);
    EXPECT_EQ(v["stages"]["S1"]["max_cycles"].get<uint64_t>(), 200u);
    EXPECT_DOUBLE_EQ(v["stages"]["S1"]["mean_us"].get<double>(), 1.5);
    EXPECT_EQ(v["deadline_misses"].get<int>(), 1);
    // 2 frames from cycle 0 to 200300: 2 / 2.003 ms.
    EXPECT_NEAR(v["achieved_fps"].get<double>(), 2 / 2.003e-3, 1e-6);
    const std::string frames = frames_csv(two_frame_run());
    // frame 1 waited from cycle 300 (written) to 300 (S1 start): processing = latency here.
    EXPECT_NE(frames.find("0,0,0,90000,90000,900.000,90000,900.000,true"), std::string::npos)
        << frames;
    EXPECT_NE(frames.find("1,300,300,200300,200000,2000.000,200000,2000.000,false"),
              std::string::npos)
        << frames;
    EXPECT_NE(summary_table(s).find("1 of 2 frames over"), std::string::npos);
    EXPECT_NE(summary_markdown(s).find("| S9 | 1.0 (1.0–1.0) |"), std::string::npos)
        << summary_markdown(s);
}

TEST(reports, compare_flags_changes_beyond_the_tolerance) {
    const nlohmann::json a = summary_json({two_frame_run()});
    variant_run slower = two_frame_run();
    slower.stages[2].end_cycle = 102; // S1 of frame 0: 100 -> 102 cycles, S1 mean 150 -> 151
    const nlohmann::json b = summary_json({slower});
    EXPECT_EQ(report::compare_summaries(a, a, 0).beyond, 0);
    const report::comparison c = report::compare_summaries(a, b, 0);
    EXPECT_EQ(c.beyond, 1) << c.table;
    EXPECT_NE(c.table.find("+0.667"), std::string::npos) << c.table;
    EXPECT_EQ(report::compare_summaries(a, b, 1.0).beyond, 0); // 0.667 % is within 1 %
    // The context of the runs is noted, not judged.
    nlohmann::json a_run = a, b_run = b;
    a_run["run"] = {
        {"input", "synthetic:1"}, {"frames", 2}, {"parameters", {{"v1.pu0.pipeline", "3"}}}};
    b_run["run"] = {
        {"input", "synthetic:2"}, {"frames", 2}, {"parameters", nlohmann::json::object()}};
    const report::comparison noted = report::compare_summaries(a_run, b_run, 5);
    EXPECT_NE(noted.notes.find("input differs"), std::string::npos) << noted.notes;
    EXPECT_NE(noted.notes.find("v1.pu0.pipeline = 3 vs its default"), std::string::npos)
        << noted.notes;
    EXPECT_EQ(noted.notes.find("frames differs"), std::string::npos) << noted.notes;
    nlohmann::json missing = b;
    missing["variants"][0]["stages"].erase("S9");
    EXPECT_EQ(report::compare_summaries(a, missing, 5).missing, 1);
}
