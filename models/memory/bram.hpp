// On-chip block RAM in its three uses (architecture.md, Components):
//  - lmb_bram: a MicroBlaze's local memory behind the LMB BRAM controller, one access a clock;
//  - axi_bram: a buffer behind an AXI BRAM controller (PS memories M, Ma, Mb, Ba, Bb);
//  - dual_port_bram: a true dual-port BRAM, port A on a custom unit, port B usually on AXI;
//  - unit_bram: a custom unit's own memory, on no bus.
// Every word of an access takes one clock after the first word's latency.
#pragma once

#include "models/memory/memory.hpp"

namespace lnt::models {

// Accesses cost `latency_cycles` for the first 32-bit word and one cycle each further word.
struct bram_port_timing {
    uint64_t latency_cycles = 1;
    unsigned word_bytes = 4;
    uint64_t cycles(unsigned len) const;
};

// An LMB BRAM (and port A of a dual-port buffer on a PU's LMB or a custom unit's port) runs on
// the clock of the unit it serves (LMB_Clk is the processor's clock), and that unit charges
// its accesses in its own cycles (`bram_port_timing`). Call before simulation: a different
// `clock_mhz` is an error naming both parameters.
void check_unit_clock(const memory& mem, const component& unit);

class lmb_bram : public memory {
  public:
    // Parameters: size_bytes (64 KB), latency_cycles (1, PG112). Port: "socket". Grants DMI.
    lmb_bram(const sc_core::sc_module_name& name, const config::scope& params);
    socket_type& socket() { return port(0); }
    const bram_port_timing& timing() const { return timing_; }

  protected:
    uint64_t access_cycles(unsigned, tlm::tlm_command, uint64_t, unsigned len) override;
    uint64_t dmi_cycles(unsigned, tlm::tlm_command) const override;

  private:
    bram_port_timing timing_;
};

class axi_bram : public memory {
  public:
    // Parameters: size_bytes (32 KB), latency_cycles (2, PG078 estimate). Port: "socket".
    axi_bram(const sc_core::sc_module_name& name, const config::scope& params);
    socket_type& socket() { return port(0); }
    const bram_port_timing& timing() const { return timing_; }

  protected:
    uint64_t access_cycles(unsigned, tlm::tlm_command, uint64_t, unsigned len) override;
    uint64_t dmi_cycles(unsigned, tlm::tlm_command) const override { return 0; }

  private:
    bram_port_timing timing_;
};

class dual_port_bram : public memory {
  public:
    // Parameters: size_bytes (32 KB), a.latency_cycles (1), b.latency_cycles (2, the AXI BRAM
    // controller, PG078 estimate), a.word_bytes (1, 2 or 4; default 4). Ports "port_a" (custom
    // unit, grants DMI) and "port_b" (AXI); each port has its own reservation, as the two BRAM
    // ports are independent.
    dual_port_bram(const sc_core::sc_module_name& name, const config::scope& params);
    socket_type& port_a() { return port(0); }
    socket_type& port_b() { return port(1); }
    const bram_port_timing& timing(unsigned p) const { return timing_[p]; }

  protected:
    uint64_t access_cycles(unsigned p, tlm::tlm_command, uint64_t, unsigned len) override;
    uint64_t dmi_cycles(unsigned p, tlm::tlm_command) const override;

  private:
    bram_port_timing timing_[2];
};

// A BRAM inside a custom unit (a V3 processing element's histogram, LUT or row sums): on no
// bus and without sockets, reached only through the unit's timed ports (`bram_port`); the
// testbench reads it with peek. A memory like any other for fault injection.
class unit_bram : public memory {
  public:
    // Parameters: size_bytes (`default_size`, described by `what`).
    unit_bram(const sc_core::sc_module_name& name, const config::scope& params,
              uint64_t default_size, const std::string& what);

  protected:
    uint64_t access_cycles(unsigned, tlm::tlm_command, uint64_t, unsigned) override { return 1; }
    uint64_t dmi_cycles(unsigned, tlm::tlm_command) const override { return 0; }
};

} // namespace lnt::models
