// Timing regression: V1 on the embedded default stream must reproduce the committed per-stage
// cycles and frame latencies exactly (the simulation is deterministic). Any change in the
// model's timing fails here; to accept one on purpose: scripts/update-baselines.sh, review
// `git diff traces/`, and say why in the commit.
#include "report/compare.hpp"
#include "testbench/reports.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace lnt;

namespace {
std::string read_file(const std::string& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in) << "missing baseline " << path << " (scripts/update-baselines.sh)";
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}
} // namespace

TEST(timing_regression, v1_on_the_default_stream_matches_the_baseline) {
    const std::string base = std::string(LNT_SOURCE_DIR) + "/traces/v1/synthetic-1.";
    streams::stream_options opts;
    auto stream = streams::open_stream("synthetic:1", opts);
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    ASSERT_EQ(frames.size(), 30u);
    golden_model model(lnt_params{});
    std::vector<frame_result> golden;
    for (const auto& f : frames) golden.push_back(model.process(f.image));
    config::registry reg;
    const testbench::variant_run run =
        testbench::run_variant("v1", reg, lnt_params{}, frames, false);
    EXPECT_TRUE(run.mismatches.empty());

    const nlohmann::json now = testbench::summary_json({run});
    const report::comparison c =
        report::compare_summaries(nlohmann::json::parse(read_file(base + "summary.json")), now, 0);
    EXPECT_EQ(c.beyond + c.missing, 0) << c.table;
    EXPECT_EQ(testbench::stages_csv(run), read_file(base + "stages.csv"));
    EXPECT_EQ(testbench::frames_csv(run), read_file(base + "frames.csv"));
}
