// What one trip of each LNT kernel loop (lnt/loops.hpp), and of the HAL's and the firmware's own
// loops, costs on a MicroBlaze: the mix of instruction classes the loop's code executes per trip,
// and, for a kernel loop, per report (each ctx.loop() call: the code of the kernel's call, setup
// and outer loops that a report stands for). One table (loop_costs.cpp), so that every
// instruction mix the model charges can be audited in one place.
//
// Every mix is measured (scripts/microblaze-calibrate.py), for each PU option set it measured
// (option_sets(): the firmware's PU - barrel shifter, multiplier with multiply-high, no divider
// - first): the project's kernels compiled by mb-gcc with the set's flags and run under QEMU on
// calibration frames, per trip and per report the executed instructions by class, fitted over
// the kernels' calls; the HAL's and the firmware's own loops likewise on
// calibration/hal.cpp's calls (models/microblaze/calibration/loop-costs.csv,
// measured-mixes.inc). A PU charges the table of the set its parameters select.
//
// A sequence lists the instructions of one trip by what they do. Accesses through the kernel's
// views are listed but not counted in the mix: the view charges them (an LMB load or store, plus
// whatever the memory's port adds). The mix is derived from the sequence, so the two cannot
// disagree. A taken branch costs 2 cycles when its delay slot is filled, 3 when not (the PU's
// `delay_slot_filled`); a filled slot holds one of the instructions listed, not an extra one. A
// taken branch without a delay slot (QEMU tells them apart by the opcode) is
// `branch_taken_unfilled` and costs 3.
//
// The PU's `scale.S<n>` parameters scale a stage's kernel loops to calibrate them against a
// board; the firmware's loops belong to no stage and are not scaled.
#pragma once

#include "lnt/loops.hpp"
#include "models/microblaze/instructions.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace lnt::models {

// One instruction, or a run of like instructions, of a loop's sequence.
struct insn {
    uint32_t count;
    op cls;
    const char* text;
    bool via_view = false; // an access through a kernel view: the view charges it
};

// Loops of the HAL and of the firmware, outside the kernels.
enum class firmware_loop : uint8_t {
    copy_element,    // a copy loop's element (firmware word copies, the HAL's block moves)
    copy_segment,    // a segment of a strided copy (strip rows, mask blocks)
    clear_block,     // 4 words of a clear (newlib's memset, 16 bytes a trip)
    clear_word,      // a word a clear leaves over after its blocks (memset's word loop)
    lut_store_slot,  // a slot of the LUT stored to local memory (its serialisation)
    lut_load_slot,   // a slot of the LUT loaded from local memory (its deserialisation)
    poll_round,      // a round of poll32
    irq_context,     // an interrupt handler's context save, restore and return
    irq_dispatch,    // one pending source in the handler
    irq_source_scan, // one source that is not pending, visited by the handler's loop
};
inline constexpr std::size_t firmware_loop_count = 10;
// Words of a clear_block trip.
inline constexpr uint32_t clear_block_words = 4;

struct loop_cost {
    const char* name;
    int stage; // 1..10 for a kernel loop; 0 for a firmware loop
    const char* trip;
    std::vector<insn> sequence;
    std::string source; // where the sequence comes from
    std::string note;   // what the compiled code does that the sequence's lines summarise
    op_mix mix;         // the sequence's instructions by class, view accesses excluded
    op_mix per_report;  // charged once per report of the loop (none for a firmware loop)
};

// A PU option set the loops were measured for: mb-gcc's flags for the PU's hardware options.
struct option_set {
    const char* name;        // as loop-costs.csv's options column
    const char* description; // the PU's options
    const char* flags;       // besides the common ones (the entries' source names them)
};
// The measured option sets, the firmware's PU ("firmware") first.
const std::vector<option_set>& option_sets();

// An option set's table: the kernel loops, in the order of lnt::loop, then the firmware loops,
// in theirs. std::invalid_argument for a set not measured, naming the measured ones.
const std::vector<loop_cost>& loop_costs(const std::string& option_set);
// The firmware option set's table.
const std::vector<loop_cost>& loop_costs();
// Entries of the firmware option set's table.
inline const loop_cost& cost_of(lnt::loop l) {
    return loop_costs()[static_cast<std::size_t>(l)];
}
inline const loop_cost& cost_of(firmware_loop l) {
    return loop_costs()[lnt::loop_count + static_cast<std::size_t>(l)];
}

} // namespace lnt::models
