// Initiator side of every bus master: a TLM-2.0 socket plus the thread's local time.
//
// Quantum handling lives here and only here. A master thread keeps its own simulated time
// ahead of SystemC time in a `timeline` (a tlm_quantumkeeper); each transaction is sent with
// that offset as the annotated delay, the returned delay becomes the new offset, and the thread
// yields to SystemC only when it is a quantum ahead (or before it waits on an event). Models
// add their compute time with `timeline::advance` and never call wait() for time themselves.
#pragma once

#include "config/params.hpp"
#include "models/common/component.hpp"
#include "models/common/tlm_error.hpp"

#include <cstdint>
#include <string>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>
#include <vector>

namespace lnt::models {

// Declares `sim.quantum_ns` in `reg` and makes it the TLM global quantum; returns it.
sc_core::sc_time apply_global_quantum(config::registry& reg);

// SystemC's time, read inline: sc_core::sc_time_stamp() returns the same but is out of line
// in the library, and the instruction and word paths read it on every step.
inline const sc_core::sc_time& systemc_now() {
    return sc_core::sc_get_curr_simcontext()->time_stamp();
}

// One thread's simulated time under temporal decoupling. Call from the owning SC_THREAD.
class timeline {
  public:
    // Absolute local time: sc_time_stamp() + offset.
    sc_core::sc_time now() const { return systemc_now() + keeper_.get_local_time(); }
    sc_core::sc_time offset() const { return keeper_.get_local_time(); }
    // Adds `t` (compute time, a stall); yields to SystemC when a quantum ahead.
    void advance(const sc_core::sc_time& t);
    // Moves local time forward to absolute `t` (no-op if already later); yields when needed.
    // For compute time only: after a transaction use resume_at.
    void advance_to(const sc_core::sc_time& t);
    // After a transaction completing at absolute `t`: the local time becomes `t`. A target may
    // have waited inside b_transport (the crossbar synchronises to the arrival time), so
    // SystemC time may have moved while the old offset was held; the offset is therefore set
    // from `t` rather than added to. Yields when a quantum ahead.
    void resume_at(const sc_core::sc_time& t);
    // Catches SystemC time up with local time. Required before waiting on an event, so that
    // the wait starts at the thread's real local time.
    void sync() { keeper_.sync(); }

  private:
    // The quantum keeper, its test for a due sync reading SystemC's time inline.
    struct keeper : tlm_utils::tlm_quantumkeeper {
        bool need_sync() const override {
            return systemc_now() + m_local_time >= m_next_sync_point;
        }
    };
    keeper keeper_;
};

class initiator_port {
  public:
    // Construct inside the owner's constructor (the socket becomes a child of the owner).
    // Declares `sim.quantum_ns` (see apply_global_quantum).
    initiator_port(const char* name, component& owner);
    // A transaction interrupted by the end of the simulation (its thread never resumes) leaves
    // the error extension attached: detach it, the payload must not free a member.
    ~initiator_port() { trans_.clear_extension(&info_); }
    initiator_port(const initiator_port&) = delete;
    initiator_port& operator=(const initiator_port&) = delete;

    tlm_utils::simple_initiator_socket<initiator_port> socket;

    // The timeline used when a call passes none; several ports of one thread (LMB and AXI of
    // a MicroBlaze) share a timeline by passing the same one.
    timeline& time() { return own_time_; }
    const std::string& name() const { return name_; }

    // Blocking accesses from a thread at the timeline's local time; the timeline ends at the
    // completion time. Errors throw bus_error naming port, address and the target's reason.
    void read(uint64_t addr, void* data, unsigned len, timeline* t = nullptr);
    void write(uint64_t addr, const void* data, unsigned len, timeline* t = nullptr);
    uint32_t read32(uint64_t addr, timeline* t = nullptr);
    void write32(uint64_t addr, uint32_t value, timeline* t = nullptr);
    // Splits [addr, addr+len) into bursts of at most `max_burst_bytes`, none crossing a 4 KB
    // boundary (AXI rule), issued one after the other.
    void read_burst(uint64_t addr, void* data, uint64_t len, unsigned max_burst_bytes,
                    timeline* t = nullptr);
    void write_burst(uint64_t addr, const void* data, uint64_t len, unsigned max_burst_bytes,
                     timeline* t = nullptr);

    // One transaction starting at absolute time `at` (>= sc_time_stamp(); earlier is clamped
    // to now). Returns the absolute completion time; touches no timeline, so a model with
    // overlapping channels (CDMA read and write) can place transactions itself. Throws
    // bus_error.
    sc_core::sc_time issue(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                           const sc_core::sc_time& at);
    // As issue(), but returns the status instead of throwing; `completion` is set either way.
    tlm::tlm_response_status try_issue(tlm::tlm_command cmd, uint64_t addr, void* data,
                                       unsigned len, const sc_core::sc_time& at,
                                       sc_core::sc_time& completion, std::string* reason = nullptr);

    // Direct memory interface: off by default. When on, accesses inside a granted region are
    // served by memcpy with the region's latency per 32-bit word (no bus transaction, so no
    // contention: use it for private memories such as LMB). Regions are cached until the
    // target invalidates them.
    void enable_dmi(bool on) { dmi_enabled_ = on; }
    uint64_t dmi_hits() const { return dmi_hits_; }

    // Trace reads and writes on tracks of their own (`<port>.read`, `<port>.write`): for an
    // owner that overlaps the two channels (the CDMA), whose spans would otherwise cross on
    // one track.
    void trace_channels_apart() {
        read_track_ = track_ + ".read";
        write_track_ = track_ + ".write";
    }

    // Debug transport (no timing, no statistics); throws bus_error if the target serves fewer
    // bytes than asked.
    void debug_read(uint64_t addr, void* data, unsigned len);
    void debug_write(uint64_t addr, const void* data, unsigned len);

  private:
    void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);
    bool try_dmi(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                 const sc_core::sc_time& at, sc_core::sc_time& completion);
    void blocking(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len, timeline* t);
    void debug(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len);
    std::string describe(tlm::tlm_command cmd, uint64_t addr, unsigned len) const;

    component& owner_;
    std::string name_;
    std::string track_;
    std::string read_track_, write_track_; // track_, or its .read / .write
    uint64_t& bus_cycles_;                 // owner's `<port>.bus_cycles`, looked up once
    timeline own_time_;
    bool dmi_enabled_ = false;
    // One payload for every transaction of this port (a port has one in flight at a time):
    // building one per access costs an allocation and the extension array's clearing.
    tlm::tlm_generic_payload trans_;
    error_info info_;
    std::vector<tlm::tlm_dmi> dmi_granted_;
    std::vector<std::pair<uint64_t, uint64_t>> dmi_refused_;
    uint64_t dmi_hits_ = 0;
};

} // namespace lnt::models
