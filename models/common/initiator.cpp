#include "models/common/initiator.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cstring>

namespace lnt::models {

sc_core::sc_time apply_global_quantum(config::registry& reg) {
    // Every initiator syncs before it waits on an event, the crossbar synchronises each
    // transaction to its arrival, and each PU gets a co-processor's results in the thread that
    // put its words, so in the variants results do not depend on the quantum (tests quantum.*
    // and every_variant.cycles_do_not_depend_on_the_quantum): it only sets how often a thread
    // that runs ahead yields, and 100 us (10,000 cycles at 100 MHz) makes that rare. A rig
    // without those (a target bound straight to a PU, a co-processor's writer and reader in two
    // threads) sees another thread's doing up to a quantum late and sets a short one.
    const int64_t ns =
        config::scope(reg, "sim")
            .get_int("quantum_ns", 100000, 10, 1000000,
                     "TLM global quantum in ns: how far an initiator may run ahead of SystemC time "
                     "before it yields; the variants' results do not depend on it (every "
                     "initiator syncs before waiting, the crossbar at each transaction), it "
                     "sets simulation speed only");
    const sc_core::sc_time q(static_cast<double>(ns), sc_core::SC_NS);
    tlm::tlm_global_quantum::instance().set(q);
    return q;
}

void timeline::advance(const sc_core::sc_time& t) {
    keeper_.inc(t);
    if (keeper_.need_sync()) keeper_.sync();
}

void timeline::advance_to(const sc_core::sc_time& t) {
    const sc_core::sc_time stamp = systemc_now();
    if (t > stamp + keeper_.get_local_time()) keeper_.set(t - stamp);
    if (keeper_.need_sync()) keeper_.sync();
}

void timeline::resume_at(const sc_core::sc_time& t) {
    const sc_core::sc_time now = systemc_now();
    keeper_.set(t > now ? t - now : sc_core::SC_ZERO_TIME);
    if (keeper_.need_sync()) keeper_.sync();
}

initiator_port::initiator_port(const char* name, component& owner)
    : socket(name), owner_(owner), name_(name), track_(std::string(owner.name()) + "." + name),
      read_track_(track_), write_track_(track_), bus_cycles_(owner.counter(name_ + ".bus_cycles")) {
    apply_global_quantum(owner.params().reg());
    socket.register_invalidate_direct_mem_ptr(this, &initiator_port::invalidate_direct_mem_ptr);
}

std::string initiator_port::describe(tlm::tlm_command cmd, uint64_t addr, unsigned len) const {
    return track_ + ": " + (cmd == tlm::TLM_READ_COMMAND ? "read" : "write") + " of " +
           std::to_string(len) + " bytes at " + hex(addr);
}

tlm::tlm_response_status initiator_port::try_issue(tlm::tlm_command cmd, uint64_t addr, void* data,
                                                   unsigned len, const sc_core::sc_time& at,
                                                   sc_core::sc_time& completion,
                                                   std::string* reason) {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    const sc_core::sc_time start = at > now ? at : now;
    if (try_dmi(cmd, addr, data, len, start, completion)) return tlm::TLM_OK_RESPONSE;

    tlm::tlm_generic_payload& trans = trans_;
    error_info& info = info_;
    info.message.clear();
    trans.set_command(cmd);
    trans.set_address(addr);
    trans.set_data_ptr(static_cast<unsigned char*>(data));
    trans.set_data_length(len);
    trans.set_streaming_width(len);
    trans.set_byte_enable_ptr(nullptr);
    trans.set_dmi_allowed(false);
    trans.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    trans.set_extension(&info);
    // The payload frees extensions still set when destroyed; detach ours after each use, even
    // on exceptions.
    struct detach {
        tlm::tlm_generic_payload& t;
        error_info* e;
        ~detach() { t.clear_extension(e); }
    } guard{trans, &info};
    sc_core::sc_time delay = start - now;
    socket->b_transport(trans, delay);
    // The target may have waited, so completion is relative to the SystemC time after the call.
    completion = sc_core::sc_time_stamp() + delay;

    owner_.count_transaction(len);
    bus_cycles_ += owner_.cycles_in(completion - start);
    if (trace::enabled(trace::kind::bus))
        trace::global().add(trace::kind::bus,
                            cmd == tlm::TLM_READ_COMMAND ? read_track_ : write_track_,
                            cmd == tlm::TLM_READ_COMMAND ? "read" : "write", start, completion,
                            {{"addr", hex(addr)}, {"len", std::to_string(len)}});
    if (reason) *reason = info.message;
    return trans.get_response_status();
}

sc_core::sc_time initiator_port::issue(tlm::tlm_command cmd, uint64_t addr, void* data,
                                       unsigned len, const sc_core::sc_time& at) {
    sc_core::sc_time completion;
    std::string reason;
    const auto status = try_issue(cmd, addr, data, len, at, completion, &reason);
    if (status != tlm::TLM_OK_RESPONSE) {
        tlm::tlm_generic_payload probe;
        probe.set_response_status(status);
        throw bus_error(describe(cmd, addr, len) + " failed (" + probe.get_response_string() + ")" +
                            (reason.empty() ? "" : ": " + reason),
                        status);
    }
    return completion;
}

void initiator_port::blocking(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                              timeline* t) {
    timeline& tl = t ? *t : own_time_;
    tl.resume_at(issue(cmd, addr, data, len, tl.now()));
}

void initiator_port::read(uint64_t addr, void* data, unsigned len, timeline* t) {
    blocking(tlm::TLM_READ_COMMAND, addr, data, len, t);
}

void initiator_port::write(uint64_t addr, const void* data, unsigned len, timeline* t) {
    // TLM payloads carry a non-const pointer; a write target only reads through it.
    blocking(tlm::TLM_WRITE_COMMAND, addr, const_cast<void*>(data), len, t);
}

uint32_t initiator_port::read32(uint64_t addr, timeline* t) {
    uint32_t v = 0;
    read(addr, &v, 4, t);
    return v;
}

void initiator_port::write32(uint64_t addr, uint32_t value, timeline* t) {
    write(addr, &value, 4, t);
}

namespace {
template <typename F>
void split_bursts(uint64_t addr, uint64_t len, unsigned max_burst_bytes, F&& f) {
    constexpr uint64_t boundary = 4096;
    uint64_t done = 0;
    while (done < len) {
        const uint64_t a = addr + done;
        const uint64_t to_boundary = boundary - (a % boundary);
        const uint64_t n = std::min({len - done, uint64_t{max_burst_bytes}, to_boundary});
        f(a, done, static_cast<unsigned>(n));
        done += n;
    }
}
} // namespace

void initiator_port::read_burst(uint64_t addr, void* data, uint64_t len, unsigned max_burst_bytes,
                                timeline* t) {
    auto* bytes = static_cast<unsigned char*>(data);
    split_bursts(addr, len, max_burst_bytes,
                 [&](uint64_t a, uint64_t off, unsigned n) { read(a, bytes + off, n, t); });
}

void initiator_port::write_burst(uint64_t addr, const void* data, uint64_t len,
                                 unsigned max_burst_bytes, timeline* t) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    split_bursts(addr, len, max_burst_bytes,
                 [&](uint64_t a, uint64_t off, unsigned n) { write(a, bytes + off, n, t); });
}

bool initiator_port::try_dmi(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                             const sc_core::sc_time& at, sc_core::sc_time& completion) {
    if (!dmi_enabled_ || len == 0) return false;
    const uint64_t last = addr + len - 1;
    const auto covers = [&](uint64_t lo, uint64_t hi) { return addr >= lo && last <= hi; };
    auto it = std::find_if(dmi_granted_.begin(), dmi_granted_.end(), [&](const tlm::tlm_dmi& d) {
        return covers(d.get_start_address(), d.get_end_address());
    });
    if (it == dmi_granted_.end()) {
        for (const auto& [lo, hi] : dmi_refused_)
            if (covers(lo, hi)) return false;
        tlm::tlm_generic_payload trans;
        tlm::tlm_dmi dmi;
        trans.set_command(cmd);
        trans.set_address(addr);
        if (!socket->get_direct_mem_ptr(trans, dmi)) {
            dmi_refused_.emplace_back(dmi.get_start_address(), dmi.get_end_address());
            return false;
        }
        if (!covers(dmi.get_start_address(), dmi.get_end_address())) return false;
        dmi_granted_.push_back(dmi);
        it = dmi_granted_.end() - 1;
    }
    const bool reading = cmd == tlm::TLM_READ_COMMAND;
    if (reading ? !it->is_read_allowed() : !it->is_write_allowed()) return false;
    unsigned char* p = it->get_dmi_ptr() + (addr - it->get_start_address());
    if (reading)
        std::memcpy(data, p, len);
    else
        std::memcpy(p, data, len);
    const uint64_t words = (len + 3) / 4;
    completion = at + (reading ? it->get_read_latency() : it->get_write_latency()) *
                          static_cast<double>(words);
    ++dmi_hits_;
    owner_.count_transaction(len);
    return true;
}

void initiator_port::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
    const auto overlaps = [&](uint64_t lo, uint64_t hi) { return lo <= end && hi >= start; };
    dmi_granted_.erase(std::remove_if(dmi_granted_.begin(), dmi_granted_.end(),
                                      [&](const tlm::tlm_dmi& d) {
                                          return overlaps(d.get_start_address(),
                                                          d.get_end_address());
                                      }),
                       dmi_granted_.end());
    dmi_refused_.erase(std::remove_if(dmi_refused_.begin(), dmi_refused_.end(),
                                      [&](const auto& r) { return overlaps(r.first, r.second); }),
                       dmi_refused_.end());
}

void initiator_port::debug(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len) {
    tlm::tlm_generic_payload trans;
    trans.set_command(cmd);
    trans.set_address(addr);
    trans.set_data_ptr(static_cast<unsigned char*>(data));
    trans.set_data_length(len);
    trans.set_streaming_width(len);
    const unsigned served = socket->transport_dbg(trans);
    if (served != len)
        throw bus_error(describe(cmd, addr, len) + " (debug) served only " +
                            std::to_string(served) + " bytes",
                        tlm::TLM_ADDRESS_ERROR_RESPONSE);
}

void initiator_port::debug_read(uint64_t addr, void* data, unsigned len) {
    debug(tlm::TLM_READ_COMMAND, addr, data, len);
}

void initiator_port::debug_write(uint64_t addr, const void* data, unsigned len) {
    debug(tlm::TLM_WRITE_COMMAND, addr, const_cast<void*>(data), len);
}

} // namespace lnt::models
