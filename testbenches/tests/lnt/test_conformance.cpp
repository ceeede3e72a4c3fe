// The conformance vectors of ../shared/spec/vectors (an independent implementation of the
// spec): the golden model must reproduce every frame bit for bit.
#include "lnt/golden.hpp"
#include "streams/streams.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace lnt;

namespace {

const fs::path vectors_dir = fs::path(LNT_SHARED_DIR) / "spec" / "vectors";

void check_vector_set(const std::string& set) {
    const fs::path dir = vectors_dir / set;
    if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
    std::ifstream in(dir / "expected" / "frames.json");
    ASSERT_TRUE(in) << "cannot read " << dir / "expected" / "frames.json";
    const nlohmann::json expected = nlohmann::json::parse(in);

    streams::stream_options opts;
    auto stream = streams::open_stream((dir / "input").string(), opts);
    golden_model model(lnt_params{});
    streams::frame f;
    std::size_t count = 0;
    while (stream->next(f)) {
        ASSERT_LT(count, expected.size());
        const nlohmann::json& e = expected[count];
        SCOPED_TRACE(set + " frame " + std::to_string(count) + " (" + f.source + ")");
        const frame_result r = model.process(f.image);
        EXPECT_EQ(e["frame"].get<int>(), r.frame);
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(e["mu"][c].get<int>(), r.mu[c]) << "mu channel " << c;
            EXPECT_EQ(e["var"][c].get<int>(), r.var[c]) << "var channel " << c;
        }
        EXPECT_EQ(e["depth"].get<uint32_t>(), r.hist.depth);
        EXPECT_EQ(e["iters"].get<int>(), r.kmeans.iterations);
        ASSERT_EQ(e["centroids"].size(), r.kmeans.centroids.size());
        for (std::size_t k = 0; k < r.kmeans.centroids.size(); ++k)
            for (int c = 0; c < 3; ++c)
                EXPECT_EQ(e["centroids"][k][c].get<int>(), r.kmeans.centroids[k][c]);
        EXPECT_EQ(e["horizon"].get<int>(), r.horizon);
        EXPECT_EQ(e["navigable"].get<uint64_t>(), r.navigable);
        ASSERT_EQ(e["lut"].size(), r.lut.size());
        for (std::size_t s = 0; s < r.lut.size(); ++s) {
            const nlohmann::json& slot = e["lut"][s];
            SCOPED_TRACE("LUT slot " + std::to_string(s));
            ASSERT_EQ(slot.is_null(), !r.lut[s].used);
            if (slot.is_null()) continue;
            for (int c = 0; c < 3; ++c) EXPECT_EQ(slot["mu"][c].get<int>(), r.lut[s].mu[c]);
            EXPECT_EQ(slot["w"].get<int64_t>(), r.lut[s].w);
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    EXPECT_EQ(slot["cms"][a][b].get<int64_t>(), r.lut[s].cms.at(a, b));
            EXPECT_EQ(slot["dcms"].get<std::string>(), to_decimal(r.lut[s].dcms));
        }
        const fs::path mask_path = dir / "expected" / (fs::path(f.source).stem().string() + ".png");
        const mask_image m = streams::load_truth_file(mask_path.string(), 640, 480, false);
        std::size_t differing = 0;
        for (std::size_t i = 0; i < m.px.size(); ++i) differing += m.px[i] != r.mask.px[i];
        EXPECT_EQ(differing, 0u) << "mask pixels differing from " << mask_path;
        ++count;
    }
    EXPECT_EQ(count, expected.size());
}

} // namespace

TEST(conformance, real) {
    check_vector_set("real");
}
TEST(conformance, synthetic_s1) {
    check_vector_set("synthetic-s1");
}
TEST(conformance, deep_roi) {
    check_vector_set("deep-roi");
}
