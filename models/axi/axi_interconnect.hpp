// AXI4 crossbar: N master ports × M slave ports, address-decoded, with per-slave arbitration.
//
// A transaction is synchronised to its arrival time at the crossbar and waits there for the
// slave port's arbiter (round-robin or fixed-priority among the requests present at that
// time), so the arbitration policy really decides who goes first even under temporal
// decoupling. The winner holds the slave port for its data beats plus the re-arbitration
// bubbles; the rest of its latency (address and response forwarding, the slave's own time) is
// annotated, not waited.
//
// Timing of one transaction of `beats` = ceil(len / data width) beats, from its arrival:
//   wait for grant + AW/AR forward + (writes: W forward) + slave time + R or B forward.
// Bursts longer than max_burst_beats, or crossing a 4 KB boundary, are rejected
// (TLM_BURST_ERROR_RESPONSE): the initiator helpers split transfers themselves. An address no
// slave decodes answers TLM_ADDRESS_ERROR_RESPONSE (DECERR). Slaves see slave-local offsets.
// DMI is refused: it would bypass arbitration.
#pragma once

#include "models/common/component.hpp"

#include <deque>
#include <memory>
#include <string>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <vector>

namespace lnt::models {

class axi_interconnect : public component {
  public:
    using target_socket_type = tlm_utils::simple_target_socket_tagged<axi_interconnect>;
    using initiator_socket_type = tlm_utils::simple_initiator_socket_tagged<axi_interconnect>;

    struct timing {
        unsigned data_bytes;         // bus width
        uint64_t addr_cycles;        // AW / AR forward
        uint64_t w_cycles;           // W forward
        uint64_t r_cycles;           // R forward
        uint64_t b_cycles;           // B forward
        uint64_t arbitration_cycles; // bubbles each arbitration adds on a slave port
        unsigned max_burst_beats;
        bool fixed_priority; // else round-robin; fixed: lower master index wins
    };

    axi_interconnect(const sc_core::sc_module_name& name, const config::scope& params,
                     unsigned masters, unsigned slaves);

    // Bind a master's initiator socket here...
    target_socket_type& master_port(unsigned i) { return *masters_.at(i).socket; }
    // ...and this to a slave's target socket.
    initiator_socket_type& slave_port(unsigned j) { return *slaves_.at(j).socket; }

    // Maps [base, base+size) to slave port `j`, named `label` in statistics and errors.
    // Overlapping another mapping, or mapping a slave twice, throws std::logic_error.
    void map(unsigned j, uint64_t base, uint64_t size, const std::string& label);
    // Names master port `i` in statistics ("m<i>" until named).
    void name_master(unsigned i, const std::string& label) { masters_.at(i).label = label; }

    const struct timing& timing() const { return timing_; }
    unsigned beats(unsigned len) const {
        return (len + timing_.data_bytes - 1) / timing_.data_bytes;
    }

  private:
    struct port_counters {
        uint64_t* transactions = nullptr;
        uint64_t* bytes = nullptr;
        uint64_t* wait_cycles = nullptr;
    };
    struct master_state {
        std::unique_ptr<target_socket_type> socket;
        std::string label;
        port_counters counters;
    };
    struct slave_state {
        std::unique_ptr<initiator_socket_type> socket;
        std::string label;
        uint64_t base = 0, size = 0;
        bool mapped = false;
        sc_core::sc_time free_at;      // next time the arbiter may grant
        std::vector<unsigned> waiting; // masters requesting, in arrival order
        unsigned last_granted = ~0u;
        sc_core::sc_event granted;
        port_counters counters;
    };

    void b_transport(int master, tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    unsigned transport_dbg(int master, tlm::tlm_generic_payload& trans);
    bool get_direct_mem_ptr(int master, tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
    void end_of_elaboration() override;

    slave_state* decode(uint64_t addr);
    unsigned pick(const slave_state& s) const;
    void arbitrate(slave_state& s, unsigned master);

    struct timing timing_;
    std::vector<master_state> masters_;
    std::deque<slave_state> slaves_; // holds sc_events: never relocated
};

} // namespace lnt::models
