// Whole-stream regression: the golden model on the embedded default stream must reproduce the
// baseline committed in traces/ exactly (every field but the float quality figures).
// To change it on purpose: scripts/update-baselines.sh, then review `git diff traces/`.
#include "lnt/golden.hpp"
#include "report/report.hpp"
#include "streams/streams.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using namespace lnt;

TEST(regression, synthetic_stream_matches_the_committed_baseline) {
    std::ifstream in(std::string(LNT_SOURCE_DIR) + "/traces/golden/synthetic-1.frames.jsonl");
    ASSERT_TRUE(in) << "baseline missing: run scripts/update-baselines.sh";
    std::vector<nlohmann::json> baseline;
    for (std::string line; std::getline(in, line);) baseline.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(baseline.size(), 30u);

    streams::stream_options opts;
    auto stream = streams::open_stream("synthetic:1", opts);
    golden_model model(lnt_params{});
    std::size_t i = 0;
    for (streams::frame f; stream->next(f); ++i) {
        ASSERT_LT(i, baseline.size());
        nlohmann::json expected = baseline[i];
        expected.erase("quality");
        const nlohmann::json got =
            report::frame_record(model.process(f.image), f.source, std::nullopt);
        EXPECT_EQ(got, expected) << "frame " << i << " differs from the baseline:\n"
                                 << nlohmann::json::diff(expected, got).dump();
    }
    EXPECT_EQ(i, baseline.size());
}

TEST(regression, default_stream_exercises_every_lut_action_within_30_frames) {
    streams::stream_options opts;
    auto stream = streams::open_stream("synthetic", opts);
    golden_model model(lnt_params{});
    lut_actions total;
    int frames = 0;
    for (streams::frame f; stream->next(f); ++frames) {
        const lut_actions a = model.process(f.image).work.lut;
        total.additions += a.additions;
        total.updates += a.updates;
        total.replacements += a.replacements;
        total.discards += a.discards;
        total.halvings += a.halvings;
    }
    EXPECT_EQ(frames, 30);
    EXPECT_GT(total.additions, 0);
    EXPECT_GT(total.updates, 0);
    EXPECT_GT(total.replacements, 0);
    EXPECT_GT(total.discards, 0);
    EXPECT_GT(total.halvings, 0);
}
