// A V2 co-processor (paper 5.2, Fig. 12): an FSL slave interface on the link its PU puts on,
// the `data_in` register, input multiplexers (data_in, clear_reg, preg), an FSM that sequences
// the data flow, DSP48E1 slices computing through the bit-accurate slice model, and `data_out`
// sent back with the end signal over the link the PU gets from.
//
// The FSM is event-driven: it steps when a word reaches data_in. The input link calls it in the
// thread of the PU that put the word, and the FSM keeps its own time in cycles of its clock, so
// its schedule is a clocked FSM's: a word is latched at the later of the cycle the FSM is free
// and the cycle the word is readable; an operation issues on a slice at the first cycle both
// its operands are ready and the slice is free (one a cycle, initiation interval 1) and its
// result is usable `latency` cycles later, the slice's pipeline registers (AREG/BREG, MREG,
// PREG); data_out leaves when its value is ready and the output FIFO has a slot. The slot a
// latched word frees is what lets the PU's next put proceed: a slow co-processor back-pressures
// its PU through the full FIFO. The slices compute with `dsp48e1::slice::eval`, the model's
// functional form of one operation whose inputs meet at P (what the pipeline's alignment gives).
//
// Protocol shared by the co-processors: a word with the FSL control bit set is a command
// (`command_word`: opcode and a count in the data), the words after it are its operands; the
// last result word of a command carries the control bit, the end signal. A call, from command
// to end, is one span on the co-processor's trace track.
#pragma once

#include "config/params.hpp"
#include "models/common/component.hpp"
#include "models/dsp48e1/dsp48e1.hpp"
#include "models/dsp48e1/timed_slice.hpp"
#include "models/fsl/fsl_link.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lnt::models::coproc {

// A command word's data: opcode in [31:24], a count or parameter in [23:0].
constexpr uint32_t command_word(uint8_t opcode, uint32_t count) {
    return (uint32_t{opcode} << 24) | (count & 0xffffff);
}
constexpr uint8_t opcode_of(uint32_t data) {
    return static_cast<uint8_t>(data >> 24);
}
constexpr uint32_t count_of(uint32_t data) {
    return data & 0xffffff;
}

// Thrown for a word the FSM cannot accept in its state (a protocol error of the firmware).
class protocol_error : public std::logic_error {
  public:
    using std::logic_error::logic_error;
};

class coprocessor : public component {
  public:
    // `params`: clock_mhz, `fsl_in.*` and `fsl_out.*` (the two links' parameters), and the
    // pipeline registers `dsp.areg` (AREG and BREG), `dsp.creg`, `dsp.mreg`, `dsp.preg`,
    // `dsp.ctrlreg` (dsp48e1::pipeline_registers), shared by all of this co-processor's slices;
    // `slices` gives each slice's other attributes.
    coprocessor(const sc_core::sc_module_name& name, const config::scope& params,
                const std::vector<dsp48e1::attributes>& slices);

    // The link the PU's FSL master port puts on (into data_in), and the one its slave port
    // gets from (data_out).
    fsl_link& from_pu() { return *in_; }
    fsl_link& to_pu() { return *out_; }

    std::size_t slice_count() const { return slices_.size(); }
    unsigned latency(std::size_t s) const { return slices_.at(s).latency(); }
    uint64_t slice_ops(std::size_t s) const { return slices_.at(s).ops(); }
    // The FSM's cycle: when it is next free to latch a word.
    uint64_t cycle() const { return cycle_; }
    // Statistics (components.csv): transactions = calls, busy_cycles (command latched to end
    // word sent, summed over calls), idle_cycles (waiting for a command), words_in, words_out,
    // fsl_out_stall_cycles (data_out waiting for a slot), per slice dsp<i>.ops and
    // dsp<i>.utilisation_permille (operations per 1000 busy cycles); the links' own rows give
    // the stalls each way (fsl_in.full_stall_cycles: the PU waiting to put; fsl_in.
    // empty_stall_cycles: the FSM waiting for a word; fsl_out.empty_stall_cycles: the PU
    // waiting for a result).
    // Calls (commands) completed.
    uint64_t calls() const { return calls_; }

  protected:
    // The FSM's step for `w`, latched into data_in at cycle(). Throws protocol_error for a
    // word the current state does not take.
    virtual void on_word(const fsl_word& w) = 0;
    // The FSM's steps for the `n` oldest words of the input link, a burst its PU put at once
    // (fsl_link::put_burst): each latched (latch()) and stepped in turn, as n words one at a
    // time. A co-processor whose FSM is on the word path overrides it with its step inline.
    virtual void on_burst(std::size_t n) {
        for (std::size_t k = 0; k < n; ++k) on_word(latch());
    }
    // Latches the oldest word of the input link into data_in, at the later of cycle() and the
    // cycle it is readable; cycle() moves past that edge.
    fsl_word latch();
    // latch() of a word the input link handed over directly (fsl_link::direct_put), readable
    // at `readable`.
    void latch_direct(const sc_core::sc_time& readable);

    // The FSM latches no word before cycle `c`. The rule every co-processor follows: a word
    // may latch in the cycle of the last operation that reads the previous one (the slice's
    // input register and data_in load on the same edge), so `c` is that operation's issue.
    void busy_until(uint64_t c);
    // One operation on slice `s`, issued at the first cycle >= `at` the slice is free.
    // Returns the slice's outputs; `ready` receives the cycle its result is usable.
    // Inline: millions of operations a frame.
    dsp48e1::outputs issue(std::size_t s, const dsp48e1::inputs& op, uint64_t at, uint64_t& ready) {
        return slices_[s].issue(op, at, ready);
    }
    // Slice `s` itself, for datapaths shared with V3's elements (models/dsp48e1/*_datapath.hpp)
    // that issue on it directly. Valid for the co-processor's lifetime.
    dsp48e1::timed_slice& slice(std::size_t s) { return slices_.at(s); }
    // Operations the hardware issues on slice `s` that the simulator did not evaluate, because
    // it remembered their result (a verdict cached per colour): counted, not computed. The
    // caller keeps their schedule itself.
    void count_ops(std::size_t s, uint64_t n) { slices_[s].count(n); }
    // A slice's P register, as the last operation left it (the `preg` input of the muxes).
    uint64_t p_of(std::size_t s) const { return slices_.at(s).p(); }
    // data_out, with the end signal on the call's last word, sent at cycle `at`, or later when
    // data_out still holds the previous word or the output FIFO has no slot. The output path
    // is its own: the FSM goes on latching input words meanwhile.
    void send(uint32_t data, bool end, uint64_t at);
    // For a co-processor whose `slices` accumulate in P: refuses PREG = 0 at construction,
    // naming the parameter (the slice model would only fail at the first such operation).
    void require_preg(const char* slices) const { regs_.require_preg(slices); }
    // Marks the start of a call (the command word latched now).
    void begin_call(const char* what);
    // Operand words expected by the current command (for the protocol errors' messages).
    [[noreturn]] void reject(const fsl_word& w, const std::string& state) const;

  private:
    void take() { on_word(latch()); }
    // cycle() as a time; and the bookkeeping of a word latched from the link at `taken`.
    const sc_core::sc_time& free_time();
    void latched(const sc_core::sc_time& taken);
    void latched_at(uint64_t at); // the same, latched at cycle `at`

    std::unique_ptr<fsl_link> in_, out_;
    dsp48e1::pipeline_registers regs_;
    std::vector<dsp48e1::timed_slice> slices_;
    std::vector<uint64_t*> utilisation_; // per slice: operations per 1000 busy cycles
    uint64_t cycle_ = 0;
    uint64_t time_cycle_ = 0; // the cycle cycle_time_ is the start of
    sc_core::sc_time cycle_time_;
    bool input_clock_ = false; // the input link runs on this FSM's clock
    uint64_t out_free_ = 0;    // first cycle data_out can take the next word
    uint64_t send_cycle_ = 0;  // the cycle send_time_ is the start of
    sc_core::sc_time send_time_;
    uint64_t calls_ = 0;
    uint64_t call_start_ = 0;
    uint64_t busy_total_ = 0;
    const char* call_name_ = nullptr;
    uint64_t& words_in_;
    uint64_t& words_out_;
    uint64_t& idle_cycles_;
    uint64_t& out_stall_;
    cycle_counter cycles_in_; // cycles_in without a division, for the wait on every word
};

inline const sc_core::sc_time& coprocessor::free_time() {
    // The FSM's free cycle as a time, moved on from the last one (short steps come from the
    // component's table; sc_time::from_value is out of line).
    if (cycle_ != time_cycle_) {
        cycle_time_ = cycle_ > time_cycle_ && cycle_ - time_cycle_ < 64
                          ? cycle_time_ + cycles(cycle_ - time_cycle_)
                          : cycles(cycle_);
        time_cycle_ = cycle_;
    }
    return cycle_time_;
}

inline void coprocessor::latched(const sc_core::sc_time& taken) {
    latched_at(taken == cycle_time_ ? cycle_ : cycle_ + cycles_in_(taken - cycle_time_));
}

inline void coprocessor::latched_at(uint64_t at) {
    if (!call_name_) idle_cycles_ += at - cycle_; // waiting for the next command
    cycle_ = at + 1;                              // data_in loads on this edge
    ++words_in_;
}

inline fsl_word coprocessor::latch() {
    sc_core::sc_time taken;
    const fsl_word w = in_->take(free_time(), taken);
    latched(taken);
    return w;
}

inline void coprocessor::latch_direct(const sc_core::sc_time& readable) {
    uint64_t waited = 0;
    const sc_core::sc_time taken = in_->direct_take(readable, free_time(), waited);
    // On the input link's clock, the link's stall from cycle() is the wait in cycles.
    if (input_clock_)
        latched_at(cycle_ + waited);
    else
        latched(taken);
}

} // namespace lnt::models::coproc
