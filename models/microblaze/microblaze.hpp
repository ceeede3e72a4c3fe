// MicroBlaze processing unit: runs one firmware function (C++ on its own SC_THREAD) through a
// HAL, and times it.
//
// Time. The firmware thread keeps a local time ahead of SystemC time (a `timeline`, the quantum
// keeper of models/common). Instruction charges, LMB accesses and M_AXI_DP round trips only move
// that local time; the thread yields to SystemC when a quantum ahead, or before it waits for
// something (an FSL word, an interrupt, an event). Charging a million instructions is one
// addition, not a million wait() calls.
//
// Cost model (README.md has the table). Each instruction class costs its cycles for the
// configured pipeline (5-stage or 3-stage, timing-facts.md "MicroBlaze"); a missing hardware
// multiplier, barrel shifter or divider costs its software sequence instead. Load-use and
// multiply-use hazards of the 5-stage pipeline are average stalls per instruction (parameters).
// A taken branch costs 2 or 3 cycles by whether its delay slot is filled (`delay_slot_filled`).
// The LNT kernels' loops cost the mixes of the loop table (loop_costs.hpp), scaled by the PU's
// per-stage calibration factors (`scale.S<n>`). Fractions of a cycle accumulate exactly (in
// 1/1000 cycle) and time advances by whole cycles.
//
// Memories. The PU owns its LMB BRAM (models/memory lmb_bram, parameters under `<pu>.lmb`),
// reached through DMI: a load or store costs its instruction class, plus any LMB latency beyond
// the one cycle the pipeline's memory stage hides. M_AXI_DP (`dp()`) is an initiator port to be
// bound to the interconnect (or a target): one outstanding transaction, in order, and every
// access - store included - waits for its response, so the round trip is in the local time.
#pragma once

#include "config/params.hpp"
#include "lnt/loops.hpp"
#include "models/common/component.hpp"
#include "models/common/initiator.hpp"
#include "models/fsl/fsl_link.hpp"
#include "models/memory/bram.hpp"
#include "models/microblaze/instructions.hpp"
#include "models/microblaze/loop_costs.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <systemc>
#include <type_traits>
#include <vector>

namespace lnt::models {

// A firmware span (a stage, a task): cycle numbers of this PU's clock.
struct span_record {
    std::string name;
    uint64_t start_cycle = 0;
    uint64_t end_cycle = 0;
};

// Thrown for firmware misuse of the HAL (unaligned access, unconnected FSL port, ...).
class firmware_error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class microblaze : public component {
  public:
    using firmware = std::function<void(microblaze&)>;

    static constexpr int stages = 10; // S1..S10

    // Resolved configuration (parameters under the PU's scope).
    struct config_values {
        unsigned pipeline; // 5 or 3
        bool use_hw_mul, use_barrel, use_div;
        double load_use_stall;    // average stall cycles per LMB load (5-stage)
        double mul_use_stall;     // average stall cycles per hardware mul (5-stage)
        double soft_shift_amount; // average shift amount without the barrel shifter
        uint64_t soft_mul_cycles; // software multiply routine
        uint64_t soft_div_cycles; // software divide routine
        double delay_slot_filled; // fraction of fillable taken branches with a filled slot
        uint64_t axi_issue_cycles, axi_response_cycles;
        uint64_t irq_entry_cycles;
        // The measured option set (loop_costs.hpp) whose loop table the PU charges: the one
        // compiled for its use_div (the barrel shifter and multiplier re-cost its instructions).
        std::string option_set;
        std::array<bool, stages> runs_stage;    // S<n> at [n - 1]: its kernel loops run here
        std::array<double, stages> stage_scale; // calibration of those loops' mixes
    };

    // Parameters under `params` (see README.md); the LMB BRAM's under `params.lmb`.
    // `kernel_stages`: the stages (1..10) whose kernel loops this PU runs. Only those have a
    // `scale.S<n>` parameter, so setting another is an unknown-parameter error; a loop of
    // another stage is a firmware_error.
    microblaze(const sc_core::sc_module_name& name, const config::scope& params,
               const std::vector<int>& kernel_stages = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});

    // ---- Wiring (before sc_start) -----------------------------------------------------------
    // M_AXI_DP: bind `dp().socket` to the interconnect or a target.
    initiator_port& dp() { return dp_; }
    lmb_bram& lmb() { return lmb_; }
    // FSL master port `i` (put side) and slave port `i` (get side), 0..15.
    void connect_fsl_master(unsigned i, fsl_link& link);
    void connect_fsl_slave(unsigned i, fsl_link& link);
    // Level-sensitive Interrupt input (optional): bind to a sc_signal<bool>.
    sc_core::sc_port<sc_core::sc_signal_in_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND> irq;
    // Edge-style interrupt from a model: latched until the firmware's next wait_interrupt().
    // `delay` is the raiser's local offset, so a decoupled raiser is seen at its own time
    // (raises pending at once merge into the earliest, as sc_event notifications do).
    void raise_interrupt(const sc_core::sc_time& delay = sc_core::SC_ZERO_TIME);
    // The firmware, started at time 0 (or at once if given during the simulation).
    void run(firmware fw);
    bool finished() const { return finished_; }
    const sc_core::sc_event& finished_event() const { return finished_event_; }

    // ---- HAL: call only from the firmware ----------------------------------------------------
    // Execution context for the LNT kernels (lnt/exec.hpp): `trips` of kernel loop `l` at the
    // table's mix (loop_costs.hpp) and the loop's instructions per report, scaled by the loop's
    // stage's `scale.S<n>`.
    void loop(lnt::loop l, uint64_t trips = 1);
    // `trips` of a HAL or firmware loop of the table (no stage: not scaled).
    void loop(firmware_loop l, uint64_t trips = 1) {
        charge(loops_[lnt::loop_count + static_cast<std::size_t>(l)].mix, trips);
    }
    // The firmware's own instructions (not scaled).
    void charge(const op_mix& mix, uint64_t times = 1);
    void charge(op o, uint64_t n = 1);
    // `n` shifts by `amount` bits: one barrel-shift instruction each, or `amount` single-bit
    // shifts without the barrel shifter.
    void charge_shift(unsigned amount, uint64_t n = 1);
    // Cycles the instruction classes cannot express (e.g. a known stall).
    void charge_cycles(uint64_t n);

    // LMB (addresses are LMB offsets, 0 .. lmb size - 1). Out of range: bus_error naming the
    // address. Unaligned: firmware_error.
    uint8_t lmb_load8(uint32_t addr) { return lmb_load<uint8_t>(addr); }
    uint16_t lmb_load16(uint32_t addr) { return lmb_load<uint16_t>(addr); }
    uint32_t lmb_load32(uint32_t addr) { return lmb_load<uint32_t>(addr); }
    void lmb_store8(uint32_t addr, uint8_t v) { lmb_store<uint8_t>(addr, v); }
    void lmb_store16(uint32_t addr, uint16_t v) { lmb_store<uint16_t>(addr, v); }
    void lmb_store32(uint32_t addr, uint32_t v) { lmb_store<uint32_t>(addr, v); }
    template <class T>
    T lmb_load(uint32_t addr);
    template <class T>
    void lmb_store(uint32_t addr, T v);

    // M_AXI_DP single accesses (system addresses).
    uint8_t axi_load8(uint32_t addr) { return axi_load<uint8_t>(addr); }
    uint16_t axi_load16(uint32_t addr) { return axi_load<uint16_t>(addr); }
    uint32_t axi_load32(uint32_t addr) { return axi_load<uint32_t>(addr); }
    void axi_store8(uint32_t addr, uint8_t v) { axi_store<uint8_t>(addr, v); }
    void axi_store16(uint32_t addr, uint16_t v) { axi_store<uint16_t>(addr, v); }
    void axi_store32(uint32_t addr, uint32_t v) { axi_store<uint32_t>(addr, v); }
    template <class T>
    T axi_load(uint32_t addr);
    template <class T>
    void axi_store(uint32_t addr, T v);

    // Bulk moves through M_AXI_DP, costed as the loop of single accesses they are: per element
    // of `width` bytes (1, 2 or 4) one AXI access, the LMB access on the other side if any, and
    // a trip of firmware_loop::copy_element (offset update, compare, branch back).
    void axi_read_block(uint32_t addr, void* dst, uint32_t bytes, unsigned width = 4);
    void axi_write_block(uint32_t addr, const void* src, uint32_t bytes, unsigned width = 4);
    void axi_to_lmb(uint32_t axi_addr, uint32_t lmb_addr, uint32_t bytes, unsigned width = 4);
    void lmb_to_axi(uint32_t lmb_addr, uint32_t axi_addr, uint32_t bytes, unsigned width = 4);

    // Polls a 32-bit register until (value & mask) == want; each round one AXI load plus a trip
    // of firmware_loop::poll_round (andi, cmp, branch back). Returns the last value read.
    uint32_t poll32(uint32_t addr, uint32_t mask, uint32_t want);

    // FSL. Blocking put/get stall while the link is full/empty; nput/nget return false (carry
    // set) instead. Cycles are the link's (fsl_link parameters).
    void put(unsigned port, uint32_t data, bool control = false);
    fsl_word get(unsigned port);
    bool nput(unsigned port, uint32_t data, bool control = false);
    bool nget(unsigned port, fsl_word& w);
    // A firmware loop of `n` trips, each `per_trip` (not scaled) and then a put of words[k]:
    // the same times and counts as charge(per_trip) and put(port, words[k]) in turn.
    void put_stream(unsigned port, const uint32_t* words, std::size_t n, const op_mix& per_trip);

    // ---- A firmware loop timed by its caller ------------------------------------------------
    // For a loop that steps a thread-less co-processor itself, word by word
    // (variants/common/fused_loop.hpp), and for put_stream's own loop: the caller keeps the
    // local time and the fraction of a cycle as charge(), put() and get() would move them, then
    // hands over the counts those calls would have made and the end of the loop.
    static constexpr uint64_t milli_per_cycle = 1000;
    // One trip of `mix` in 1/1000 cycle, as charge() spends it.
    uint64_t milli_of(const op_mix& mix) const;
    // A trip's time split once into whole cycles and a fraction: with the fraction kept below a
    // cycle (as spend() keeps it), a trip takes one cycle more when the fractions carry, which
    // is spend()'s division without dividing on every trip.
    struct trip_time {
        uint64_t whole, part;           // cycles, and the fraction in 1/1000
        sc_core::sc_time time, carried; // `whole` cycles, and one more
        // One trip from local time `now` with `fraction` (< milli_per_cycle) not yet on it;
        // `busy` counts the cycles.
        void step(sc_core::sc_time& now, uint64_t& fraction, uint64_t& busy) const {
            fraction += part;
            if (fraction >= milli_per_cycle) {
                fraction -= milli_per_cycle;
                busy += whole + 1;
                now += carried;
            } else {
                busy += whole;
                now += time;
            }
        }
    };
    trip_time trip_time_of(const op_mix& mix) const;
    // The fraction of a cycle charged and not yet on the timeline, in 1/1000 cycle.
    uint64_t fraction_milli() const { return milli_; }
    // What charge(mix, times) counts (instructions, their cycles, hazard stalls), not its time.
    void count_charge(const op_mix& mix, uint64_t times);
    // `n` FSL instructions of class `o` (op::fsl_put or op::fsl_get) that took `milli` in all,
    // `stall` cycles of it beyond their nominal cycles.
    void count_fsl(op o, uint64_t n, uint64_t milli, uint64_t stall);
    // The loop ends at local time `now` with `fraction` (< milli_per_cycle) left over, after
    // `busy` cycles (every cycle it advanced; none waited for an interrupt or event).
    void settle(const sc_core::sc_time& now, uint64_t fraction, uint64_t busy);

    // Sleeps until an interrupt (the irq input high, or a latched raise_interrupt), then pays
    // the interrupt entry. Returns the cycle the PU woke at. The irq input is a level: while
    // the device holds it high every wait returns at once, so the firmware clears the device.
    uint64_t wait_interrupt();
    // Syncs and waits for `e` (a model's completion event).
    void wait_event(const sc_core::sc_event& e);
    // Catches SystemC time up with the local time.
    void sync() { time_.sync(); }

    // Spans: begin returns the start cycle; end closes the innermost open span, records it
    // (and adds it to the trace recorder when tracing is on) and returns it.
    uint64_t begin_span(const std::string& name);
    span_record end_span();
    // Spans closed so far (each is returned by end_span and traced; none is kept, so memory
    // does not grow with the run).
    uint64_t spans_closed() const { return spans_closed_; }

    // Local time of the firmware, and its cycle number on this PU's clock.
    sc_core::sc_time now() const { return time_.now(); }
    uint64_t cycle() const;
    timeline& time() { return time_; }
    const config_values& settings() const { return cfg_; }
    // The loop table this PU charges (its option set's, loop_costs.hpp).
    const std::vector<loop_cost>& loop_table() const { return loops_; }

    // ---- Statistics ------------------------------------------------------------------------
    // Counters (components.csv): instr.<class> and cycles.<class> per instruction class,
    // instructions, lmb_accesses, axi_reads, axi_writes, axi_cycles, axi_stall_cycles,
    // fsl_stall_cycles, hazard_stall_cycles, irq_waits, wait_cycles, cycles (local cycle when
    // the firmware ended). busy_cycles: cycles not waiting for an interrupt/event;
    // stall_cycles: AXI + FSL stalls.
    uint64_t instructions(op o) const { return *instr_[static_cast<std::size_t>(o)]; }
    // Cost of one instruction of class `o` in this configuration, in 1/1000 cycle.
    uint64_t cost_millicycles(op o) const { return cost_[static_cast<std::size_t>(o)]; }

  private:
    void thread();
    void latch_irq();
    // Moves local time by `milli` thousandths of a cycle (whole cycles only reach the timeline).
    void spend(uint64_t milli);
    void advance_to(const sc_core::sc_time& t);
    void access_lmb(tlm::tlm_command cmd, uint32_t addr, void* data, unsigned len);
    void access_axi(tlm::tlm_command cmd, uint32_t addr, void* data, unsigned len);
    fsl_link& fsl_port(std::array<fsl_link*, 16>& ports, unsigned i, const char* kind);
    // Counts an FSL instruction of class `o` that started at `start` and ended now, its
    // cycles beyond `nominal_cycles` a stall.
    void after_fsl(op o, const sc_core::sc_time& start, unsigned nominal_cycles);
    using cost_table = std::array<uint64_t, op_count>; // per instruction, 1/1000 cycle
    void charge(const op_mix& mix, uint64_t times, const cost_table& cost);
    // charge()'s counts (instructions, their cycles, hazard stalls); returns its cost in 1/1000.
    uint64_t count_mix(const op_mix& mix, uint64_t times, const cost_table& cost);
    // The average hazard stalls of `loads` LMB loads and `muls` multiplies, in 1/1000 cycle.
    uint64_t hazard_milli(uint64_t loads, uint64_t muls) const;
    void count(op o, uint64_t n, uint64_t milli);
    void add_hazard(uint64_t milli);
    void waited(const sc_core::sc_time& from);

    config_values cfg_;
    const std::vector<loop_cost>& loops_; // cfg_.option_set's table
    // The hazard stalls in 1/1000 cycle, converted once (charge is on every loop's path).
    uint64_t load_use_milli_ = 0, mul_use_milli_ = 0;
    cost_table cost_{};
    std::array<cost_table, stages> stage_cost_{}; // cost_ scaled by each stage's factor
    lmb_bram lmb_;
    initiator_port lmb_port_;
    initiator_port dp_;
    uint64_t lmb_extra_milli_ = 0; // LMB latency beyond the pipeline's memory stage
    timeline time_;
    uint64_t milli_ = 0; // fraction of a cycle not yet on the timeline
    std::array<fsl_link*, 16> fsl_masters_{};
    std::array<fsl_link*, 16> fsl_slaves_{};
    firmware fw_;
    sc_core::sc_event start_event_, irq_event_, irq_latched_event_, finished_event_;
    bool irq_pending_ = false;
    bool finished_ = false;
    uint64_t spans_closed_ = 0;
    std::vector<span_record> open_spans_;

    std::array<uint64_t*, op_count> instr_{};
    std::array<uint64_t*, op_count> op_cycles_{};
    std::array<uint64_t, op_count> class_milli_{};
    uint64_t hazard_milli_ = 0;
    uint64_t& instructions_;
    uint64_t& lmb_accesses_;
    uint64_t& axi_reads_;
    uint64_t& axi_writes_;
    uint64_t& axi_cycles_;
    uint64_t& axi_stall_;
    uint64_t& fsl_stall_;
    uint64_t& hazard_stall_;
    uint64_t& irq_waits_;
    uint64_t& wait_cycles_;
    uint64_t& end_cycles_;
    cycle_counter cycles_of_; // cycles_in without a division, for the FSL instructions' times
};

// Kernel views (lnt/exec.hpp) over arrays of T in the LMB or behind M_AXI_DP: each element
// access is one load/store instruction through the HAL, costed accordingly.
template <class T>
struct lmb_view {
    microblaze* pu;
    uint32_t base;
    T load(std::size_t i) const { return pu->lmb_load<T>(base + uint32_t(i * sizeof(T))); }
    void store(std::size_t i, T v) const { pu->lmb_store<T>(base + uint32_t(i * sizeof(T)), v); }
};
template <class T>
struct axi_view {
    microblaze* pu;
    uint32_t base;
    T load(std::size_t i) const { return pu->axi_load<T>(base + uint32_t(i * sizeof(T))); }
    void store(std::size_t i, T v) const { pu->axi_store<T>(base + uint32_t(i * sizeof(T)), v); }
};

// ---- Template members ------------------------------------------------------------------------

// MicroBlaze loads and stores move 8, 16 or 32 bits.
template <class T>
inline constexpr bool hal_width = std::is_integral_v<T> &&
                                  (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4);

template <class T>
T microblaze::lmb_load(uint32_t addr) {
    static_assert(hal_width<T>, "MicroBlaze loads and stores are 8, 16 or 32 bits");
    T v{};
    access_lmb(tlm::TLM_READ_COMMAND, addr, &v, sizeof(T));
    return v;
}

template <class T>
void microblaze::lmb_store(uint32_t addr, T v) {
    static_assert(hal_width<T>, "MicroBlaze loads and stores are 8, 16 or 32 bits");
    access_lmb(tlm::TLM_WRITE_COMMAND, addr, &v, sizeof(T));
}

template <class T>
T microblaze::axi_load(uint32_t addr) {
    static_assert(hal_width<T>, "MicroBlaze loads and stores are 8, 16 or 32 bits");
    T v{};
    access_axi(tlm::TLM_READ_COMMAND, addr, &v, sizeof(T));
    return v;
}

template <class T>
void microblaze::axi_store(uint32_t addr, T v) {
    static_assert(hal_width<T>, "MicroBlaze loads and stores are 8, 16 or 32 bits");
    access_axi(tlm::TLM_WRITE_COMMAND, addr, &v, sizeof(T));
}

} // namespace lnt::models
