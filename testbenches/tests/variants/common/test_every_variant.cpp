// Every registered variant through the image-stream testbench: bit-identical to golden (masks,
// LUT, horizon and every intermediate the testbench checks) on the default stream and on every
// folder of ../shared/data, and equal to the conformance vectors of ../shared/spec/vectors, whose
// expected results come from an independent implementation. A new variant is tested here by
// being registered. Each case runs in its own process (one SystemC elaboration each).
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace lnt;
using namespace lnt::test;

namespace {

std::vector<std::string> registered() {
    std::vector<std::string> names;
    for (const variants::variant_entry& e : variants::registry()) names.push_back(e.name);
    return names;
}

class every_variant : public ::testing::TestWithParam<std::string> {};

TEST_P(every_variant, matches_golden_on_the_default_stream) {
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    const auto frames = read_stream("synthetic", p, 6);
    const variant_run run = run_variant(GetParam(), reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    check_stage_records(run, frames, 2);
}

TEST_P(every_variant, matches_golden_on_every_shared_data_folder) {
    // Each folder's images (two at most, different sizes, resized to the frame), one stream.
    const fs::path data = fs::path(LNT_SHARED_DIR) / "data";
    if (!fs::is_directory(data)) GTEST_SKIP() << data << " is absent";
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    std::vector<streams::frame> frames;
    std::vector<std::string> folders;
    for (const fs::path& d : {data / "orfd_seq", data / "marsdata_rocks" / "images",
                              data / "mars_m2020", data / "wvn_trails"}) {
        if (!fs::is_directory(d)) continue;
        folders.push_back(d.filename().string());
        streams::stream_options o;
        o.width = p.width;
        o.height = p.height;
        o.max_frames = 2;
        o.resize = true;
        auto s = streams::open_stream(d.string(), o);
        for (streams::frame f; s->next(f);) {
            f.index = int(frames.size());
            frames.push_back(std::move(f));
        }
    }
    if (frames.empty()) GTEST_SKIP() << "no image folders under " << data;
    const variant_run run = run_variant(GetParam(), reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    check_stage_records(run, frames, 2);
    std::cout << GetParam() << ": " << frames.size() << " frames from " << folders.size()
              << " folders\n";
}

TEST_P(every_variant, cycles_do_not_depend_on_the_quantum) {
    // The default quantum is long (100 us) only because every model syncs before it waits or
    // touches a shared target; a run at 100 ns, where threads yield every 10 cycles, must give
    // the same stage records, frame timing, masks and LUTs to the cycle.
    const stream_input in = synthetic_input(2);
    const std::string variant = GetParam();
    child_run fine([&] { return run_summary(in, {"sim.quantum_ns=100"}, variant); });
    const std::string dflt = run_summary(in, {}, variant);
    bool ok = false;
    const std::string fine_text = fine.result(ok);
    ASSERT_TRUE(ok) << fine_text;
    EXPECT_TRUE(summary_mismatches(dflt).empty()) << dflt;
    EXPECT_NE(dflt.find("stage "), std::string::npos) << dflt;
    EXPECT_EQ(fine_text, dflt);
}

// The variants whose PUs step co-processor loops fused (sim.fused_loops, fused_loop.hpp): the
// same stage records, frame timing, masks, LUTs and every component's statistics through the
// HAL calls, to the cycle and the count.
class fused_variant : public ::testing::TestWithParam<std::string> {};

std::string summary_with_components(const stream_input& in, const std::vector<std::string>& sets,
                                    const std::string& variant) {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    return summarize_with_components(run_variant(variant, reg, p, in.frames));
}

TEST_P(fused_variant, fused_loops_change_no_cycle_or_count) {
    const stream_input in = synthetic_input(2);
    const std::string variant = GetParam();
    child_run hal([&] { return summary_with_components(in, {"sim.fused_loops=false"}, variant); });
    const std::string fused = summary_with_components(in, {}, variant);
    bool ok = false;
    const std::string hal_text = hal.result(ok);
    ASSERT_TRUE(ok) << hal_text;
    EXPECT_TRUE(summary_mismatches(fused).empty()) << fused;
    EXPECT_NE(fused.find("component " + variant + ".pu0_rgbfil_r words_in "), std::string::npos);
    EXPECT_EQ(hal_text, fused);
}

INSTANTIATE_TEST_SUITE_P(registered, fused_variant, ::testing::Values("v2", "v3"),
                         [](const auto& test) { return test.param; });

// The masks read back from the model's DDR and the LUT from PU1's memory must equal the
// independent implementation's expected results bit for bit (not only the golden model's).
void check_set(const std::string& variant, const std::string& set) {
    const fs::path dir = fs::path(LNT_SHARED_DIR) / "spec" / "vectors" / set;
    if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
    std::ifstream in(dir / "expected" / "frames.json");
    ASSERT_TRUE(in);
    const nlohmann::json expected = nlohmann::json::parse(in);
    auto stream = streams::open_stream((dir / "input").string(), streams::stream_options{});
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    ASSERT_EQ(frames.size(), expected.size());
    config::registry reg;
    const variant_run run = run_variant(variant, reg, lnt_params{}, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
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

TEST_P(every_variant, conformance_real) {
    check_set(GetParam(), "real");
}
TEST_P(every_variant, conformance_synthetic_s1) {
    check_set(GetParam(), "synthetic-s1");
}
TEST_P(every_variant, conformance_deep_roi) {
    check_set(GetParam(), "deep-roi");
}

INSTANTIATE_TEST_SUITE_P(registered, every_variant, ::testing::ValuesIn(registered()),
                         [](const auto& test) { return test.param; });

} // namespace
