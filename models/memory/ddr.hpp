// DDR3 behind the MIG controller, seen from its AXI slave port (one controller, so one
// reservation: masters reaching DDR serialise on it).
//
// An access costs the first-word latency (read or write) plus one cycle for every further bus
// word. With the optional row model, each bank keeps its open row and an access to another row
// adds a row-miss penalty; off by default, the first-word latency then stands for a page hit.
// No DMI: the latency is not per word.
#pragma once

#include "models/memory/memory.hpp"

#include <vector>

namespace lnt::models {

class ddr : public memory {
  public:
    struct timing {
        uint64_t read_latency_cycles;
        uint64_t write_latency_cycles;
        unsigned beat_bytes;
        bool row_model;
        uint64_t row_bytes;
        unsigned banks;
        uint64_t row_miss_cycles;
    };

    // Parameters (under `params`): size_bytes, read_latency_cycles, write_latency_cycles,
    // beat_bytes, row_model, row_bytes, banks, row_miss_cycles (defaults in models/README.md).
    ddr(const sc_core::sc_module_name& name, const config::scope& params);
    socket_type& socket() { return port(0); }
    const struct timing& timing() const { return timing_; }
    // Cycles an access would take with every row open (what the parameters imply).
    uint64_t nominal_cycles(tlm::tlm_command cmd, unsigned len) const;

  protected:
    uint64_t access_cycles(unsigned, tlm::tlm_command cmd, uint64_t offset, unsigned len) override;
    uint64_t dmi_cycles(unsigned, tlm::tlm_command) const override { return 0; }

  private:
    struct timing timing_;
    std::vector<int64_t> open_row_; // per bank, -1 when closed
};

} // namespace lnt::models
