// AXI interrupt controller (Xilinx axi_intc, PG099): N interrupt inputs (wires), one level
// interrupt output to a processor's Interrupt input, and an AXI-Lite register slave.
//
// Registers (PG099 offsets; bit i is input i, bits at or above the input count read 0):
//   0x00 ISR  status: input i is (or was) active. Before MER.HIE is set, hardware inputs are
//             ignored and a write sets ISR bits (software interrupts); afterwards writes are
//             ignored.
//   0x04 IPR  (RO) ISR & IER
//   0x08 IER  enables
//   0x0C IAR  (WO) write 1 to acknowledge: clears the ISR bit (a level input still active
//             sets it again at once: clear the source first)
//   0x10 SIE  (WO) write 1 to set IER bits;  0x14 CIE (WO) write 1 to clear IER bits
//   0x18 IVR  (RO) the lowest-numbered pending input (bit 0 has the highest priority, PG099),
//             0xFFFFFFFF when none
//   0x1C MER  b0 ME (the output may assert), b1 HIE (hardware inputs enabled; once set it
//             stays set until reset, as PG099 says)
// Inputs are level (active high or low) or edge (rising or falling) per input, as PG099's
// C_KIND_OF_INTR / C_KIND_OF_EDGE / C_KIND_OF_LVL. The output is a level: high while ME and
// IPR != 0, `irq_latency_cycles` after the change that makes it so (input change, or the
// register access's time). No fast-interrupt mode (IMR/IVAR), no cascading.
#pragma once

#include "models/common/component.hpp"
#include "models/common/register_bank.hpp"

#include <memory>
#include <string>
#include <systemc>
#include <tlm_utils/simple_target_socket.h>
#include <vector>

namespace lnt::models {

class axi_intc : public component {
  public:
    enum : uint32_t {
        ISR = 0x00,
        IPR = 0x04,
        IER = 0x08,
        IAR = 0x0C,
        SIE = 0x10,
        CIE = 0x14,
        IVR = 0x18,
        MER = 0x1C,
    };
    enum : uint32_t { MER_ME = 1u << 0, MER_HIE = 1u << 1, IVR_NONE = 0xFFFFFFFFu };
    using input_port =
        sc_core::sc_port<sc_core::sc_signal_in_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND>;

    // `inputs`: 1-32 interrupt inputs (PG099 C_NUM_INTR_INPUTS). Parameters: kind_of_intr,
    // kind_of_edge, kind_of_lvl, irq_latency_cycles, lite_cycles, clock_mhz (see README).
    axi_intc(const sc_core::sc_module_name& name, const config::scope& params, unsigned inputs);

    tlm_utils::simple_target_socket<axi_intc> s_axi_lite{"s_axi_lite"};
    // Bind each to a source's interrupt signal; an unbound input stays inactive.
    input_port& intr(unsigned i) { return *inputs_.at(i).port; }
    // Names input `i` in statistics (`<label>.raised`, `<label>.acknowledged`; "in<i>" until
    // named).
    void name_input(unsigned i, const std::string& label) { inputs_.at(i).label = label; }
    unsigned inputs() const { return static_cast<unsigned>(inputs_.size()); }

    // The interrupt output, to a processor's `irq` port.
    sc_core::sc_signal_in_if<bool>& irq() { return irq_; }
    const sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& irq() const { return irq_; }

  private:
    struct input {
        std::unique_ptr<input_port> port;
        std::string label;
        bool last = false;          // the input's value at the previous sample (edge detection)
        uint64_t* raised = nullptr; // its counters, bound at the end of elaboration
        uint64_t* acknowledged = nullptr;
    };

    input& counters(input& x);
    void end_of_elaboration() override;
    void sample();
    bool active(unsigned i) const;
    // Sets ISR bits (counting each newly raised input) at `at` and schedules the output.
    void raise(uint32_t bits, const sc_core::sc_time& at);
    // Schedules the output's re-evaluation for `at` + irq_latency_cycles.
    void changed(const sc_core::sc_time& at);
    void drive_output();
    void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    unsigned transport_dbg(tlm::tlm_generic_payload& trans);
    uint32_t& value(const char* name) { return regs_[name].value; }

    std::vector<input> inputs_;
    uint32_t mask_; // bits of the inputs that exist
    uint32_t edge_, rising_, high_;
    uint64_t latency_cycles_, lite_cycles_;
    mutable register_bank regs_;
    sc_core::sc_time access_time_; // absolute time of the register access being served
    sc_core::sc_event update_;
    bool level_ = false;
    uint64_t& irq_assertions_;
    uint64_t& register_accesses_;
    sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS> irq_{"irq"};
};

} // namespace lnt::models
