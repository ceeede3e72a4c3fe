// Board-support layer every variant's MicroBlaze firmware is written against: what one PU is
// given (`pu_board`: its processor, the buffers on its LMB, its interrupt sources, the system
// map), the CDMA and mailbox drivers, interrupt handling, stage logging and the LUT's format.
// A PU's firmware sees only its board: never the platform, never another unit.
#pragma once

#include "lnt/params.hpp"
#include "lnt/types.hpp"
#include "models/camera/camera.hpp"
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

// An interrupt source as a PU's firmware sees it: an interrupt line of the device, and the
// device condition the handler checks. (The line is the model's completion event.)
struct irq_source {
    const sc_core::sc_event* line = nullptr;
    std::function<bool()> asserted; // the device's condition, as its status register says
    std::string what;               // what the firmware waits for, for a blocked run's report
};

// What one PU's firmware is given.
struct pu_board {
    models::microblaze& pu;
    const address_map& map;
    const lnt_params& params;
    stage_log& log;
    std::map<std::string, local_region> lmb; // its local memory's regions and its LMB buffers
    std::map<std::string, irq_source> irqs;  // by device: "cdma", "camera", mailbox names
    std::map<int, std::string> mailbox_to;   // peer unit -> mailbox region name ("mb_pu0_pu1")
    std::map<int, unsigned> mailbox_side;    // peer unit -> this PU's side of that mailbox
    models::camera* camera = nullptr;        // PU0 only: the frame ring's state

    const local_region& local(const std::string& name) const;
    const irq_source& irq(const std::string& device) const;
};

// Sleeps until `source` interrupts, then pays the interrupt entry.
void take_interrupt(pu_board& board, const irq_source& source);

// The CDMA in simple mode, driven through M_AXI_DP: program SA, DA, BTT (PG034 sequence) once
// the engine is idle; wait by polling CDMASR, sleeping on its interrupt in between.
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
    uint64_t submitted_ = 0, completed_ = 0;
};

// One PU's end of a mailbox to unit `peer`: blocking send/receive built on STATUS polling,
// sleeping on the mailbox's interrupt in between.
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
    const irq_source* data_ = nullptr;
    const irq_source* space_ = nullptr;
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
};

// The LUT as the firmware stores and sends it, one slot: used, mu[3], w (2 words), acms[6]
// (2 words each), dcms (4 words), cms[6] (2 words each).
inline constexpr unsigned lut_slot_words = 1 + 3 + 2 + 12 + 4 + 12;
std::vector<uint32_t> serialize_lut(const std::vector<learned_model>& lut);
std::vector<learned_model> deserialize_lut(const std::vector<uint32_t>& words, int slots);

} // namespace lnt::variants
