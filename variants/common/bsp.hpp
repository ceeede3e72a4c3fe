// Board-support layer every variant's MicroBlaze firmware is written against: what one PU is
// given (`pu_board`: its processor, the buffers on its LMB, its interrupt sources, the system
// map), the CDMA and mailbox drivers, interrupt handling, stage logging and the LUT's format.
// A PU's firmware sees only its board: never the platform, never another unit.
#pragma once

#include "lnt/lut_words.hpp"
#include "lnt/params.hpp"
#include "lnt/types.hpp"
#include "models/intc/axi_intc.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/address_map.hpp"
#include "variants/common/pu_context.hpp"
#include "variants/common/stage_log.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace lnt::variants {

// A device's interrupt line into a PU's interrupt controller, and how the handler clears it
// at the device (a write-1-to-clear register).
struct irq_source {
    unsigned input = 0;       // controller input
    uint64_t ack_address = 0; // the device's status register
    uint32_t ack_value = 0;   // the bits the handler writes to it
    std::string what;         // what the firmware waits for, for a blocked run's report
};

// What one PU's firmware is given.
struct pu_board {
    models::microblaze& pu;
    const address_map& map;
    const lnt_params& params;
    stage_log& log;
    std::map<std::string, local_region> lmb; // its local memory's regions and its LMB buffers
    std::string intc;                        // map region of its interrupt controller
    std::map<std::string, irq_source> irqs;  // by device: "cdma", "camera", mailbox names
    std::map<int, std::string> mailbox_to;   // peer unit -> mailbox region name ("mb_pu0_pu1")
    std::map<int, unsigned> mailbox_side;    // peer unit -> this PU's side of that mailbox
    std::map<std::string, unsigned> mailbox_depth; // the hardware's FIFO depths (xparameters)
    uint32_t intc_base = 0;                        // resolved by enable_interrupts
    const std::string* waiting = nullptr;          // what the firmware sleeps on, if it does

    const local_region& local(const std::string& name) const;
    const irq_source& irq(const std::string& device) const;
};

// A PU's interrupt controller (PG099) and the device lines its block wires to it.
class unit_interrupts {
  public:
    // The controller `<unit>_intc` with `inputs` inputs, parameters under `s.<unit>_intc`.
    unit_interrupts(const std::string& unit, const config::scope& s, unsigned inputs);
    // Wires `line` to the next input; the handler clears it by writing `ack_value` to
    // `ack_address`.
    void connect(const std::string& device, sc_core::sc_signal_in_if<bool>& line,
                 uint64_t ack_address, uint32_t ack_value, const std::string& what);
    models::axi_intc intc;
    std::map<std::string, irq_source> sources;
};

// Enables the controller's wired inputs and its output (IER, MER); call once the device
// drivers have enabled their own interrupts.
void enable_interrupts(pu_board& board);
// Sleeps until an interrupt, then runs the handler: saves context, reads the pending inputs,
// clears each at its device, acknowledges them at the controller, restores and returns. The caller
// then re-checks the device's status (a wake for another device is not lost: its status says so).
// `what` (default: the source's) says what the firmware waits for, for a blocked run's report.
void sleep_on(pu_board& board, const irq_source& device, const std::string* what = nullptr);

// The CDMA in simple mode, driven through M_AXI_DP: program SA, DA, BTT (PG034 sequence) once
// the engine is idle; wait by polling CDMASR, sleeping on its IOC interrupt in between.
class cdma_driver {
  public:
    explicit cdma_driver(pu_board& board);
    // Starts a copy; returns its sequence number.
    uint64_t copy(uint64_t src, uint64_t dst, uint32_t len);
    // Returns once copy `seq` (and every earlier one) is complete.
    void ensure_done(uint64_t seq) {
        if (seq > completed_) wait_idle();
    }
    void wait_idle();
    uint64_t last() const { return submitted_; }

  private:
    pu_board& board_;
    uint32_t base_;
    const irq_source& irq_;
    uint64_t submitted_ = 0, completed_ = 0;
};

// One PU's end of a mailbox to unit `peer`: blocking send/receive built on STATUS polling,
// sleeping on the mailbox's interrupt in between (RTA with RIT = 0: a word arrived; STA with
// SIT = depth - 1: room for one).
class mailbox_end {
  public:
    mailbox_end(pu_board& board, int peer);
    void send(uint32_t word);
    uint32_t receive();
    // Receives a tagged word; a different tag is a protocol error (firmware_error).
    uint32_t expect(uint32_t tag);
    // Receives a tagged word whose low byte is a buffer number below `buffers`: anything else
    // (a corrupted word) is a firmware_error, never an index out of range.
    uint32_t expect_buffer(uint32_t tag, uint32_t buffers);
    const std::string& name() const { return name_; }

  private:
    void trace_word(const char* what, uint32_t word, const sc_core::sc_time& start) const;

    pu_board& board_;
    std::string name_;
    uint64_t base_ = 0;
    const irq_source* irq_ = nullptr;
    std::string room_, word_; // what send and receive wait for
};

// Runs `body` as stage `stage` of `frame` on this PU and logs its cycles.
template <class F>
void run_stage(pu_board& board, pu_ctx& ctx, int frame, const char* name, F&& body) {
    board.pu.begin_span(std::string(name) + " f" + std::to_string(frame));
    body();
    ctx.flush();
    const models::span_record r = board.pu.end_span();
    board.log.add(frame, name, board.pu.basename(), r.start_cycle, r.end_cycle);
}

// A PU's local memory as the firmware lays it out: named regions, checked against the LMB
// with an estimate of the code size at elaboration.
struct local_layout {
    struct item {
        std::string name;
        uint32_t offset = 0;
        uint64_t bytes = 0;
    };
    std::vector<item> items;
    uint64_t code_bytes = 0; // estimate of the firmware's code and stack

    local_layout& add(const std::string& name, uint32_t offset, uint64_t bytes) {
        items.push_back({name, offset, bytes});
        return *this;
    }
    uint64_t data_bytes() const;
    // Throws config::error naming `size_key` when the regions overlap or data and code do
    // not fit in `lmb_bytes`.
    void check(uint64_t lmb_bytes, const std::string& size_key) const;
    // Checks against `pu`'s local memory and reports its fill in the PU's statistics
    // (lmb.data_bytes, lmb.code_bytes_estimate, lmb.free_bytes).
    void check_and_report(models::microblaze& pu, const std::string& size_key) const;
};

} // namespace lnt::variants
