// A V3 custom processing element (paper 5.3, Figures 17-23): pipelined datapaths sequenced by
// a control FSM, DSP48E1 slices wherever it multiplies (the bit-accurate model through
// `timed_slice`), and timed BRAM ports (`bram_port`) on M, Ma, Mb and its own memories.
//
// Like the co-processors, a processing element keeps its own time in cycles of its clock and
// has no thread: its controller (the variant's control FSM, which talks to PU0 through a
// mailbox) calls one method per job with the cycle the job starts; the method moves the data
// through the ports, computes through the slices, and returns the cycle the job ends, which is
// what the schedule made of pipeline fill, initiation interval, drain and port conflicts gives.
// The controller then waits until that cycle.
//
// Statistics (components.csv): jobs, busy_cycles (job start to end, summed),
// stall_cycles (cycles the datapath waited for a BRAM port, as the datapath counts them),
// idle_cycles (between jobs), per slice dsp<i>.ops and dsp<i>.utilisation_permille
// (operations per 1000 busy cycles), per port port.<name>.accesses, .delayed_cycles (summed
// over accesses) and .utilisation_permille (accesses per 1000 busy cycles); transactions are
// the control FSM's mailbox accesses. Trace: a span per job on the element's track, and spans
// on `<element>.<module>` tracks for its modules.
#pragma once

#include "config/params.hpp"
#include "models/common/component.hpp"
#include "models/cpe/mailbox_link.hpp"
#include "models/dsp48e1/timed_slice.hpp"
#include "models/memory/bram_port.hpp"

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lnt::models::cpe {

class processing_element : public component {
  public:
    // `params`: clock_mhz, the slices' pipeline registers `dsp.areg`, `.creg`, `.mreg`,
    // `.preg`, and each port's `port.<name>.width_bytes` and `.latency_cycles`.
    processing_element(const sc_core::sc_module_name& name, const config::scope& params);

    std::size_t slice_count() const { return slices_.size(); }
    const dsp48e1::timed_slice& slice(std::size_t i) const { return slices_.at(i); }
    std::size_t port_count() const { return ports_.size(); }
    const bram_port& port(std::size_t i) const { return ports_.at(i); }
    uint64_t jobs() const { return *jobs_; }
    // Cycle the last job ended.
    uint64_t last_end() const { return last_end_; }

    // The control FSM: `fsm` runs as this element's thread from the start of the simulation
    // (the variant's protocol: it talks through mailbox links and calls the jobs). Call during
    // elaboration.
    void run(std::function<void()> fsm);
    // A control link to side `side` of `box`. Call during elaboration, inside a module's
    // constructor: the link's socket `name` is that module's child.
    mailbox_link& add_mailbox(const std::string& name, mailbox& box, unsigned side);
    // What the control FSM waits for (null while it runs), for a blocked run's report.
    const std::string* const* waiting_slot() const { return &waiting_; }
    // This element's current cycle, and waiting (in the FSM's thread) until cycle `c`.
    uint64_t now() const { return cycles_in(sc_core::sc_time_stamp()); }
    void wait_until(uint64_t c);
    // Frame the next jobs belong to: their spans are named "<job> f<frame>".
    void set_frame(int frame) { frame_ = frame; }

  protected:
    // A slice with `a`'s attributes and this element's pipeline registers; returns its index.
    std::size_t add_slice(const dsp48e1::attributes& a);
    // For an element whose `slices` accumulate in P: refuses PREG = 0 at construction, naming
    // the parameter.
    void require_preg(const char* slices) const { regs_.require_preg(slices); }
    dsp48e1::timed_slice& slice(std::size_t i) { return slices_.at(i); }
    // A port on `mem`: parameters `port.<name>.width_bytes` (default `width`) and
    // `port.<name>.latency_cycles` (default `latency`); `why` says where the defaults come
    // from (a timing-facts row or "estimate"). On a dual-port buffer the defaults are its port
    // A's parameters instead, so that setting either changes the port. The reference stays
    // valid.
    bram_port& add_port(const std::string& name, memory& mem, unsigned width, unsigned latency,
                        const std::string& why);

    // Job bookkeeping: the controller's call starts a job at `start` (not before the last one
    // ended: one job at a time); `end_job` closes it at `end`, updates the statistics and
    // records the span `what` on the element's track.
    void begin_job(uint64_t start);
    void end_job(const std::string& what, uint64_t end);
    // Cycles the datapath waited for a BRAM port during the current job.
    void note_stall(uint64_t n) { add_stall_cycles(n); }
    // A span on track `<element>.<module>` (one per HD or scoring module), when tracing.
    void module_span(const std::string& module, const std::string& what, uint64_t start,
                     uint64_t end) const;

  private:
    dsp48e1::pipeline_registers regs_;
    std::function<void()> fsm_;
    std::deque<mailbox_link> links_;
    const std::string* waiting_ = nullptr;
    int frame_ = -1;
    std::deque<dsp48e1::timed_slice> slices_; // deque: references stay valid as slices are added
    std::deque<bram_port> ports_;
    std::vector<uint64_t*> slice_utilisation_, port_accesses_, port_delayed_, port_utilisation_;
    uint64_t& idle_cycles_;
    uint64_t* jobs_;
    uint64_t job_start_ = 0;
    uint64_t last_end_ = 0;
    uint64_t busy_total_ = 0;
    bool in_job_ = false;
};

} // namespace lnt::models::cpe
