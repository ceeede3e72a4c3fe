#include "models/axi/axi_interconnect.hpp"

#include "models/common/tlm_error.hpp"

#include <algorithm>
#include <stdexcept>

namespace lnt::models {

axi_interconnect::axi_interconnect(const sc_core::sc_module_name& name, const config::scope& params,
                                   unsigned masters, unsigned slaves)
    : component(name, params) {
    auto& t = timing_;
    const auto get = [&](const char* key, int64_t def, int64_t lo, int64_t hi, const char* doc) {
        return static_cast<uint64_t>(params.get_int(key, def, lo, hi, doc));
    };
    const uint64_t width =
        get("data_width_bits", 32, 8, 1024, "data width (timing-facts: 32-bit AXI at 100 MHz)");
    if (width % 8 != 0 || (width & (width - 1)) != 0)
        throw config::error(params.key("data_width_bits") + ": must be a power of two >= 8");
    t.data_bytes = static_cast<unsigned>(width / 8);
    t.addr_cycles = get("addr_cycles", 2, 0, 16,
                        "AW/AR forward latency (timing-facts: AXI crossbar PG059, 2 cycles)");
    t.w_cycles = get("w_cycles", 1, 0, 16, "W forward latency (timing-facts: PG059, W 1)");
    t.r_cycles = get("r_cycles", 1, 0, 16, "R forward latency (timing-facts: PG059, R 1-2)");
    t.b_cycles = get("b_cycles", 1, 0, 16, "B forward latency (timing-facts: PG059, B 1-2)");
    t.arbitration_cycles =
        get("arbitration_cycles", 2, 0, 16,
            "bubbles each arbitration adds on a slave port (timing-facts: PG059, 2 bubbles, "
            ">= 3 cycles between arbitrations)");
    t.max_burst_beats = static_cast<unsigned>(
        get("max_burst_beats", 256, 1, 256, "longest burst accepted (AXI4: 256 beats)"));
    t.fixed_priority =
        params.get_string("arbitration", "round_robin", {"round_robin", "fixed_priority"},
                          "per-slave arbitration (PG059 offers both; fixed: lower master index "
                          "wins)") == "fixed_priority";

    for (unsigned i = 0; i < masters; ++i) {
        const std::string n = "m" + std::to_string(i);
        masters_.push_back({std::make_unique<target_socket_type>(n.c_str()), n, {}});
        auto& s = *masters_.back().socket;
        const int id = static_cast<int>(i);
        s.register_b_transport(this, &axi_interconnect::b_transport, id);
        s.register_transport_dbg(this, &axi_interconnect::transport_dbg, id);
        s.register_get_direct_mem_ptr(this, &axi_interconnect::get_direct_mem_ptr, id);
    }
    for (unsigned j = 0; j < slaves; ++j) {
        const std::string n = "s" + std::to_string(j);
        auto& s = slaves_.emplace_back();
        s.socket = std::make_unique<initiator_socket_type>(n.c_str());
        s.label = n;
    }
}

void axi_interconnect::map(unsigned j, uint64_t base, uint64_t size, const std::string& label) {
    auto& s = slaves_.at(j);
    const std::string me = std::string(name()) + ": slave '" + label + "' [" + hex(base) + ", " +
                           hex(base + size) + ")";
    if (size == 0 || base + size < base) throw std::logic_error(me + ": empty or wrapping range");
    if (s.mapped)
        throw std::logic_error(me + ": slave port " + std::to_string(j) + " mapped twice");
    for (const auto& o : slaves_)
        if (o.mapped && base < o.base + o.size && o.base < base + size)
            throw std::logic_error(me + " overlaps '" + o.label + "' [" + hex(o.base) + ", " +
                                   hex(o.base + o.size) + ")");
    s.base = base;
    s.size = size;
    s.label = label;
    s.mapped = true;
}

void axi_interconnect::end_of_elaboration() {
    for (unsigned j = 0; j < slaves_.size(); ++j)
        if (!slaves_[j].mapped)
            throw std::logic_error(std::string(name()) + ": slave port " + std::to_string(j) +
                                   " has no address range");
    // Ports are named by now: bind each port's counters once (map entries do not move). Slave
    // ports' counters say so: a master and a slave may share a name (the CDMA is both).
    auto bind = [this](port_counters& c, const std::string& label) {
        c.transactions = &counter(label + ".transactions");
        c.bytes = &counter(label + ".bytes");
        c.wait_cycles = &counter(label + ".wait_cycles");
    };
    for (auto& ms : masters_) bind(ms.counters, ms.label);
    for (auto& ss : slaves_) bind(ss.counters, "slave." + ss.label);
}

axi_interconnect::slave_state* axi_interconnect::decode(uint64_t addr) {
    for (auto& s : slaves_)
        if (s.mapped && addr >= s.base && addr - s.base < s.size) return &s;
    return nullptr;
}

unsigned axi_interconnect::pick(const slave_state& s) const {
    if (timing_.fixed_priority) return *std::min_element(s.waiting.begin(), s.waiting.end());
    // Round-robin: the first requester after the last one granted, in master-index order.
    const auto n = static_cast<unsigned>(masters_.size());
    unsigned best = ~0u, best_distance = ~0u;
    for (unsigned m : s.waiting) {
        const unsigned distance = (m + n - (s.last_granted + 1) % n) % n;
        if (distance < best_distance) best = m, best_distance = distance;
    }
    return best;
}

void axi_interconnect::arbitrate(slave_state& s, unsigned master) {
    // Alone, at a free port, with no other process left to run at this time (none runnable,
    // no delta notification, no update): the delta wait below could let no request join, so
    // this one would be granted after it anyway. Granting now saves two context switches a
    // transaction; its notification of `granted` would wake no one (no master waits).
    if (s.waiting.empty() && sc_core::sc_time_stamp() >= s.free_at &&
        !sc_core::sc_pending_activity_at_current_time()) {
        s.last_granted = master;
        return;
    }
    s.waiting.push_back(master);
    for (;;) {
        wait(sc_core::SC_ZERO_TIME); // every request arriving at this time joins first
        const sc_core::sc_time now = sc_core::sc_time_stamp();
        if (now >= s.free_at && pick(s) == master) break;
        if (now < s.free_at)
            wait(s.free_at - now);
        else
            wait(s.granted);
    }
    s.waiting.erase(std::find(s.waiting.begin(), s.waiting.end(), master));
    s.last_granted = master;
    s.granted.notify(sc_core::SC_ZERO_TIME);
}

void axi_interconnect::b_transport(int master, tlm::tlm_generic_payload& trans,
                                   sc_core::sc_time& delay) {
    const auto m = static_cast<unsigned>(master);
    const uint64_t addr = trans.get_address();
    const unsigned len = trans.get_data_length();
    const bool reading = trans.is_read();
    // Built only on the error paths: this runs for every bus transaction.
    const auto who = [&] {
        return std::string(name()) + ": " + masters_[m].label + " " + (reading ? "read" : "write") +
               " of " + std::to_string(len) + " bytes at " + hex(addr);
    };
    const uint64_t response = reading ? timing_.r_cycles : timing_.b_cycles;
    slave_state* s = decode(addr);
    if (!s) {
        ++counter(masters_[m].label + ".decode_errors");
        delay += cycles(timing_.addr_cycles + response);
        fail(trans, tlm::TLM_ADDRESS_ERROR_RESPONSE, who() + ": no slave decodes it (DECERR)");
        return;
    }
    const unsigned n = beats(len);
    if (n == 0 || n > timing_.max_burst_beats || addr / 4096 != (addr + len - 1) / 4096 ||
        len > s->size - (addr - s->base)) {
        delay += cycles(timing_.addr_cycles + response);
        fail(trans, tlm::TLM_BURST_ERROR_RESPONSE,
             who() + ": bursts take 1-" + std::to_string(timing_.max_burst_beats) +
                 " beats inside one 4 KB page and one slave ('" + s->label + "')");
        return;
    }

    // Synchronised to the arrival. A zero delay's delta wait lets the processes of this
    // time run first; with none left to run it changes nothing and is skipped.
    if (delay != sc_core::SC_ZERO_TIME || sc_core::sc_pending_activity_at_current_time())
        wait(delay);
    delay = sc_core::SC_ZERO_TIME;
    const sc_core::sc_time arrival = sc_core::sc_time_stamp();
    arbitrate(*s, m);
    const sc_core::sc_time grant = sc_core::sc_time_stamp();
    s->free_at = grant + cycles(timing_.arbitration_cycles + n);

    delay = cycles(timing_.addr_cycles + (reading ? 0 : timing_.w_cycles));
    trans.set_address(addr - s->base);
    (*s->socket)->b_transport(trans, delay);
    trans.set_address(addr);
    delay += cycles(response);

    const uint64_t waited = cycles_in(grant - arrival);
    count_transaction(len);
    add_busy_cycles(timing_.arbitration_cycles + n);
    add_stall_cycles(waited);
    for (port_counters* c : {&masters_[m].counters, &s->counters}) {
        ++*c->transactions;
        *c->bytes += len;
        *c->wait_cycles += waited;
    }
}

unsigned axi_interconnect::transport_dbg(int, tlm::tlm_generic_payload& trans) {
    const uint64_t addr = trans.get_address();
    slave_state* s = decode(addr);
    if (!s) return 0;
    const uint64_t room = s->size - (addr - s->base);
    if (trans.get_data_length() > room) trans.set_data_length(static_cast<unsigned>(room));
    trans.set_address(addr - s->base);
    const unsigned served = (*s->socket)->transport_dbg(trans);
    trans.set_address(addr);
    return served;
}

bool axi_interconnect::get_direct_mem_ptr(int, tlm::tlm_generic_payload&, tlm::tlm_dmi& dmi) {
    dmi.set_start_address(0);
    dmi.set_end_address(~sc_dt::uint64{0});
    return false;
}

} // namespace lnt::models
