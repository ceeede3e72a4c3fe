// The trace (models/common/trace.*): Chrome trace-event JSON streamed in batches as spans come,
// each level's kinds of span, and a real run's trace holding no more than a batch however many
// frames it runs.
#include "models/common/trace.hpp"
#include "streams/streams.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <streambuf>

using namespace lnt;
namespace trace = lnt::models::trace;
using sc_core::SC_NS;
using sc_core::sc_time;

namespace {

// A stream that keeps nothing: it counts what reaches it.
struct counting_buf : std::streambuf {
    std::uint64_t bytes = 0;
    std::streamsize xsputn(const char*, std::streamsize n) override {
        bytes += std::uint64_t(n);
        return n;
    }
    int_type overflow(int_type c) override {
        if (!traits_type::eq_int_type(c, traits_type::eof())) ++bytes;
        return traits_type::not_eof(c);
    }
};

const std::vector<trace::kind> every_kind = {
    trace::kind::stage, trace::kind::frame,   trace::kind::call, trace::kind::module,
    trace::kind::copy,  trace::kind::mailbox, trace::kind::bus};

} // namespace

TEST(trace_recorder, writes_chrome_json_tracks_by_first_span_sorted_by_name) {
    trace::recorder rec;
    EXPECT_FALSE(rec.enabled());
    rec.add(trace::kind::stage, "x", "no trace open", sc_time(0, SC_NS), sc_time(1, SC_NS));
    std::ostringstream os;
    rec.open(os, trace::level::all);
    rec.add(trace::kind::stage, "pu0", "S1", sc_time(1500, SC_NS), sc_time(4000, SC_NS),
            {{"frame", "0"}});
    rec.add(trace::kind::copy, "cdma", "copy \"a\"", sc_time(10, SC_NS), sc_time(20, SC_NS));
    rec.add(trace::kind::stage, "pu0", "S2", sc_time(4000, SC_NS), sc_time(4001, SC_NS));
    rec.add(trace::kind::bus, "cdma", "ends first", sc_time(50, SC_NS), sc_time(40, SC_NS));
    rec.close();
    EXPECT_FALSE(rec.enabled());
    // pu0 is track 1 (its span came first), cdma 2; sorted by name, cdma shows first.
    EXPECT_EQ(os.str(),
              "{\"traceEvents\":[\n"
              "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":1,\"tid\":1,\"args\":{\"name\":"
              "\"pu0\"}},\n"
              "{\"name\":\"S1\",\"cat\":\"stage\",\"ph\":\"X\",\"ts\":1.500000,\"dur\":2.500000,"
              "\"pid\":1,\"tid\":1,\"args\":{\"frame\":\"0\"}},\n"
              "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":1,\"tid\":2,\"args\":{\"name\":"
              "\"cdma\"}},\n"
              "{\"name\":\"copy \\\"a\\\"\",\"cat\":\"copy\",\"ph\":\"X\",\"ts\":0.010000,"
              "\"dur\":0.010000,\"pid\":1,\"tid\":2},\n"
              "{\"name\":\"S2\",\"cat\":\"stage\",\"ph\":\"X\",\"ts\":4.000000,\"dur\":0.001000,"
              "\"pid\":1,\"tid\":1},\n"
              "{\"name\":\"ends first\",\"cat\":\"bus\",\"ph\":\"X\",\"ts\":0.050000,"
              "\"dur\":0.000000,\"pid\":1,\"tid\":2},\n"
              "{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":1,\"tid\":2,\"args\":{"
              "\"sort_index\":1}},\n"
              "{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":1,\"tid\":1,\"args\":{"
              "\"sort_index\":2}}\n"
              "]}\n");
}

// README's table: stages holds stage and frame spans; transfers also call, module, copy and
// mailbox; all also bus.
TEST(trace_recorder, each_level_writes_the_kinds_it_includes_and_no_others) {
    const std::map<trace::level, std::set<std::string>> documented = {
        {trace::level::stages, {"stage", "frame"}},
        {trace::level::transfers, {"stage", "frame", "call", "module", "copy", "mailbox"}},
        {trace::level::all, {"stage", "frame", "call", "module", "copy", "mailbox", "bus"}}};
    for (const auto& [level, kinds] : documented) {
        SCOPED_TRACE(trace::level_name(level));
        trace::recorder rec;
        std::ostringstream os;
        rec.open(os, level);
        for (const trace::kind k : every_kind) {
            EXPECT_EQ(rec.enabled(k), kinds.count(trace::kind_name(k)) == 1) << trace::kind_name(k);
            rec.add(k, trace::kind_name(k), "span", sc_time(1, SC_NS), sc_time(2, SC_NS));
        }
        rec.close();
        const nlohmann::json j = nlohmann::json::parse(os.str());
        std::set<std::string> written, tracks;
        for (const nlohmann::json& e : j["traceEvents"]) {
            if (e["ph"] == "X") written.insert(e["cat"].get<std::string>());
            if (e["name"] == "thread_name") tracks.insert(e["args"]["name"].get<std::string>());
        }
        EXPECT_EQ(written, kinds);
        EXPECT_EQ(tracks, kinds) << "a track is named when its first span is written, only then";
    }
}

TEST(trace_recorder, level_names) {
    EXPECT_EQ(trace::level_from_name("stages"), trace::level::stages);
    EXPECT_EQ(trace::level_from_name("transfers"), trace::level::transfers);
    EXPECT_EQ(trace::level_from_name("all"), trace::level::all);
    for (const char* bad : {"", "bus", "Stages", "all "}) EXPECT_FALSE(trace::level_from_name(bad));
}

// Whatever the trace's length, the recorder holds one batch of formatted events at most: the
// rest has reached the stream, before the trace is closed.
TEST(trace_recorder, holds_a_batch_at_most_however_long_the_trace) {
    counting_buf buf;
    std::ostream out(&buf);
    trace::recorder rec;
    rec.open(out, trace::level::all);
    const int spans = 100000;
    std::size_t most = 0;
    for (int i = 0; i < spans; ++i) {
        rec.add(trace::kind::bus, "port" + std::to_string(i % 3), "read", sc_time(i, SC_NS),
                sc_time(i + 1, SC_NS), {{"addr", "0x10"}});
        most = std::max(most, rec.buffered_events());
    }
    EXPECT_EQ(most, trace::recorder::batch_events);
    EXPECT_EQ(rec.peak_buffered_events(), trace::recorder::batch_events);
    // 100,000 spans and 3 track names, all but the last batch's written.
    EXPECT_EQ(rec.events_written() + rec.buffered_events(), std::uint64_t(spans + 3));
    EXPECT_GT(buf.bytes, std::uint64_t(spans - 1024) * 60) << "at least 60 bytes a span";
    EXPECT_EQ(rec.tracks(), 3u);
    rec.close();
    EXPECT_EQ(rec.events_written(), std::uint64_t(spans + 3 + 3)); // and 3 sort indices
    EXPECT_EQ(rec.buffered_events(), 0u);
}

TEST(trace_file, unwritable_path_is_named_and_an_unfinished_file_lets_go) {
    const std::string path = "/nonexistent-lnt-dir/trace.json";
    try {
        trace::file f(path, trace::level::all);
        FAIL() << "opened " << path;
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_FALSE(trace::global().enabled());
    const std::string tmp = testing::TempDir() + "lnt_trace_unfinished.json";
    {
        trace::file f(tmp, trace::level::stages);
        EXPECT_TRUE(trace::global().enabled(trace::kind::stage));
        EXPECT_FALSE(trace::global().enabled(trace::kind::copy));
    } // not finished: an error or a signal came
    EXPECT_FALSE(trace::global().enabled()) << "the recorder no longer writes to a closed file";
    std::remove(tmp.c_str());
}

// A real run: V1 on 3 frames of the default stream, every bus transaction traced. After each
// frame the trace has grown by tens of thousands of events while the recorder has held a batch
// at most, on the same tracks.
TEST(trace_run, a_v1_run_holds_a_batch_at_most_frame_after_frame) {
    counting_buf buf;
    std::ostream out(&buf);
    trace::global().open(out, trace::level::all);
    streams::stream_options so;
    so.max_frames = 3;
    const auto stream = streams::open_stream("synthetic", so);
    std::vector<std::uint64_t> written;
    std::vector<std::size_t> tracks;
    testbench::run_options ro;
    ro.keep_frames = false;
    ro.on_frame = [&](const testbench::variant_frame&, const frame_result&) {
        written.push_back(trace::global().events_written());
        tracks.push_back(trace::global().tracks());
        EXPECT_LE(trace::global().peak_buffered_events(), trace::recorder::batch_events);
    };
    config::registry reg;
    const testbench::variant_run run = testbench::run_variant(
        "v1", reg, lnt_params{}, [&](streams::frame& f) { return stream->next(f); }, ro);
    trace::global().close();
    EXPECT_TRUE(run.mismatches.empty());
    ASSERT_EQ(written.size(), 3u);
    for (std::size_t i = 1; i < written.size(); ++i) {
        EXPECT_GT(written[i], written[i - 1] + 10000) << "frame " << i;
        EXPECT_EQ(tracks[i], tracks[0]) << "frame " << i;
    }
    EXPECT_LE(trace::global().peak_buffered_events(), trace::recorder::batch_events);
    EXPECT_GT(buf.bytes, written.back() * 60);
}

// Spans on one track must nest or be disjoint (Perfetto and chrome://tracing draw a track's
// spans as a stack): a variant's full trace of one frame, every kind, holds no two spans on a
// track that partly overlap. Units whose activities overlap in time keep them on tracks of
// their own (a mailbox's two ends, the CDMA's read and write channels).
namespace {
void expect_spans_nest(const std::string& variant) {
    std::ostringstream out;
    trace::global().open(out, trace::level::all);
    streams::stream_options so;
    so.max_frames = 1;
    const auto stream = streams::open_stream("synthetic", so);
    config::registry reg;
    testbench::run_options ro;
    const testbench::variant_run run = testbench::run_variant(
        variant, reg, lnt_params{}, [&](streams::frame& f) { return stream->next(f); }, ro);
    trace::global().close();
    EXPECT_TRUE(run.mismatches.empty());
    const nlohmann::json doc = nlohmann::json::parse(out.str());
    std::map<int, std::string> track_name;
    std::map<int, std::vector<std::pair<double, double>>> spans; // per tid: start, end (µs)
    for (const auto& e : doc.at("traceEvents")) {
        if (e.at("ph") == "M" && e.at("name") == "thread_name")
            track_name[e.at("tid").get<int>()] = e.at("args").at("name").get<std::string>();
        if (e.at("ph") != "X") continue;
        const double ts = e.at("ts").get<double>();
        spans[e.at("tid").get<int>()].push_back({ts, ts + e.at("dur").get<double>()});
    }
    ASSERT_GT(spans.size(), 10u);
    const double eps = 1e-6; // 1 ps: the µs figures' rounding
    for (auto& [tid, list] : spans) {
        std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
            return a.first < b.first || (a.first == b.first && a.second > b.second);
        });
        std::vector<std::pair<double, double>> open; // the spans enclosing the current one
        std::size_t crossings = 0;
        for (const auto& s : list) {
            while (!open.empty() && open.back().second <= s.first + eps) open.pop_back();
            if (!open.empty() && s.second > open.back().second + eps) {
                if (crossings++ == 0)
                    ADD_FAILURE() << variant << " track " << track_name[tid] << ": ["
                                  << open.back().first << ", " << open.back().second << ") and ["
                                  << s.first << ", " << s.second << ") partly overlap";
                continue;
            }
            open.push_back(s);
        }
        EXPECT_EQ(crossings, 0u) << variant << " track " << track_name[tid];
    }
}
} // namespace

TEST(trace_run, v1_spans_on_a_track_nest) {
    expect_spans_nest("v1");
}
TEST(trace_run, v2_spans_on_a_track_nest) {
    expect_spans_nest("v2");
}
TEST(trace_run, v3_spans_on_a_track_nest) {
    expect_spans_nest("v3");
}
