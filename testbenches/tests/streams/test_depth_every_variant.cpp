// S2 and S5 against the histogram depth, on every registered variant: frames of
// synthetic:1:depth=N for N from 16 to 4096. The spec makes S2 a linear search of the sparse
// histogram (each pixel's key looked up from entry 0), so its probes, and every variant's S2
// cycles, must grow with the depth; S5 assigns every entry in each K-means iteration, so its
// cycles per iteration must grow too. A new variant is tested by being registered.
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>

#include <iomanip>
#include <iostream>

using namespace lnt;
using namespace lnt::test;

namespace {

std::vector<std::string> registered() {
    std::vector<std::string> names;
    for (const variants::variant_entry& e : variants::registry()) names.push_back(e.name);
    return names;
}

// A stage's cycles in a frame: its one unit's record (S2 and S5 run on one unit).
uint64_t stage_cycles(const variant_run& run, int frame, const std::string& stage) {
    uint64_t cycles = 0;
    int records = 0;
    for (const stage_record& r : run.stages)
        if (r.frame == frame && r.stage == stage) cycles = r.end_cycle - r.start_cycle, ++records;
    EXPECT_EQ(records, 1) << stage << " of frame " << frame;
    return cycles;
}

class depth_every_variant : public ::testing::TestWithParam<std::string> {};

TEST_P(depth_every_variant, s2_and_s5_per_iteration_grow_with_the_depth) {
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    const std::vector<int> depths = {16, 64, 256, 1024, 4096};
    std::vector<streams::frame> frames;
    for (const int d : depths) {
        std::vector<streams::frame> one =
            read_stream("synthetic:1:depth=" + std::to_string(d), p, 1);
        one[0].index = int(frames.size());
        frames.push_back(std::move(one[0]));
    }
    const variant_run run = run_variant(GetParam(), reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.timing.size(), frames.size());

    std::cout << GetParam() << ": depth   S2 cycles  S5 cycles  iters  S5/iter\n";
    double last_s2 = 0, last_s5_per_iter = 0;
    for (std::size_t i = 0; i < depths.size(); ++i) {
        const int f = int(i);
        const variants::frame_timing& t = run.timing.at(f);
        EXPECT_EQ(t.hist_depth, uint32_t(depths[i])) << "the depth the variant's S2 reached";
        const double s2 = double(stage_cycles(run, f, "S2"));
        const double s5 = double(stage_cycles(run, f, "S5"));
        ASSERT_GT(t.kmeans_iters, 0);
        const double s5_per_iter = s5 / t.kmeans_iters;
        std::cout << std::setw(13) << depths[i] << std::setw(12) << uint64_t(s2) << std::setw(11)
                  << uint64_t(s5) << std::setw(7) << t.kmeans_iters << std::setw(9)
                  << uint64_t(s5_per_iter) << "\n";
        EXPECT_GT(s2, last_s2) << "S2 at depth " << depths[i];
        EXPECT_GT(s5_per_iter, last_s5_per_iter) << "S5 per iteration at depth " << depths[i];
        last_s2 = s2;
        last_s5_per_iter = s5_per_iter;
    }
}

INSTANTIATE_TEST_SUITE_P(registered, depth_every_variant, ::testing::ValuesIn(registered()),
                         [](const auto& test) { return test.param; });

} // namespace
