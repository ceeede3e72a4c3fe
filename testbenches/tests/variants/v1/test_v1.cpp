// Variant V1 through the image-stream testbench: bit-identical to the golden model (synthetic
// and real images, ROI-invalid frames, 4 PS units), the per-stage records the firmware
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

namespace {

// ---- inputs ---------------------------------------------------------------------------------

// Applies `sets` (as `--set` gives them) and reads the algorithm's parameters.
lnt_params params_with(config::registry& reg, const std::vector<std::string>& sets) {
    for (const std::string& s : sets) reg.set_override(s);
    return read_params(config::scope(reg, "lnt"));
}

std::vector<streams::frame> read_stream(const std::string& source, const lnt_params& p,
                                        int max_frames, bool resize = false) {
    streams::stream_options o;
    o.width = p.width;
    o.height = p.height;
    o.max_frames = max_frames;
    o.resize = resize;
    auto s = streams::open_stream(source, o);
    std::vector<streams::frame> frames;
    for (streams::frame f; s->next(f);) frames.push_back(std::move(f));
    return frames;
}

// The golden model on the same frames, with the same ROI verdicts.
std::vector<frame_result> golden_for(const lnt_params& p,
                                     const std::vector<streams::frame>& frames) {
    golden_model g(p);
    std::vector<frame_result> out;
    for (const streams::frame& f : frames) out.push_back(g.process(f.image, f.roi_valid));
    return out;
}

std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& l : lines) s += "\n  " + l;
    return s;
}

// ---- what the firmware guarantees about its stage records -----------------------------------

using stage_key = std::tuple<int, std::string, std::string>; // frame, stage, unit

std::string unit_of(int u) {
    return "pu" + std::to_string(u);
}

// Every frame has S1 and S10 on PU0, S9 and S10 on every PS unit, S2..S8 on PU1 exactly when
// its ROI is valid, and nothing else; each record has start <= end; a unit's records never
// overlap; and the stages follow the data: S1 -> S2 .. S8 (PU1), S1 and S3 -> S9 (the ROI
// statistics), S9 -> S10 and S8 -> S10 (the LUT) on each PS unit, PS S10 -> PU0 S10 (T_S), and
// the camera's frame-ready -> S1, the mask in DDR = end of PU0's S10.
void check_stage_records(const variant_run& run, const std::vector<streams::frame>& frames,
                         int ps_units) {
    std::map<stage_key, stage_record> by_key;
    std::map<std::string, std::vector<stage_record>> by_unit;
    for (const stage_record& r : run.stages) {
        EXPECT_LE(r.start_cycle, r.end_cycle)
            << r.stage << " of frame " << r.frame << " on " << r.unit;
        EXPECT_TRUE(by_key.emplace(stage_key{r.frame, r.stage, r.unit}, r).second)
            << "two " << r.stage << " records for frame " << r.frame << " on " << r.unit;
        by_unit[r.unit].push_back(r);
    }
    for (auto& [unit, records] : by_unit) {
        std::sort(records.begin(), records.end(), [](const stage_record& a, const stage_record& b) {
            return a.start_cycle < b.start_cycle;
        });
        for (std::size_t i = 1; i < records.size(); ++i)
            EXPECT_LE(records[i - 1].end_cycle, records[i].start_cycle)
                << unit << ": " << records[i - 1].stage << " f" << records[i - 1].frame
                << " overlaps " << records[i].stage << " f" << records[i].frame;
    }

    std::size_t expected = 0;
    for (const streams::frame& f : frames) {
        const int n = f.index;
        auto get = [&](const char* stage, const std::string& unit) -> const stage_record* {
            auto it = by_key.find({n, stage, unit});
            return it == by_key.end() ? nullptr : &it->second;
        };
        const stage_record* s1 = get("S1", "pu0");
        const stage_record* ts = get("S10", "pu0");
        ASSERT_TRUE(s1 && ts) << "frame " << n << " lacks S1 or S10 on pu0";
        expected += 2;
        const auto t = run.timing.find(n);
        ASSERT_NE(t, run.timing.end()) << "no timing for frame " << n;
        EXPECT_LE(t->second.written_cycle, s1->start_cycle) << "frame " << n;
        EXPECT_EQ(t->second.mask_cycle, ts->end_cycle) << "frame " << n;
        EXPECT_GE(t->second.mask_cycle, t->second.written_cycle) << "frame " << n;
        EXPECT_EQ(t->second.roi_valid, f.roi_valid) << "frame " << n;

        static const char* pu1_stages[] = {"S2", "S3", "S4", "S5", "S6", "S7", "S8"};
        const stage_record* prev = s1;
        for (const char* st : pu1_stages) {
            const stage_record* r = get(st, "pu1");
            if (!f.roi_valid) {
                EXPECT_EQ(r, nullptr) << st << " ran for ROI-invalid frame " << n;
                continue;
            }
            ASSERT_NE(r, nullptr) << "frame " << n << " lacks " << st << " on pu1";
            ++expected;
            EXPECT_LE(prev->end_cycle, r->start_cycle)
                << "frame " << n << ": " << st << " starts before " << prev->stage << " ends";
            prev = r;
        }
        const stage_record* s3 = f.roi_valid ? get("S3", "pu1") : nullptr;
        const stage_record* s8 = f.roi_valid ? get("S8", "pu1") : nullptr;
        for (int i = 0; i < ps_units; ++i) {
            const std::string u = unit_of(2 + i);
            const stage_record* s9 = get("S9", u);
            const stage_record* s10 = get("S10", u);
            ASSERT_TRUE(s9 && s10) << "frame " << n << " lacks S9 or S10 on " << u;
            expected += 2;
            EXPECT_LE(s1->end_cycle, s9->start_cycle) << "frame " << n << " S9 on " << u;
            if (s3) {
                EXPECT_LE(s3->end_cycle, s9->start_cycle) << "frame " << n << " S9 on " << u;
            }
            EXPECT_LE(s9->end_cycle, s10->start_cycle) << "frame " << n << " on " << u;
            if (s8) {
                EXPECT_LE(s8->end_cycle, s10->start_cycle) << "frame " << n << " on " << u;
            }
            EXPECT_LE(s10->end_cycle, ts->end_cycle) << "frame " << n << ": T_S before " << u;
        }
    }
    EXPECT_EQ(run.stages.size(), expected) << "records beyond S1..S10 of the stream's frames";
}

// ---- comparing two simulations: one in a forked child ---------------------------------------

// A compact, exact text of a run: stage records, per-frame timing, masks and LUTs (hashed),
// mismatches. Two runs are identical exactly when their summaries are.
uint64_t fnv1a(const void* data, std::size_t n, uint64_t h = 1469598103934665603ull) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

std::string summarize(const variant_run& r) {
    std::ostringstream o;
    for (const std::string& m : r.mismatches) o << "mismatch " << m << "\n";
    for (const stage_record& s : r.stages)
        o << "stage " << s.frame << ' ' << s.stage << ' ' << s.unit << ' ' << s.start_cycle << ' '
          << s.end_cycle << "\n";
    for (const auto& [n, t] : r.timing)
        o << "timing " << n << ' ' << t.written_cycle << ' ' << t.mask_cycle << ' ' << t.hist_depth
          << ' ' << t.kmeans_iters << ' ' << t.horizon << "\n";
    for (const testbench::variant_frame& f : r.frames) {
        uint64_t h = fnv1a(f.mask.px.data(), f.mask.px.size());
        for (const learned_model& l : f.lut) {
            h = fnv1a(&l.used, sizeof l.used, h);
            h = fnv1a(l.mu.data(), sizeof l.mu, h);
            h = fnv1a(l.cms.e.data(), sizeof l.cms.e, h);
            h = fnv1a(&l.w, sizeof l.w, h);
            h = fnv1a(l.acms.e.data(), sizeof l.acms.e, h);
            h = fnv1a(&l.dcms, sizeof l.dcms, h);
        }
        o << "frame " << f.frame << ' ' << f.horizon << ' ' << std::hex << h << std::dec << "\n";
    }
    o << "end " << r.end_cycle << "\n";
    return o.str();
}

// Runs `body` in a forked child (a fresh SystemC kernel) while the caller goes on; result()
// returns what the body returned, or fails the test if the child threw or died. Fork happens
// before the parent creates any SystemC object.
class child_run {
  public:
    explicit child_run(const std::function<std::string()>& body) {
        char tmpl[] = "/tmp/lnt_v1_child_XXXXXX";
        const int fd = mkstemp(tmpl);
        if (fd < 0) throw std::runtime_error("mkstemp failed");
        close(fd);
        path_ = tmpl;
        std::fflush(nullptr); // the child must not repeat the parent's buffered output
        pid_ = fork();
        if (pid_ < 0) throw std::runtime_error("fork failed");
        if (pid_ == 0) {
            int code = 0;
            std::string out;
            try {
                out = body();
            } catch (const std::exception& e) {
                out = std::string("error: ") + e.what();
                code = 2;
            }
            std::ofstream(path_) << out;
            _exit(code);
        }
    }
    ~child_run() {
        if (pid_ > 0 && !waited_) waitpid(pid_, nullptr, 0);
        std::remove(path_.c_str());
    }
    child_run(const child_run&) = delete;
    child_run& operator=(const child_run&) = delete;

    // Waits for the child; `ok` is false (and the text says why) if it failed.
    std::string result(bool& ok) {
        int status = 0;
        waitpid(pid_, &status, 0);
        waited_ = true;
        std::ifstream in(path_);
        std::stringstream text;
        text << in.rdbuf();
        ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && text.str().empty()) return "the child died, status " + std::to_string(status);
        return text.str();
    }

  private:
    pid_t pid_ = -1;
    bool waited_ = false;
    std::string path_;
};

// Stage cycles (end - start) by (frame, stage, unit), from a summary.
std::map<stage_key, uint64_t> stage_cycles(const std::string& summary) {
    std::map<stage_key, uint64_t> out;
    std::istringstream in(summary);
    for (std::string line; std::getline(in, line);) {
        std::istringstream l(line);
        std::string what, stage, unit;
        int frame = 0;
        uint64_t start = 0, end = 0;
        if (l >> what && what == "stage" && l >> frame >> stage >> unit >> start >> end)
            out[{frame, stage, unit}] = end - start;
    }
    return out;
}

std::vector<std::string> summary_mismatches(const std::string& summary) {
    std::vector<std::string> out;
    std::istringstream in(summary);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("mismatch ", 0) == 0) out.push_back(line);
    return out;
}

// The default stream for tests that compare two runs.
struct stream_input {
    lnt_params p;
    std::vector<streams::frame> frames;
    std::vector<frame_result> golden;
};
stream_input synthetic_input(int frames) {
    config::registry reg;
    stream_input in;
    in.p = params_with(reg, {});
    in.frames = read_stream("synthetic", in.p, frames);
    in.golden = golden_for(in.p, in.frames);
    return in;
}

std::string run_summary(const stream_input& in, const std::vector<std::string>& sets) {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    return summarize(run_variant("v1", reg, p, in.frames, false));
}

// ---- bad configurations: an error before anything runs --------------------------------------

// Runs one default synthetic frame through `variant` with `sets`; returns the config::error's
// message, or fails if there was none.
std::string config_error(const std::vector<std::string>& sets, const std::string& variant = "v1") {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    const auto frames = read_stream("synthetic", p, 1);
    const auto golden = golden_for(p, frames);
    try {
        run_variant(variant, reg, p, frames, false);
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
    const variant_run run = run_variant("v1", reg, p, frames, false);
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
        // A wake services at least one input; a spurious one (a source already cleared) none.
        EXPECT_GE(acknowledged, stat(intc, "irq_assertions")) << pu;
        EXPECT_EQ(stat(pu, "irq_waits"), stat(intc, "irq_assertions")) << pu;
    }
    EXPECT_EQ(stat("v1.pu0_intc", "camera.raised"), frames.size());
    EXPECT_EQ(stat("v1.pu0_intc", "cdma.raised"), stat("v1.cdma", "irq_raised"));
}

TEST(v1, matches_golden_on_real_images_resized) {
    // Every image of two folders of the shared data set, one stream (different sizes, resized).
    const fs::path data = fs::path(LNT_SHARED_DIR) / "data";
    const std::vector<fs::path> dirs = {data / "orfd_seq", data / "marsdata_rocks" / "images"};
    for (const fs::path& d : dirs)
        if (!fs::is_directory(d)) GTEST_SKIP() << d << " is absent";
    config::registry reg;
    const lnt_params p = params_with(reg, {});
    std::vector<streams::frame> frames;
    for (const fs::path& d : dirs)
        for (streams::frame& f : read_stream(d.string(), p, -1, true)) {
            f.index = int(frames.size());
            frames.push_back(std::move(f));
        }
    ASSERT_GE(frames.size(), 2u);
    const auto golden = golden_for(p, frames);
    const variant_run run = run_variant("v1", reg, p, frames, false);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), frames.size());
    check_stage_records(run, frames, 2);
    std::cout << "v1: " << frames.size() << " real frames, " << run.wall_s << " s wall\n";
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
    const variant_run run = run_variant("v1", reg, p, frames, false);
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
    const variant_run run = run_variant("v1", reg, p, frames, false);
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
    const variant_run run = run_variant("v1", reg, p, frames, false);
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
    // Bound: none at all. Measured: identical stage records at 100, 500 and 2000 ns, because
    // every PU syncs before each wait and bus access and resumes at the event's own time
    // (models/microblaze/README.md, "Time"); the quantum only sets how often threads switch.
    // So any difference is a regression of that property, not modelling noise.
    constexpr double max_relative_difference = 0;
    const stream_input in = synthetic_input(4);
    child_run fine([&] { return run_summary(in, {"sim.quantum_ns=100"}); });
    child_run coarse([&] { return run_summary(in, {"sim.quantum_ns=2000"}); });
    const std::string dflt = run_summary(in, {}); // 500 ns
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
