// Transaction and stage trace, streamed as Chrome trace-event JSON to a file while the
// simulation runs (it opens in Perfetto / chrome://tracing).
//
// A span is a named interval of one kind on a track (one track per PU, initiator port,
// mailbox, ...). Components add spans through the one recorder, which writes them out in
// batches as they come: what it holds is bounded by the batch and the number of tracks, not by
// the length of the run. A trace level says which kinds are written; a span of a kind it leaves
// out, and every span while no trace is open, costs one test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <systemc>
#include <utility>
#include <vector>

namespace lnt::models::trace {

using args = std::vector<std::pair<std::string, std::string>>;

// What a span is; written as its event's "cat".
enum class kind {
    stage,   // a PU's pipeline stage (S1, S5 f0, S10 T_S f0) or a V3 element's job
    frame,   // the camera writing a frame into DDR
    call,    // a V2 co-processor serving one call, command to end word
    module,  // a V3 HD or scoring module's row or strip
    copy,    // a CDMA transfer
    mailbox, // a PU sending or receiving a mailbox word, waiting included
    bus,     // one bus transaction of an initiator port
};
const char* kind_name(kind k);

// Which kinds a trace holds; each level holds the one before it.
enum class level {
    stages,    // stage, frame: the schedule, a span per stage, job or frame
    transfers, // and call, module, copy, mailbox: the work and data handed between units
    all,       // and bus: every bus transaction
};
const char* level_name(level l);
// "stages", "transfers" or "all"; nothing for any other name.
std::optional<level> level_from_name(const std::string& name);
bool includes(level l, kind k);

class recorder {
  public:
    // Events formatted and not yet handed to the stream, at most: a batch.
    static constexpr std::size_t batch_events = 1024;

    // Starts a trace of the kinds `l` includes on `out` (which must outlive it): writes the
    // opening of {"traceEvents":[ ... ]}.
    void open(std::ostream& out, level l);
    bool enabled() const { return out_ != nullptr; }
    // True when a trace is open and its level includes `k`: test it before building a span.
    bool enabled(kind k) const { return out_ && includes(level_, k); }

    // [start, end) on `track`, when enabled(k): one "X" event (ts, dur in µs, cat the kind),
    // after a thread_name "M" event the first time `track` is seen (tracks are numbered in the
    // order they first appear, all in process 1).
    void add(kind k, const std::string& track, const std::string& name,
             const sc_core::sc_time& start, const sc_core::sc_time& end, trace::args extra = {});

    // Ends the trace: the batch, a thread_sort_index "M" event per track (the tracks in name
    // order, so that a unit's own tracks sit together: v2.pu0, v2.pu0.M_AXI_DP,
    // v2.pu0_rgbfil_b, ...) and the closing of the array; then lets go of the stream.
    void close();
    // Lets go of the stream without ending the trace: a failed run's file is removed, not
    // completed.
    void abandon();

    std::size_t buffered_events() const { return batched_; }
    std::size_t peak_buffered_events() const { return peak_batched_; }
    std::uint64_t events_written() const { return written_; } // to the stream, metadata included
    std::size_t tracks() const { return tid_.size(); }

  private:
    void begin_event();
    void write_batch();

    std::ostream* out_ = nullptr;
    level level_ = level::transfers;
    std::map<std::string, int> tid_; // each track seen so far: its number
    std::string batch_;              // formatted events not yet written
    std::size_t batched_ = 0, peak_batched_ = 0;
    std::uint64_t written_ = 0;
    bool first_event_ = true;
};

// The one recorder of the simulation.
recorder& global();
inline bool enabled(kind k) {
    return global().enabled(k);
}

// A trace file that the global recorder streams to from construction until finish(). Destroyed
// unfinished (an error, a signal), it is left incomplete for its staging directory to remove.
class file {
  public:
    // Throws std::runtime_error naming `path` when it cannot be created.
    file(const std::string& path, level l);
    ~file();
    file(const file&) = delete;
    file& operator=(const file&) = delete;
    // Ends the trace and closes the file; throws std::runtime_error naming the path when a
    // write failed (now or at any time during the run).
    void finish();

  private:
    std::string path_;
    std::ofstream out_;
    bool open_ = false;
};

} // namespace lnt::models::trace
