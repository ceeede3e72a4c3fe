// The conformance vectors of ../shared/spec/vectors through V1 itself: the masks read back from
// the model's DDR and the LUT from PU1's memory must equal the independent implementation's
// expected results bit for bit (not only the golden model's).
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace lnt;

namespace {

void check_set(const std::string& set) {
    const fs::path dir = fs::path(LNT_SHARED_DIR) / "spec" / "vectors" / set;
    if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
    std::ifstream in(dir / "expected" / "frames.json");
    ASSERT_TRUE(in);
    const nlohmann::json expected = nlohmann::json::parse(in);
    auto stream = streams::open_stream((dir / "input").string(), streams::stream_options{});
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    ASSERT_EQ(frames.size(), expected.size());
    golden_model model(lnt_params{});
    std::vector<frame_result> golden;
    for (const auto& f : frames) golden.push_back(model.process(f.image));
    config::registry reg;
    const testbench::variant_run run =
        testbench::run_variant("v1", reg, lnt_params{}, frames, false);
    ASSERT_EQ(run.frames.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        SCOPED_TRACE(set + " frame " + std::to_string(i));
        const testbench::variant_frame& v = run.frames[i];
        const nlohmann::json& e = expected[i];
        EXPECT_EQ(v.horizon, e["horizon"].get<int>());
        const mask_image want = streams::load_truth_file(
            (dir / "expected" / (fs::path(frames[i].source).stem().string() + ".png")).string(),
            640, 480, false);
        EXPECT_TRUE(v.mask.px == want.px) << "mask differs from the expected one";
        ASSERT_EQ(v.lut.size(), e["lut"].size());
        for (std::size_t s = 0; s < v.lut.size(); ++s) {
            const nlohmann::json& slot = e["lut"][s];
            ASSERT_EQ(slot.is_null(), !v.lut[s].used) << "slot " << s;
            if (slot.is_null()) continue;
            EXPECT_EQ(slot["w"].get<int64_t>(), v.lut[s].w) << "slot " << s;
            EXPECT_EQ(slot["dcms"].get<std::string>(), to_decimal(v.lut[s].dcms)) << "slot " << s;
            for (int c = 0; c < 3; ++c) EXPECT_EQ(slot["mu"][c].get<int>(), v.lut[s].mu[c]);
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    EXPECT_EQ(slot["cms"][a][b].get<int64_t>(), v.lut[s].cms.at(a, b));
        }
        EXPECT_EQ(run.timing.at(int(i)).hist_depth, e["depth"].get<uint32_t>());
        EXPECT_EQ(run.timing.at(int(i)).kmeans_iters, e["iters"].get<int>());
    }
}

} // namespace

TEST(v1_conformance, real) {
    check_set("real");
}
TEST(v1_conformance, synthetic_s1) {
    check_set("synthetic-s1");
}
TEST(v1_conformance, deep_roi) {
    check_set("deep-roi");
}
