// AXI CDMA in simple mode (PG034): a register-programmed memory-to-memory copy engine that
// moves data through the interconnect as a bus master.
//
// Registers (AXI-Lite slave "s_axi_lite"): CDMACR 0x00, CDMASR 0x04, SA 0x18, DA 0x20,
// BTT 0x28; writing BTT starts a transfer. CDMASR: Idle (bit 1), DMAIntErr (4), DMASlvErr (5),
// DMADecErr (6), IOC_Irq (12), Err_Irq (14); the two Irq bits are write-1-to-clear. CDMACR:
// Reset (bit 2), IOC_IrqEn (12), Err_IrqEn (14). IOC_Irq is set at every completion and Err_Irq
// at every error whatever the enables; the interrupt output is the level
// (IOC_Irq & IOC_IrqEn) | (Err_Irq & Err_IrqEn), so enabling with a bit already set raises it
// and W1C or disabling drops it. Its rising edges are counted (`irq_raised`).
//
// Errors, as the IP reports them: BTT = 0 sets DMAIntErr (PG034, BTT register). Writing SA,
// DA or BTT while busy is undefined in PG034; here the write is ignored and DMAIntErr is set,
// so a firmware bug shows. A bus error during the copy sets DMADecErr (decode error) or
// DMASlvErr (any other error response) and halts. Every error sets Err_Irq; error bits stay
// until CDMACR.Reset, and while any is set new transfers are refused.
//
// Timing: after `setup_cycles`, the copy is split into bursts of `burst_beats` (none crossing
// 4 KB on either side). The read of burst k+1 overlaps the write of burst k (one burst of
// read-ahead, as the DataMover's read and write channels are independent); each write waits
// for its burst's data and for the previous write's response. The achieved throughput thus
// follows from the per-burst overheads of the interconnect and the memories (no fixed
// efficiency figure is applied).
#pragma once

#include "models/common/component.hpp"
#include "models/common/fault.hpp"
#include "models/common/initiator.hpp"
#include "models/common/register_bank.hpp"

#include <map>
#include <systemc>
#include <tlm_utils/simple_target_socket.h>
#include <vector>

namespace lnt::models {

class cdma : public component {
  public:
    enum : uint32_t {
        CDMACR = 0x00,
        CDMASR = 0x04,
        SA = 0x18,
        DA = 0x20,
        BTT = 0x28,
    };
    enum : uint32_t {
        CR_RESET = 1u << 2,
        CR_IOC_IRQ_EN = 1u << 12,
        CR_ERR_IRQ_EN = 1u << 14,
        SR_IDLE = 1u << 1,
        SR_DMA_INT_ERR = 1u << 4,
        SR_DMA_SLV_ERR = 1u << 5,
        SR_DMA_DEC_ERR = 1u << 6,
        SR_IOC_IRQ = 1u << 12,
        SR_ERR_IRQ = 1u << 14,
    };

    // Parameters: burst_beats, data_width_bits, setup_cycles, lite_cycles (see README).
    cdma(const sc_core::sc_module_name& name, const config::scope& params);

    tlm_utils::simple_target_socket<cdma> s_axi_lite{"s_axi_lite"};
    initiator_port m_axi{"m_axi", *this};

    // Interrupt output (level). Wait on irq().posedge_event() after timeline::sync().
    const sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& irq() const { return irq_; }
    // The same, to bind an interrupt controller's input.
    sc_core::sc_signal_in_if<bool>& irq() { return irq_; }
    // Notified when a transfer ends (done or error), at its end time.
    const sc_core::sc_event& done_event() const { return done_; }
    bool idle() const { return (sr_->value & SR_IDLE) != 0; }

    // Fault injection: transfer `n` (from 0, in the order they start) skips its last burst and
    // still completes, or delivers its last byte with bit `bit` flipped.
    enum class fault { drop_last_burst, flip_last_byte };
    void plant_fault(uint64_t n, fault kind, unsigned bit, fault_report report);
    uint64_t transfers_started() const { return transfers_; }
    unsigned burst_bytes() const { return burst_beats_ * data_bytes_; }
    unsigned burst_beats() const { return burst_beats_; }

  private:
    void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    unsigned transport_dbg(tlm::tlm_generic_payload& trans);
    void engine();
    void copy(uint64_t src, uint64_t dst, uint64_t len);
    void raise_error(uint32_t bit);
    void update_irq();

    mutable register_bank regs_;
    // The registers, looked up by name once (the bank's map does not move them): every copy
    // reads and writes them.
    reg *cr_ = nullptr, *sr_ = nullptr, *sa_ = nullptr, *da_ = nullptr, *btt_ = nullptr;
    unsigned burst_beats_;
    unsigned data_bytes_;
    uint64_t setup_cycles_;
    uint64_t lite_cycles_;
    bool abort_ = false;
    bool irq_level_ = false;
    uint64_t& irq_raised_;        // rising edges of the interrupt output
    uint64_t& register_accesses_; // counters on the hot path, looked up once
    uint64_t& bursts_;
    uint64_t& bytes_copied_;
    sc_core::sc_time access_time_;       // absolute time of the register access being served
    std::vector<unsigned char> staging_; // data of the copy in flight
    struct burst {
        uint64_t offset;
        unsigned bytes;
        sc_core::sc_time ready; // data read, ready to write
    };
    std::vector<burst> plan_; // the copy's bursts (reused across copies)
    struct planted {
        fault kind;
        unsigned bit;
        fault_report report;
    };
    std::multimap<uint64_t, planted> faults_; // by transfer number
    uint64_t transfers_ = 0;
    sc_core::sc_event start_;
    sc_core::sc_event done_;
    sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS> irq_{"irq"};
};

} // namespace lnt::models
