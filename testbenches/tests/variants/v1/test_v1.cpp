// Variant V1 through the image-stream testbench: bit-identical to the golden model (the
// default stream with V1's memory layout, ROI-invalid frames, 4 PS units; real images and the
// conformance vectors for every variant: variants/common), the per-stage records the firmware
// guarantees, S2/S5 scaling with the histogram depth (paper Fig. 24b, 26a), quantum
// independence and determinism, and configuration errors raised before anything runs.
//
// SystemC elaborates once per process: each TEST runs at most one simulation in its own
// process; tests that compare two simulations fork before any SystemC object exists.
#include "config/params.hpp"
#include "lnt/golden.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/testbench.hpp"
#include "variants/common/pu_context.hpp"
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;
using namespace lnt;
using lnt::testbench::run_variant;
using lnt::testbench::variant_run;
using lnt::variants::stage_record;

using namespace lnt::test;

namespace {

// ---- bad configurations: an error before anything runs --------------------------------------

// Runs one default synthetic frame through `variant` with `sets`; returns the config::error's
// message, or fails if there was none.
std::string config_error(const std::vector<std::string>& sets, const std::string& variant = "v1") {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    const auto frames = read_stream("synthetic", p, 1);
    const auto golden = golden_for(p, frames);
    try {
        run_variant(variant, reg, p, frames);
    } catch (const config::error& e) {
        std::cout << "config::error: " << e.what() << "\n";
        return e.what();
    }
    ADD_FAILURE() << "no config::error for " << join(sets) << " (variant " << variant << ")";
    return "";
}

// ---- frames with a controlled histogram depth -----------------------------------------------

// A frame whose ROI (decimated rows 176..239, cols 96..223 = full-res rows 352..479, cols
// 192..447) holds ramps scaled by `t` in (0, 1]: red rises along x and green along y with a
// period of 64 full-res pixels, blue steps with the 64 x 64 tile. Decimation's binomial filter
// keeps linear ramps, so at t = 1 each decimated pixel of a tile has its own 5-bit colour
// (about 8192 in all) and smaller `t` gives about (32t)^2 x 8t of them. Outside the ROI the
// frame is the synthetic terrain, so S9/S10 see an ordinary scene.
rgb_image ramp_roi_frame(const rgb_image& scene, const lnt_params& p, double t) {
    rgb_image img = scene;
    for (int y = 0; y < 2 * p.roi_rows(); ++y)
        for (int x = 0; x < 2 * p.roi_cols(); ++x) {
            uint8_t* px = img.row(2 * p.roi_row + y) + 3 * (2 * p.roi_col + x);
            px[0] = uint8_t(t * 4 * (x % 64));
            px[1] = uint8_t(t * 4 * (y % 64));
            px[2] = uint8_t(t * 32 * (x / 64 + 4 * (y / 64)));
        }
    return img;
}

uint64_t cycles(const variant_run& run, int frame, const char* stage, const char* unit) {
    for (const stage_record& r : run.stages)
        if (r.frame == frame && r.stage == stage && r.unit == unit)
            return r.end_cycle - r.start_cycle;
    ADD_FAILURE() << "no " << stage << " record for frame " << frame << " on " << unit;
    return 0;
}

} // namespace

// ---- bit-identical results ------------------------------------------------------------------

TEST(v1, matches_golden_on_the_default_stream) {
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    const auto frames = read_stream("synthetic", p, 12);
    ASSERT_EQ(frames.size(), 12u);
    const auto golden = golden_for(p, frames);
    const variant_run run = run_variant("v1", reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        EXPECT_EQ(run.frames[i].frame, int(i));
        EXPECT_EQ(run.timing.at(int(i)).hist_depth, golden[i].work.hist_depth) << "frame " << i;
        EXPECT_EQ(run.timing.at(int(i)).kmeans_iters, golden[i].work.kmeans_iters) << "frame " << i;
        EXPECT_EQ(run.timing.at(int(i)).horizon, golden[i].horizon) << "frame " << i;
    }
    check_stage_records(run, frames, 2);
    std::cout << "v1: " << frames.size() << " frames, " << run.end_cycle << " cycles, "
              << run.wall_s << " s wall\n";

    // Local memories: what each firmware keeps there, from the layouts in
    // variants/common/{distribution,mb_processing}.cpp and the parameters; and interrupts that
    // are real (every wake is an interrupt the controller raised and the handler acknowledged).
    std::map<std::pair<std::string, std::string>, uint64_t> stats;
    for (const models::stat_row& r : run.components) stats[{r.component, r.stat}] = r.value;
    auto stat = [&](const std::string& c, const std::string& name) { return stats[{c, name}]; };
    const uint64_t lut = uint64_t(p.n) * 34 * 4; // 34 words a slot
    EXPECT_EQ(stat("v1.pu1", "lmb.data_bytes"), 2ull * p.roi_pixels() * 2 + lut + 13 * 4);
    EXPECT_EQ(stat("v1.pu2", "lmb.data_bytes"), uint64_t(p.dec_height()) * 4 + 4 + lut);
    EXPECT_EQ(stat("v1.pu0", "lmb.data_bytes"), 3ull * 2 * p.width * 3 + p.width * 3 * 2 + 4);
    for (const char* pu : {"v1.pu0", "v1.pu1", "v1.pu2", "v1.pu3"}) {
        const std::string intc = std::string(pu) + "_intc";
        uint64_t acknowledged = 0;
        for (const auto& [key, value] : stats)
            if (key.first == intc && key.second.size() > 13 &&
                key.second.compare(key.second.size() - 13, 13, ".acknowledged") == 0)
                acknowledged += value;
        EXPECT_GT(stat(pu, "irq_waits"), 0u) << pu;
        // Every assertion wakes the PU; an input that rises while the handler runs (after its
        // IPR read) keeps the output up, so the PU re-enters without a new assertion; and every
        // wake acknowledges at least one input.
        EXPECT_LE(stat(intc, "irq_assertions"), stat(pu, "irq_waits")) << pu;
        EXPECT_LE(stat(pu, "irq_waits"), acknowledged) << pu;
    }
    EXPECT_EQ(stat("v1.pu0_intc", "camera.raised"), frames.size());
    EXPECT_EQ(stat("v1.pu0_intc", "cdma.raised"), stat("v1.cdma", "irq_raised"));
}

TEST(v1, roi_invalid_frames_skip_s2_to_s8) {
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    auto frames = read_stream("synthetic", p, 8);
    // Frame 0 invalid: S9 has no statistics yet and S10 an empty LUT; 3-4: two in a row, S9
    // then uses the statistics of frame 2's ROI.
    const std::set<int> invalid = {0, 3, 4};
    for (streams::frame& f : frames) f.roi_valid = invalid.count(f.index) == 0;
    const auto golden = golden_for(p, frames);
    const variant_run run = run_variant("v1", reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    check_stage_records(run, frames, 2);
    for (const stage_record& r : run.stages)
        if (invalid.count(r.frame)) {
            EXPECT_TRUE(r.stage == "S1" || r.stage == "S9" || r.stage == "S10")
                << r.stage << " ran for ROI-invalid frame " << r.frame;
        }
    for (int n : invalid) EXPECT_EQ(run.timing.at(n).hist_depth, 0u) << "frame " << n;
}

TEST(v1, ps_units_4_also_matches_golden) {
    config::registry reg;
    const lnt_params p = params_with(reg, {"v1.ps_units=4"});
    const auto frames = read_stream("synthetic", p, 6);
    const auto golden = golden_for(p, frames);
    const variant_run run = run_variant("v1", reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    check_stage_records(run, frames, 4);
}

// ---- timing ---------------------------------------------------------------------------------

TEST(v1, s2_and_s5_grow_with_histogram_depth) {
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    const auto scenes = read_stream("synthetic", p, 1);
    // Ramp scales for depths from tens to thousands (the table below shows them).
    const std::vector<double> scales = {0.04, 0.15, 0.35, 0.6, 1.0};
    std::vector<streams::frame> frames;
    for (std::size_t i = 0; i < scales.size(); ++i) {
        streams::frame f;
        f.index = int(i);
        f.source = "ramps x" + std::to_string(scales[i]);
        f.image = ramp_roi_frame(scenes[0].image, p, scales[i]);
        frames.push_back(std::move(f));
    }
    const auto golden = golden_for(p, frames);
    const variant_run run = run_variant("v1", reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());

    struct row {
        uint32_t depth;
        uint64_t s2, s5;
        int iters;
    };
    std::vector<row> rows;
    for (const streams::frame& f : frames) {
        const auto& t = run.timing.at(f.index);
        EXPECT_EQ(t.hist_depth, golden[std::size_t(f.index)].work.hist_depth);
        rows.push_back({t.hist_depth, cycles(run, f.index, "S2", "pu1"),
                        cycles(run, f.index, "S5", "pu1"), t.kmeans_iters});
    }
    std::sort(rows.begin(), rows.end(),
              [](const row& a, const row& b) { return a.depth < b.depth; });
    std::cout << " depth   S2 cycles   S5 cycles  iters  S5/iter\n";
    for (const row& r : rows)
        std::cout << std::setw(6) << r.depth << std::setw(12) << r.s2 << std::setw(12) << r.s5
                  << std::setw(7) << r.iters << std::setw(9) << r.s5 / std::max(r.iters, 1) << "\n";
    EXPECT_LT(rows.front().depth, 50u) << "the shallowest frame should be tens of colours";
    EXPECT_GT(rows.back().depth, 2000u) << "the deepest frame should be thousands of colours";
    for (std::size_t i = 1; i < rows.size(); ++i) {
        ASSERT_LT(rows[i - 1].depth, rows[i].depth) << "depths must differ to compare";
        EXPECT_LT(rows[i - 1].s2, rows[i].s2) << "S2 at depth " << rows[i].depth;
        ASSERT_GT(rows[i].iters, 0);
        EXPECT_LT(double(rows[i - 1].s5) / rows[i - 1].iters, double(rows[i].s5) / rows[i].iters)
            << "S5 per iteration at depth " << rows[i].depth;
    }
}

TEST(v1, quantum_changes_cycles_by_less_than_a_bound) {
    // Bound: none at all. Measured: identical stage records at 100 ns, 2 us and the default 100 us,
    // because every PU syncs before each wait and bus access and resumes at the event's own time
    // (models/README.md, MicroBlaze "Time"); the quantum only sets how often threads switch.
    // So any difference is a regression of that property, not modelling noise.
    constexpr double max_relative_difference = 0;
    const stream_input in = synthetic_input(4);
    child_run fine([&] { return run_summary(in, {"sim.quantum_ns=100"}); });
    child_run coarse([&] { return run_summary(in, {"sim.quantum_ns=2000"}); });
    const std::string dflt = run_summary(in, {}); // the default, 100 us
    bool ok = false;
    const std::string fine_text = fine.result(ok);
    ASSERT_TRUE(ok) << fine_text;
    const std::string coarse_text = coarse.result(ok);
    ASSERT_TRUE(ok) << coarse_text;

    for (const std::string* run : {&fine_text, &dflt, &coarse_text})
        EXPECT_TRUE(summary_mismatches(*run).empty()) << *run;
    const auto base = stage_cycles(dflt);
    for (const auto& [label, text] : {std::pair{"100 ns", &fine_text}, {"2000 ns", &coarse_text}}) {
        const auto other = stage_cycles(*text);
        ASSERT_EQ(other.size(), base.size()) << label;
        double worst = 0;
        std::string worst_at = "-";
        for (const auto& [key, c] : base) {
            const auto it = other.find(key);
            ASSERT_NE(it, other.end()) << label;
            const double rel = std::abs(double(it->second) - double(c)) / std::max<double>(c, 1);
            if (rel > worst) {
                worst = rel;
                worst_at = std::get<1>(key) + " f" + std::to_string(std::get<0>(key)) + " " +
                           std::get<2>(key) + ": " + std::to_string(c) + " vs " +
                           std::to_string(it->second);
            }
        }
        std::cout << "largest relative stage-cycle difference, 500 ns vs " << label << ": " << worst
                  << " (" << worst_at << ")\n";
        EXPECT_LE(worst, max_relative_difference) << label << ": " << worst_at;
        EXPECT_EQ(*text, dflt) << label << ": stage starts, frame timing or results differ";
    }
}

TEST(v1, determinism) {
    const stream_input in = synthetic_input(4);
    child_run first([&] { return run_summary(in, {}); });
    const std::string second = run_summary(in, {});
    bool ok = false;
    const std::string first_text = first.result(ok);
    ASSERT_TRUE(ok) << first_text;
    EXPECT_EQ(first_text, second);
    EXPECT_TRUE(summary_mismatches(second).empty()) << second;
}

// ---- configuration errors -------------------------------------------------------------------

TEST(v1, ba_too_small_for_two_rows_is_an_error) {
    const std::string e = config_error({"v1.ba.size_bytes=2048"});
    EXPECT_NE(e.find("v1.ba.size_bytes"), std::string::npos) << e;
}

TEST(v1, ps_units_not_dividing_the_image_is_an_error) {
    const std::string e = config_error({"v1.ps_units=3"});
    EXPECT_NE(e.find("ps_units"), std::string::npos) << e;
}

TEST(v1, shift_below_3_is_an_error) {
    const std::string e = config_error({"lnt.shift=2"});
    EXPECT_NE(e.find("lnt.shift"), std::string::npos) << e;
}

TEST(v1, unknown_key_is_an_error) {
    const std::string e = config_error({"v1.pu9.pipeline=3"});
    EXPECT_NE(e.find("v1.pu9.pipeline"), std::string::npos) << e;
}

TEST(v1, unknown_variant_is_an_error) {
    const std::string e = config_error({}, "v9");
    EXPECT_NE(e.find("v9"), std::string::npos) << e;
}

// Settings that used to fail mid-run (a CDMA slave error, a deadlock, a camera write outside
// DDR) or to do nothing are errors before simulation, naming the parameter. One process per
// case (SystemC elaborates once per process).
struct inconsistent_case {
    std::string name;
    std::vector<std::string> sets;
    std::vector<std::string> named;
};
class v1_inconsistent : public ::testing::TestWithParam<inconsistent_case> {};

TEST_P(v1_inconsistent, is_an_error_before_simulation) {
    const std::string e = config_error(GetParam().sets);
    for (const std::string& n : GetParam().named)
        EXPECT_NE(e.find(n), std::string::npos) << join(GetParam().sets) << ": " << e;
}

INSTANTIATE_TEST_SUITE_P(
    v1, v1_inconsistent,
    ::testing::Values(
        inconsistent_case{
            "mailbox_depth_1", {"v1.mb_pu0_pu2.depth=1"}, {"v1.mb_pu0_pu2.depth", "at least 2"}},
        inconsistent_case{"xbar_burst_below_camera",
                          {"v1.xbar.max_burst_beats=16"},
                          {"v1.camera.burst_beats", "v1.xbar.max_burst_beats"}},
        inconsistent_case{"xbar_burst_below_cdma",
                          {"v1.xbar.max_burst_beats=16", "v1.camera.burst_beats=16"},
                          {"v1.cdma.burst_beats", "v1.xbar.max_burst_beats"}},
        inconsistent_case{"camera_ring_outside_ddr",
                          {"v1.camera.base_address=0x10000000"},
                          {"v1.camera.base_address"}},
        inconsistent_case{"lmb_clock_not_the_pu",
                          {"v1.pu1.lmb.clock_mhz=50"},
                          {"v1.pu1.lmb.clock_mhz", "v1.pu1.clock_mhz"}},
        inconsistent_case{"port_a_clock_not_the_pu",
                          {"v1.pu2_ma.clock_mhz=50"},
                          {"v1.pu2_ma.clock_mhz", "v1.pu2.clock_mhz"}},
        // 49408 bytes hold every region at its offset, not the data and the code together.
        inconsistent_case{"lmb_too_small_for_data_and_code",
                          {"v1.pu1.lmb.size_bytes=49408"},
                          {"v1.pu1.lmb.size_bytes", "estimated"}},
        inconsistent_case{"pipeline_4", {"v1.pu0.pipeline=4"}, {"v1.pu0.pipeline"}}),
    [](const ::testing::TestParamInfo<inconsistent_case>& i) { return i.param.name; });

// PU0's buffer copies (copy_elements) against the loop of loads and stores they stand for, on
// an LMB BRAM whose accesses cost a cycle beyond the pipeline's one: the same bytes and the
// same load, store and port-cycle counts; a destination overlapping its source from above
// copied forward, as the loop copies it; and a range past a region's end failing at the loop's
// element, after the loop's partial copy.
TEST(v1_pu_context, copy_elements_is_the_loop_of_loads_and_stores) {
    using variants::access_counter;
    using variants::local_region;
    config::registry reg;
    reg.set("lmb.latency_cycles", "2", "test");
    models::lmb_bram mem("lmb", config::scope(reg, "lmb"));
    const local_region whole(mem, 0, 256), tail(mem, 192, 64); // 64 and 16 words
    struct outcome {
        std::vector<uint8_t> memory;
        access_counter counts;
        std::string error;
    };
    const auto run = [&](bool loop, const local_region& to_r, std::size_t j,
                         const local_region& from_r, std::size_t i, std::size_t n) {
        for (int k = 0; k < 256; ++k) whole.bytes()[k] = uint8_t(k * 7 + 3);
        outcome o;
        const auto view_of = [&](const local_region& r) {
            return variants::local_view<uint32_t>{r.bytes(), r.size(), r.port_cycles(4),
                                                  &o.counts, &r,       0};
        };
        const auto to = view_of(to_r), from = view_of(from_r);
        try {
            if (loop)
                for (std::size_t k = 0; k < n; ++k) to.store(j + k, from.load(i + k));
            else
                variants::copy_elements(to, j, from, i, n);
        } catch (const std::out_of_range& e) {
            o.error = e.what();
        }
        o.memory.assign(whole.bytes(), whole.bytes() + 256);
        return o;
    };
    struct copy_case {
        const char* what;
        const local_region& to;
        std::size_t j;
        const local_region& from;
        std::size_t i, n;
    };
    const copy_case cases[] = {{"apart", whole, 40, whole, 0, 16},
                               {"overlap from above", whole, 2, whole, 0, 8},
                               {"overlap from below", whole, 0, whole, 2, 8},
                               {"past the end", tail, 10, whole, 0, 10}};
    for (const copy_case& c : cases) {
        const outcome by_loop = run(true, c.to, c.j, c.from, c.i, c.n);
        const outcome copied = run(false, c.to, c.j, c.from, c.i, c.n);
        EXPECT_EQ(copied.memory, by_loop.memory) << c.what;
        EXPECT_EQ(copied.counts.loads, by_loop.counts.loads) << c.what;
        EXPECT_EQ(copied.counts.stores, by_loop.counts.stores) << c.what;
        EXPECT_EQ(copied.counts.port_cycles, by_loop.counts.port_cycles) << c.what;
        EXPECT_EQ(copied.error, by_loop.error) << c.what;
    }
    // The counts themselves: 16 loads and 16 stores, each one port cycle (latency 2 - 1).
    const outcome apart = run(false, whole, 40, whole, 0, 16);
    EXPECT_EQ(apart.counts.loads, 16u);
    EXPECT_EQ(apart.counts.stores, 16u);
    EXPECT_EQ(apart.counts.port_cycles, 32u);
    // The tail region holds 16 words: the seventh store (its word 16) is out of range, after
    // words 0..5 of the memory reached the tail's words 10..15 (bytes 232..255).
    const outcome past = run(false, tail, 10, whole, 0, 10);
    EXPECT_NE(past.error, "");
    for (int k = 0; k < 256; ++k)
        EXPECT_EQ(past.memory[std::size_t(k)], uint8_t((k >= 232 ? k - 232 : k) * 7 + 3)) << k;
}
