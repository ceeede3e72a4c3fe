// Timing regression: every registered variant on the embedded default stream must reproduce
// its committed per-stage cycles and frame latencies exactly (the simulation is deterministic);
// a variant without a baseline fails. Any change in the
// model's timing fails here; to accept one on purpose: scripts/update-baselines.sh, review
// `git diff traces/`, and say why in the commit.
#include "report/compare.hpp"
#include "testbench/reports.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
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

std::vector<std::string> registered() {
    std::vector<std::string> names;
    for (const variants::variant_entry& e : variants::registry()) names.push_back(e.name);
    return names;
}

class timing_regression : public ::testing::TestWithParam<std::string> {};

TEST_P(timing_regression, the_default_stream_matches_the_baseline) {
    const std::string base =
        std::string(LNT_SOURCE_DIR) + "/traces/" + GetParam() + "/synthetic-1.";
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
        testbench::run_variant(GetParam(), reg, lnt_params{}, frames);
    EXPECT_TRUE(run.mismatches.empty());

    const nlohmann::json now = testbench::summary_json({run});
    const report::comparison c =
        report::compare_summaries(nlohmann::json::parse(read_file(base + "summary.json")), now, 0);
    EXPECT_EQ(c.beyond + c.missing, 0) << c.table;
    EXPECT_EQ(testbench::stages_csv(run), read_file(base + "stages.csv"));
    EXPECT_EQ(testbench::frames_csv(run), read_file(base + "frames.csv"));

    // frames.csv's work columns are the data's: this test's own golden run of the frames, and
    // S10 scores the full-resolution rows from twice the decimated horizon down.
    std::istringstream csv(testbench::frames_csv(run));
    std::string line;
    std::getline(csv, line);
    std::map<std::string, std::size_t> column;
    {
        std::istringstream header(line);
        for (std::string name; std::getline(header, name, ',');)
            column.emplace(name, column.size());
    }
    const lnt_params p;
    std::size_t rows = 0;
    while (std::getline(csv, line)) {
        std::vector<std::string> cells;
        std::istringstream row(line);
        for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
        ASSERT_EQ(cells.size(), column.size()) << line;
        const frame_result& g = golden.at(std::stoul(cells[column.at("frame")]));
        const auto cell = [&](const char* name) { return std::stoull(cells[column.at(name)]); };
        EXPECT_EQ(cell("hist_probes"), g.work.hist_probes) << line;
        EXPECT_EQ(cell("model_tests"), g.work.model_tests) << line;
        EXPECT_EQ(cell("pixels_scored"),
                  uint64_t(p.height - 2 * cell("horizon")) * uint64_t(p.width))
            << line;
        ++rows;
    }
    EXPECT_EQ(rows, frames.size());
}

INSTANTIATE_TEST_SUITE_P(registered, timing_regression, ::testing::ValuesIn(registered()),
                         [](const auto& test) { return test.param; });

} // namespace
