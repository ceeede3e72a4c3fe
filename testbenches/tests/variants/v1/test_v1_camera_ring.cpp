// V1 behind the camera's fixed frame ring (v1.camera.buffers) and its two policies, on the
// default stream, where V1 (about 0.75 s a frame) is ten times slower than the 15 fps camera:
//  - stall: every frame is processed, and a frame never waits behind more than the ring's
//    frames, so its latency (written -> mask in DDR) has a bound derived from the ring size and
//    the measured per-frame times;
//  - drop: which frames the camera drops follows from its period, the ring size and when PU0
//    releases each buffer (the end of the frame's S1), derived here and compared exactly; golden
//    is compared on exactly the processed frames; frames.csv and the summary list the drops.
//
// SystemC elaborates once per process: each TEST runs one simulation (ctest runs each TEST in
// its own process).
#include "config/params.hpp"
#include "lnt/golden.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/reports.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace lnt;
using lnt::testbench::variant_run;

namespace {

constexpr int ring_buffers = 3;
constexpr double camera_fps = 15;

// The default stream's first `count` frames, with `sets` (as --set gives them) in `reg`.
std::vector<streams::frame> synthetic(config::registry& reg, const std::vector<std::string>& sets,
                                      int count, lnt_params& p) {
    for (const std::string& s : sets) reg.set_override(s);
    p = read_params(config::scope(reg, "lnt"));
    streams::stream_options o;
    o.width = p.width;
    o.height = p.height;
    o.max_frames = count;
    auto stream = streams::open_stream("synthetic", o);
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    return frames;
}

std::vector<std::string> ring_settings(const std::string& policy) {
    return {"v1.camera.policy=" + policy, "v1.camera.buffers=" + std::to_string(ring_buffers),
            "v1.camera.fps=" + std::to_string(int(camera_fps))};
}

// PU0's own record of `stage` for frame `n`.
const variants::stage_record& pu0_stage(const variant_run& run, int n, const char* stage) {
    for (const variants::stage_record& r : run.stages)
        if (r.frame == n && r.stage == stage && r.unit == "pu0") return r;
    throw std::runtime_error("no " + std::string(stage) + " record on pu0 for frame " +
                             std::to_string(n));
}

std::vector<std::string> split(const std::string& line, char sep) {
    std::vector<std::string> fields;
    std::istringstream in(line);
    for (std::string f; std::getline(in, f, sep);) fields.push_back(f);
    if (!line.empty() && line.back() == sep) fields.emplace_back();
    return fields;
}

std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& l : lines) s += "\n  " + l;
    return s;
}

} // namespace

TEST(v1_camera_ring, stall_processes_every_frame_with_latency_bounded_by_the_ring) {
    config::registry reg;
    lnt_params p;
    const std::vector<streams::frame> frames = synthetic(reg, ring_settings("stall"), 12, p);
    const variant_run run = testbench::run_variant("v1", reg, p, frames);
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    EXPECT_TRUE(run.dropped.empty());
    ASSERT_EQ(run.timing.size(), frames.size()) << "every frame is processed";
    const int n_frames = int(frames.size());

    // Per frame, from what the units logged: written w, PU0's S1 start s, mask in DDR m, the
    // processing time P = m - s, and PU0's reaction r = s - max(w, m of the frame before): the
    // time from "frame available and PU0 free" to PU0 starting it.
    std::vector<uint64_t> w(n_frames), s(n_frames), m(n_frames), processing(n_frames),
        reaction(n_frames);
    for (int n = 0; n < n_frames; ++n) {
        const variants::frame_timing& t = run.timing.at(n);
        w[n] = t.written_cycle;
        s[n] = pu0_stage(run, n, "S1").start_cycle;
        m[n] = t.mask_cycle;
        ASSERT_GE(s[n], w[n]) << "frame " << n << " started before it was written";
        ASSERT_GE(m[n], s[n]) << "frame " << n;
        if (n > 0) {
            ASSERT_GE(s[n], m[n - 1]) << "PU0 takes one frame at a time, in order";
        }
        processing[n] = m[n] - s[n];
        reaction[n] = s[n] - std::max(w[n], n > 0 ? m[n - 1] : 0);
    }

    // The bound. PU0 runs frame after frame, so m_n = max(m_{n-1}, w_n) + r_n + P_n; unrolled
    // back to frame k, m_n = max(m_{k-1} + sum_{j=k..n}(r_j + P_j),
    //                            max_{i=k..n} (w_i + sum_{j=i..n}(r_j + P_j))).
    // Every w_i <= w_n, so the second term is at most w_n + sum_{j=k..n}(r_j + P_j). The ring
    // bounds the first: frame n goes into ring buffer n mod B, which frame n-B held until PU0
    // released it at the end of its S1; under stall the camera starts writing frame n only
    // then, so m_{n-B-1} < s_{n-B} < (end of S1 of n-B) < w_n. With k = n-B (or 0 for the first
    // B frames, which have no frame k-1), both terms are at most w_n + sum, hence
    //     latency_n = m_n - w_n <= sum_{j=max(0,n-B)..n} (r_j + P_j) <= (B+1) max_j (r_j + P_j):
    // a frame waits behind at most B frames, however long the stream.
    uint64_t worst_step = 0;
    for (int n = 0; n < n_frames; ++n)
        worst_step = std::max(worst_step, reaction[n] + processing[n]);
    for (int n = 0; n < n_frames; ++n) {
        uint64_t bound = 0;
        for (int j = std::max(0, n - ring_buffers); j <= n; ++j)
            bound += reaction[j] + processing[j];
        EXPECT_LE(m[n] - w[n], bound)
            << "frame " << n << " waited behind more than " << ring_buffers << " frames";
        // What the bound rests on: frame n-B-1 was done when frame n was written.
        if (n > ring_buffers) {
            EXPECT_LT(m[n - ring_buffers - 1], w[n]) << "frame " << n;
        }
    }

    // The bound is what keeps the latency down: the camera did stall, and had it written every
    // frame on time (frame n at n/fps plus frame 0's capture time) the last frame would have
    // waited longer than the bound allows.
    const double period_cycles = run.clock_mhz * 1e6 / camera_fps;
    const int last = n_frames - 1;
    const double on_time = last * period_cycles + double(w[0]);
    EXPECT_GT(double(w[last]), on_time) << "the camera never waited for a buffer";
    EXPECT_GT(double(m[last]) - on_time, double((ring_buffers + 1) * worst_step))
        << "the stream is too short for the ring to matter";
    std::cout << "stall: latency of the last frame " << (m[last] - w[last]) / run.clock_mhz / 1e3
              << " ms, bound " << (ring_buffers + 1) * worst_step / run.clock_mhz / 1e3
              << " ms, on-time latency " << (double(m[last]) - on_time) / run.clock_mhz / 1e3
              << " ms\n";
}

TEST(v1_camera_ring, drop_skips_exactly_the_frames_the_ring_cannot_take) {
    config::registry reg;
    lnt_params p;
    const std::vector<streams::frame> frames = synthetic(reg, ring_settings("drop"), 24, p);
    testbench::run_options options; // keep_frames: the masks are compared below
    std::size_t next = 0;
    const variant_run run = testbench::run_variant(
        "v1", reg, p,
        [&](streams::frame& f) {
            if (next == frames.size()) return false;
            f = frames[next++];
            return true;
        },
        options);
    const int n_frames = int(frames.size());
    ASSERT_EQ(run.frames_in, frames.size());
    const double period_cycles = run.clock_mhz * 1e6 / camera_fps;
    ASSERT_NEAR(run.frame_period_us, 1e6 / camera_fps, 1e-3);

    // The camera's rule: frame n is due at n / fps and needs the next ring buffer in turn; the
    // k-th frame written uses buffer k mod B, which the (k-B)-th frame written holds until PU0
    // releases it, right after that frame's S1 (a register store a few cycles after the S1
    // record's end). A buffer still held at the due time drops the frame, and the frame after it
    // is due a period later. Replayed here over the stream from PU0's S1 records.
    constexpr double release_margin_cycles = 1000; // 10 us: far beyond a register store
    std::vector<int> written, dropped;
    for (int n = 0; n < n_frames; ++n) {
        const double due = n * period_cycles;
        if (written.size() < std::size_t(ring_buffers)) {
            written.push_back(n);
            continue;
        }
        const int holder = written[written.size() - ring_buffers];
        const double release = double(pu0_stage(run, holder, "S1").end_cycle);
        // The replay is exact unless a frame falls due within the release store's few cycles.
        ASSERT_GT(std::abs(due - release), release_margin_cycles)
            << "frame " << n << " is due as frame " << holder << " releases its buffer";
        (release > due ? dropped : written).push_back(n);
    }
    // The camera starts a frame at its due time only if the previous frame's write is over.
    for (std::size_t i = 1; i < written.size(); ++i)
        ASSERT_LE(double(run.timing.at(written[i - 1]).written_cycle), written[i] * period_cycles)
            << "frame " << written[i - 1] << " was still being written when frame " << written[i]
            << " was due";
    ASSERT_FALSE(dropped.empty()) << "V1 keeps up with the camera: nothing to test";
    EXPECT_EQ(run.dropped, dropped);
    std::vector<int> processed;
    for (const auto& [n, t] : run.timing) processed.push_back(n);
    EXPECT_EQ(processed, written);
    // Together they are the stream, each frame once.
    std::set<int> all(processed.begin(), processed.end());
    for (int n : run.dropped) EXPECT_TRUE(all.insert(n).second) << "frame " << n << " twice";
    EXPECT_EQ(all.size(), frames.size());
    std::cout << "drop: " << dropped.size() << " of " << n_frames << " frames dropped\n";

    // Golden on exactly the processed frames, in order (its LUT evolves only through them):
    // identical masks, LUTs and horizons.
    EXPECT_TRUE(run.mismatches.empty()) << join(run.mismatches);
    ASSERT_EQ(run.frames.size(), written.size());
    golden_model golden(p);
    for (std::size_t i = 0; i < written.size(); ++i) {
        const streams::frame& f = frames[std::size_t(written[i])];
        const frame_result g = golden.process(f.image, f.roi_valid);
        const testbench::variant_frame& v = run.frames[i];
        EXPECT_EQ(v.frame, written[i]);
        EXPECT_TRUE(v.mask.px == g.mask.px) << "mask of frame " << v.frame;
        EXPECT_TRUE(v.lut == g.lut) << "LUT after frame " << v.frame;
        EXPECT_EQ(v.horizon, g.horizon) << "frame " << v.frame;
    }

    // frames.csv: a row per stream frame, in order, the dropped ones with status `dropped`.
    std::istringstream csv(testbench::frames_csv(run));
    std::string header;
    std::getline(csv, header);
    const std::vector<std::string> columns = split(header, ',');
    ASSERT_EQ(columns.back(), "status");
    const std::set<int> dropped_set(dropped.begin(), dropped.end());
    int row = 0;
    for (std::string line; std::getline(csv, line); ++row) {
        const std::vector<std::string> fields = split(line, ',');
        ASSERT_EQ(fields.size(), columns.size()) << line;
        EXPECT_EQ(fields[0], std::to_string(row)) << line;
        EXPECT_EQ(fields.back(), dropped_set.count(row) ? "dropped" : "processed") << line;
    }
    EXPECT_EQ(row, n_frames);
    // The summary lists them, and counts only the processed frames.
    const nlohmann::json summary = testbench::summary_json({run})["variants"][0];
    EXPECT_EQ(summary["dropped_frames"].get<std::vector<int>>(), dropped);
    EXPECT_EQ(summary["frames"].get<std::size_t>(), written.size());
}
