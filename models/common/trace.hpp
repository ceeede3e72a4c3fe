// Transaction and stage trace, switched on by one global flag, written as Chrome trace-event
// JSON (opens in Perfetto / chrome://tracing).
//
// A span is a named interval on a track (one track per initiator port, pipeline stage lane,
// ...). Components and variants add spans through the same recorder; nothing is stored while
// tracing is off, so the cost of a disabled trace is one flag test.
#pragma once

#include <ostream>
#include <string>
#include <systemc>
#include <utility>
#include <vector>

namespace lnt::models::trace {

using args = std::vector<std::pair<std::string, std::string>>;

struct span {
    std::string track;
    std::string name;
    sc_core::sc_time start;
    sc_core::sc_time end;
    trace::args args;
};

class recorder {
  public:
    void set_enabled(bool on) { enabled_ = on; }
    bool enabled() const { return enabled_; }

    // Records [start, end) on `track` when enabled.
    void add(const std::string& track, const std::string& name, const sc_core::sc_time& start,
             const sc_core::sc_time& end, trace::args extra = {});
    const std::vector<span>& spans() const { return spans_; }
    void clear() { spans_.clear(); }

    // {"traceEvents":[...]}: one "X" event per span (ts, dur in µs), a thread_name and a
    // thread_sort_index "M" event per track (tracks numbered in name order), all in process 1.
    void write_chrome_json(std::ostream& out) const;
    // Same, to a file; throws std::runtime_error naming the path if it cannot be written.
    void write_chrome_json(const std::string& path) const;

  private:
    bool enabled_ = false;
    std::vector<span> spans_;
};

// The one recorder of the simulation.
recorder& global();
inline bool enabled() {
    return global().enabled();
}

} // namespace lnt::models::trace
