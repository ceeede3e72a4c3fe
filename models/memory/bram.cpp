#include "models/memory/bram.hpp"

namespace lnt::models {

uint64_t bram_port_timing::cycles(unsigned len) const {
    const uint64_t words = (uint64_t{len} + word_bytes - 1) / word_bytes;
    return words == 0 ? latency_cycles : latency_cycles + words - 1;
}

lmb_bram::lmb_bram(const sc_core::sc_module_name& name, const config::scope& params)
    : memory(name, params, 64 * 1024, "LMB BRAM size in bytes (architecture.md: 64 KB per PU)",
             {"socket"}) {
    timing_.latency_cycles = static_cast<uint64_t>(
        params.get_int("latency_cycles", 1, 1, 16,
                       "cycles for the first word of an access (timing-facts: LMB BRAM "
                       "controller PG112, 1-cycle latency, one access a clock)"));
}

uint64_t lmb_bram::access_cycles(unsigned, tlm::tlm_command, uint64_t, unsigned len) {
    return timing_.cycles(len);
}

uint64_t lmb_bram::dmi_cycles(unsigned, tlm::tlm_command) const {
    return timing_.latency_cycles;
}

axi_bram::axi_bram(const sc_core::sc_module_name& name, const config::scope& params)
    : memory(name, params, 32 * 1024,
             "BRAM size in bytes (architecture.md: M, Ma, Mb 32 KB; Ba, Bb 4 KB)", {"socket"}) {
    timing_.latency_cycles = static_cast<uint64_t>(
        params.get_int("latency_cycles", 2, 1, 16,
                       "AXI BRAM controller cycles to the first word (timing-facts: PG078 "
                       "single access 2-3 cycles, estimate)"));
}

uint64_t axi_bram::access_cycles(unsigned, tlm::tlm_command, uint64_t, unsigned len) {
    return timing_.cycles(len);
}

dual_port_bram::dual_port_bram(const sc_core::sc_module_name& name, const config::scope& params)
    : memory(name, params, 32 * 1024,
             "BRAM size in bytes (architecture.md: M, Ma, Mb 32 KB; Ba, Bb 4 KB)",
             {"port_a", "port_b"}) {
    const auto a = params.sub("a"), b = params.sub("b");
    timing_[0].latency_cycles = static_cast<uint64_t>(a.get_int(
        "latency_cycles", 1, 1, 16,
        "port A (custom unit) cycles to the first word (architecture.md: 1 cycle from a custom "
        "unit's port)"));
    timing_[0].word_bytes = static_cast<unsigned>(a.get_int(
        "word_bytes", 4, 1, 4,
        "port A width in bytes: 1, 2 or 4 (estimate: 32-bit port; the units on port A access "
        "at most 32 bits, so a wider port would change nothing)"));
    if (timing_[0].word_bytes == 3)
        throw config::error(a.key("word_bytes") + " = 3: a BRAM port is 1, 2 or 4 bytes wide");
    timing_[1].latency_cycles = static_cast<uint64_t>(
        b.get_int("latency_cycles", 2, 1, 16,
                  "port B (AXI BRAM controller) cycles to the first word (timing-facts: PG078 2-3 "
                  "cycles, estimate)"));
}

void check_unit_clock(const memory& mem, const component& unit) {
    if (mem.clock_mhz() == unit.clock_mhz()) return;
    throw config::error(mem.params().key("clock_mhz") + " = " + std::to_string(mem.clock_mhz()) +
                        " differs from " + unit.params().key("clock_mhz") + " = " +
                        std::to_string(unit.clock_mhz()) + ": " + mem.name() +
                        " sits on the local bus of " + unit.name() + ", which clocks it");
}

uint64_t dual_port_bram::access_cycles(unsigned p, tlm::tlm_command, uint64_t, unsigned len) {
    return timing_[p].cycles(len);
}

uint64_t dual_port_bram::dmi_cycles(unsigned p, tlm::tlm_command) const {
    return p == 0 ? timing_[0].latency_cycles : 0;
}

unit_bram::unit_bram(const sc_core::sc_module_name& name, const config::scope& params,
                     uint64_t default_size, const std::string& what)
    : memory(name, params, default_size, what, {}) {}

} // namespace lnt::models
