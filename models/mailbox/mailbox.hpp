// AXI Mailbox (XMbox-like): two FIFOs between two AXI-Lite interfaces s0 and s1. What one side
// writes to WRITE, the other side reads from READ.
//
// Registers per side (xmbox_hw.h offsets): WRITE 0x00, READ 0x08, STATUS 0x10, ERROR 0x14,
// SIT 0x18, RIT 0x1C, IS 0x20, IE 0x24, IP 0x28. STATUS: EMPTY (bit 0, nothing to read),
// FULL (bit 1, no room to write), STA (bit 2, own send FIFO level <= SIT), RTA (bit 3, receive
// FIFO level > RIT). ERROR (cleared by reading it): bit 0 read while empty, bit 1 write while
// full. IS (write 1 to clear): STA 0x1, RTA 0x2, ERR 0x4, set when the condition arises; IP =
// IS & IE; a side's interrupt output is high while IP != 0.
//
// Nothing blocks in the mailbox: reading empty returns 0 and sets ERROR, writing full drops
// the word and sets ERROR, as the IP does. Software waits by polling STATUS or on the
// interrupt; data_event()/space_event() let a HAL wait without polling.
//
// IS bits are set when their condition arises (STATUS.STA or RTA going from clear to set), so a
// firmware that sleeps on the interrupt acknowledges IS first, then checks STATUS, and sleeps
// only if the condition does not hold: a condition arising after the check is latched in IS and
// the line is already high. To sleep until a word arrives: RIT = 0, IE.RTA. To sleep until
// there is room to send: SIT = depth - 1, IE.STA.
//
// Statistics: words, write_full_errors, read_empty_errors, s<i>.irq_raised (rises of side i's
// line), s<i>_to_s<j>.max_level (most words the FIFO from side i ever held: whether `depth`
// ever mattered).
#pragma once

#include "models/common/component.hpp"
#include "models/common/fault.hpp"
#include "models/common/register_bank.hpp"

#include <deque>
#include <map>
#include <memory>
#include <systemc>
#include <tlm_utils/simple_target_socket.h>

namespace lnt::models {

class mailbox : public component {
  public:
    enum : uint32_t {
        WRITE = 0x00,
        READ = 0x08,
        STATUS = 0x10,
        ERROR = 0x14,
        SIT = 0x18,
        RIT = 0x1C,
        IS = 0x20,
        IE = 0x24,
        IP = 0x28,
    };
    enum : uint32_t {
        STATUS_EMPTY = 1u << 0,
        STATUS_FULL = 1u << 1,
        STATUS_STA = 1u << 2,
        STATUS_RTA = 1u << 3,
        ERROR_EMPTY = 1u << 0,
        ERROR_FULL = 1u << 1,
        INT_STA = 1u << 0,
        INT_RTA = 1u << 1,
        INT_ERR = 1u << 2,
    };
    using socket_type = tlm_utils::simple_target_socket_tagged<mailbox>;

    // Parameters: depth (16), lite_cycles (2).
    mailbox(const sc_core::sc_module_name& name, const config::scope& params);

    socket_type& side(unsigned i) { return *sockets_[i]; }
    const sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& irq(unsigned i) const {
        return *irq_[i];
    }
    // The same, to bind an interrupt controller's input.
    sc_core::sc_signal_in_if<bool>& irq(unsigned i) { return *irq_[i]; }
    // Notified when side `i` gets a word to read / room to write.
    const sc_core::sc_event& data_event(unsigned i) const { return data_[i]; }
    const sc_core::sc_event& space_event(unsigned i) const { return space_[i]; }
    unsigned depth() const { return depth_; }
    // Words waiting for side `i` to read.
    size_t pending(unsigned i) const { return fifo_[1 - i].size(); }
    // Words side `i` can still write before its FIFO is full (the FULL flag a hardware
    // master watches).
    size_t room(unsigned i) const { return depth_ - fifo_[i].size(); }

    // Fault injection: word `n` (from 0, counting both directions in the order written)
    // arrives incremented by one.
    void plant_increment(uint64_t n, fault_report report) { faults_.emplace(n, std::move(report)); }

  private:
    void b_transport(int side, tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    uint32_t status(unsigned i) const;
    void update(unsigned i);
    void update_both() {
        update(0);
        update(1);
    }

    unsigned depth_;
    uint64_t lite_cycles_;
    std::deque<uint32_t> fifo_[2]; // fifo_[i]: written by side i, read by side 1-i
    std::unique_ptr<register_bank> regs_[2];
    std::unique_ptr<socket_type> sockets_[2];
    std::unique_ptr<sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>> irq_[2];
    uint32_t last_status_[2] = {0, 0};
    std::map<uint64_t, fault_report> faults_; // by word number
    uint64_t words_written_ = 0;
    uint64_t* words_ = nullptr; // counter, looked up once
    bool irq_level_[2] = {false, false};
    uint64_t* irq_raised_[2] = {nullptr, nullptr}; // rises of side i's interrupt output
    uint64_t* max_level_[2] = {nullptr, nullptr};  // most words fifo_[i] ever held
    sc_core::sc_event data_[2], space_[2];
};

} // namespace lnt::models
