// The reports written as frames complete (issue 11: memory flat over a long stream): the
// testbench hands each frame's log over once no unit logs more for it, so what it holds between
// frames is bounded by the camera's ring whatever the stream's length, and the reports built
// from those logs are the ones built from a run that kept them all.
//
// SystemC elaborates once per process: each TEST runs one simulation (ctest runs each TEST in
// its own process).
#include "config/params.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/reports.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace lnt;

namespace {

constexpr int ring_buffers = 3;

// V1 on the default stream's first `count` frames, behind a ring of `ring_buffers` with
// camera policy `policy`; `reads`, when given, counts the frames taken from the stream.
testbench::variant_run run_v1(const std::string& policy, int count, testbench::run_options o,
                              int* reads = nullptr) {
    config::registry reg;
    for (const std::string& s :
         {"v1.camera.policy=" + policy, "v1.camera.buffers=" + std::to_string(ring_buffers)})
        reg.set_override(s);
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    streams::stream_options so;
    so.max_frames = count;
    const auto stream = streams::open_stream("synthetic", so);
    return testbench::run_variant(
        "v1", reg, p,
        [&](streams::frame& f) {
            const bool more = stream->next(f);
            if (more && reads) ++*reads;
            return more;
        },
        o);
}

} // namespace

TEST(streamed_reports, the_testbench_holds_no_more_as_the_stream_goes_on) {
    constexpr int frames = 16;
    std::vector<testbench::held_state> held;
    std::vector<int> handed; // frame numbers, in the order their logs came
    std::size_t most_records = 0;
    testbench::run_options o;
    o.keep_frames = false;
    o.keep_logs = false;
    o.on_log = [&](const testbench::variant_run&, const testbench::frame_log& log) {
        handed.push_back(log.frame);
        most_records = std::max(most_records, log.stages.size());
    };
    o.on_held = [&](const testbench::held_state& h) {
        // Every frame completed before the one just completed has been handed over.
        const int previous = int(held.size()) - 1;
        if (previous >= 0) {
            EXPECT_GE(handed.empty() ? -1 : handed.back(), previous)
                << "at completion " << held.size();
        }
        held.push_back(h);
    };
    const testbench::variant_run run = run_v1("stall", frames, o);
    ASSERT_EQ(int(held.size()), frames);
    ASSERT_EQ(int(handed.size()), frames); // stall: every frame completed, none dropped
    EXPECT_TRUE(std::is_sorted(handed.begin(), handed.end()));
    EXPECT_TRUE(std::adjacent_find(handed.begin(), handed.end()) == handed.end());
    EXPECT_TRUE(run.stages.empty() && run.timing.empty() && run.frames.empty());
    // Between frames the log holds the frame just completed and what the units have logged of
    // the next (PU0 starts its S1 after the last one's T_S), and a timing entry for each frame
    // the camera has written into the ring or is writing; the frames in flight are those.
    for (std::size_t k = 0; k < held.size(); ++k) {
        const testbench::held_state& h = held[k];
        EXPECT_LE(h.log_records, 2 * most_records) << "at completion " << k;
        EXPECT_LE(h.log_frames, std::size_t(ring_buffers + 2)) << "at completion " << k;
        EXPECT_LE(h.frames_in_flight, std::size_t(ring_buffers + 1)) << "at completion " << k;
        EXPECT_EQ(h.kept_frames + h.kept_records + h.kept_timing, 0u) << "at completion " << k;
    }
}

TEST(streamed_reports, equal_the_reports_of_the_kept_logs) {
    // drop: the camera drops frames between the processed ones, whose rows frames.csv keeps in
    // frame order.
    std::ostringstream stages, frames;
    testbench::frame_reports streamed(&stages, &frames);
    int last = -1;
    testbench::run_options o;
    o.keep_frames = false; // keep_logs: the whole run's reports, to compare with
    o.on_log = [&](const testbench::variant_run& run, const testbench::frame_log& log) {
        EXPECT_GT(log.frame, last) << "logs out of frame order";
        last = log.frame;
        streamed.add(run, log);
    };
    const testbench::variant_run run = run_v1("drop", 20, o);
    ASSERT_FALSE(run.dropped.empty()) << "the stream is too short for the camera to drop";
    ASSERT_GT(run.timing.size(), 1u);
    EXPECT_EQ(stages.str(), testbench::stages_csv(run));
    EXPECT_EQ(frames.str(), testbench::frames_csv(run));
    EXPECT_NE(frames.str().find(",dropped\n"), std::string::npos);
    EXPECT_EQ(streamed.summary(run), testbench::summary_json({run})["variants"][0]);
}

TEST(streamed_reports, a_dropped_frame_is_let_go_when_the_camera_asks_for_the_next) {
    // Under drop V1 processes about one frame in eleven: holding the dropped ones until the next
    // processed frame completes doubled a long run's memory.
    int reads = 0;
    std::vector<int> announced, reads_then;
    testbench::run_options o;
    o.keep_frames = false;
    o.on_dropped = [&](int n) {
        announced.push_back(n);
        reads_then.push_back(reads);
    };
    const testbench::variant_run run = run_v1("drop", 40, o, &reads);
    ASSERT_FALSE(run.dropped.empty()) << "the stream is too short for the camera to drop";
    EXPECT_EQ(announced, run.dropped); // each once, in order
    for (std::size_t k = 0; k < announced.size(); ++k)
        EXPECT_EQ(reads_then[k], announced[k] + 1)
            << "frame " << announced[k] << " was let go after " << reads_then[k] << " reads";
}

TEST(streamed_reports, a_file_that_cannot_be_written_is_named) {
    const std::string missing = ::testing::TempDir() + "/no-such-directory/stages.csv";
    try {
        testbench::report_files files(missing, missing + ".frames");
        FAIL() << "opened " << missing;
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), missing + ": cannot write");
    }
}
