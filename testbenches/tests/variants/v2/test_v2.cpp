// Variant V2 beyond what every variant is checked for (variants/common): the stages without a
// co-processor take V1's cycles, the co-processors' counts follow their protocols, and faults
// on FSL words reach the results where the protocol says they must.
#include "testbench/faults.hpp"
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>

using namespace lnt;
using namespace lnt::test;

namespace {

std::map<std::pair<std::string, std::string>, uint64_t> stats_of(const variant_run& run) {
    std::map<std::pair<std::string, std::string>, uint64_t> stats;
    for (const models::stat_row& r : run.components) stats[{r.component, r.stat}] = r.value;
    return stats;
}

variant_run run_v2(const std::vector<streams::frame>& in, const std::vector<std::string>& faults,
                   const std::vector<std::string>& sets = {}) {
    config::registry reg;
    for (const std::string& s : sets) reg.set_override(s);
    testbench::run_options o;
    for (const std::string& s : faults) o.faults.push_back(testbench::parse_fault(s));
    std::size_t next = 0;
    return run_variant(
        "v2", reg, lnt_params{},
        [&](streams::frame& f) {
            if (next == in.size()) return false;
            f = in[next++];
            return true;
        },
        o);
}

} // namespace

TEST(v2, stages_without_a_coprocessor_take_v1s_cycles) {
    // S4 (initial centroids), S7 (adjugate, determinant) and S8 (LUT) run the same software on
    // PU1 in both variants, on the same data: the same instructions, so the same cycles frame
    // by frame, up to one: the PU keeps time in thousandths of a cycle (a load is 1.5 with the
    // load-use stall) and a stage's span starts and ends on whole cycles, so the fraction the
    // preceding co-processor code left over can move either end by one.
    const stream_input in = synthetic_input(4);
    child_run v1([&] { return run_summary(in, {}, "v1"); });
    const std::string v2 = run_summary(in, {}, "v2");
    bool ok = false;
    const std::string v1_summary = v1.result(ok);
    ASSERT_TRUE(ok) << v1_summary;
    const auto a = stage_cycles(v1_summary), b = stage_cycles(v2);
    int compared = 0;
    for (const auto& [key, cycles] : a) {
        const std::string& stage = std::get<1>(key);
        if (stage != "S4" && stage != "S7" && stage != "S8") continue;
        const auto it = b.find(key);
        ASSERT_NE(it, b.end()) << stage << " of frame " << std::get<0>(key) << " missing in V2";
        const int64_t diff = int64_t(it->second) - int64_t(cycles);
        EXPECT_LE(std::abs(diff), 1) << stage << " of frame " << std::get<0>(key) << ": V1 "
                                     << cycles << ", V2 " << it->second;
        ++compared;
    }
    EXPECT_EQ(compared, 3 * 4);
    EXPECT_TRUE(summary_mismatches(v2).empty());
}

TEST(v2, rgbfil_counts_follow_its_protocol) {
    // A decimated row is one filter_row call per channel: the command and five words per four
    // source columns in, one word per four outputs back, 18 slice operations per group + 6.
    const stream_input in = synthetic_input(2);
    const variant_run run = run_v2(in.frames, {});
    ASSERT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    const auto stats = stats_of(run);
    const uint64_t rows = 2ull * in.p.dec_height(), groups = uint64_t(in.p.width) / 4;
    for (const char* c : {"v2.pu0_rgbfil_r", "v2.pu0_rgbfil_g", "v2.pu0_rgbfil_b"}) {
        SCOPED_TRACE(c);
        EXPECT_EQ(stats.at({c, "words_in"}), rows * (1 + 5 * groups));
        EXPECT_EQ(stats.at({c, "words_out"}), rows * (groups / 2));
        EXPECT_EQ(stats.at({c, "transactions"}), rows); // calls
        EXPECT_EQ(stats.at({c, "dsp0.ops"}), rows * (18 * groups + 6));
        EXPECT_GT(stats.at({c, "idle_cycles"}), 0u); // PU0 packing is slower than the slice
    }
}

TEST(v2, a_flipped_rgbfil_word_corrupts_the_decimated_pixels_it_feeds) {
    // Word 13 on G's link is the first frame's first row (output row 0): word 0 is the
    // command, then five tap words per group, so word 13 = group 2, tap 2 (source row 0 =
    // 2i), the centre tap of columns 8..11. Bit 7 is column 8's MSB: +-128 in column 8's
    // vertical sum (weight 6: +-768), which outputs j = 3, 4, 5 take with weights 1, 6, 1
    // (+-3, +-18, +-3 after the >> 8). The first element that differs is output 3's G
    // byte: 3 * 3 + 1 = 10.
    const stream_input in = synthetic_input(1);
    const variant_run run = run_v2(in.frames, {"fsl:v2.pu0_rgbfil_g.fsl_in:7@13"});
    ASSERT_EQ(run.faults.size(), 1u);
    EXPECT_TRUE(run.faults[0].fired);
    EXPECT_EQ(run.outcome, "sdc");
    ASSERT_FALSE(run.mismatches.empty());
    EXPECT_NE(run.mismatches.front().find("S1: decimated frame element 10 "), std::string::npos)
        << run.mismatches.front();
}

TEST(v2, a_flipped_result_word_gives_the_same_run_with_fused_loops_and_without) {
    // A fault on a co-processor's data_out is planted where the fused loops also pass (the
    // co-processor's send), so the rows stay fused; a fault on an input link makes them take
    // the HAL path. Either way, every count and the corrupted mask are those of the HAL run.
    const stream_input in = synthetic_input(1);
    for (const char* fault : {"fsl:v2.pu0_rgbfil_g.fsl_out:3@20", "fsl:v2.pu2_s.fsl_out:5@40",
                              "fsl:v2.pu3_hd.fsl_in:9@30"}) {
        SCOPED_TRACE(fault);
        const auto summary = [&](const std::vector<std::string>& sets) {
            const variant_run run = run_v2(in.frames, {fault}, sets);
            std::string s = summarize_with_components(run) + "outcome " + run.outcome + "\n";
            for (const auto& f : run.faults)
                s += std::string("fired ") + (f.fired ? "yes" : "no") + "\n";
            return s;
        };
        child_run hal([&] { return summary({"sim.fused_loops=false"}); });
        child_run fused([&] { return summary({}); });
        bool ok_hal = false, ok_fused = false;
        const std::string hal_text = hal.result(ok_hal), fused_text = fused.result(ok_fused);
        ASSERT_TRUE(ok_hal) << hal_text;
        ASSERT_TRUE(ok_fused) << fused_text;
        EXPECT_NE(fused_text.find("fired yes"), std::string::npos) << fused_text;
        EXPECT_EQ(fused_text, hal_text);
    }
}

TEST(v2, an_unknown_fsl_link_lists_the_links) {
    const stream_input in = synthetic_input(1);
    try {
        run_v2(in.frames, {"fsl:v2.nowhere@0"});
        FAIL() << "no error";
    } catch (const config::error& e) {
        EXPECT_NE(std::string(e.what()).find("v2.pu0_rgbfil_r.fsl_in"), std::string::npos)
            << e.what();
    }
}
