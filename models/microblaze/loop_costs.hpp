// What one trip of each LNT kernel loop (lnt/loops.hpp), and of the HAL's and the firmware's own
// loops, costs on a MicroBlaze: the instruction sequence mb-gcc -O2 is assumed to emit for it,
// and the mix of instruction classes that sequence executes. One table (loop_costs.cpp), so
// that every instruction mix the model charges can be audited in one place.
//
// A sequence lists every instruction of one trip, grouped by what it does. Accesses through the
// kernel's views are listed for reading but not counted in the mix: the view charges them (an
// LMB load or store, plus whatever the memory's port adds). The mix is derived from the
// sequence, so the two cannot disagree. A taken branch (`bltid`) costs 2 cycles when its delay
// slot is filled, 3 when not (the PU's `delay_slot_filled`); a filled slot holds one of the
// instructions listed, not an extra one. A branch with no instruction independent of it to put
// in its slot (a search loop's, a poll's) is `branch_taken_unfilled` and costs 3.
//
// Every entry is an estimate: written from the kernel's C++ as mb-gcc -O2 would compile it for a
// MicroBlaze with barrel shifter and hardware multiplier, not read from compiled code. The PU's
// `scale.S<n>` parameters scale a stage's kernel loops to calibrate them against a board; the
// firmware's loops belong to no stage and are not scaled.
#pragma once

#include "lnt/loops.hpp"
#include "models/microblaze/instructions.hpp"

#include <cstdint>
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
    copy_element, // a copy loop's element (firmware word copies, the HAL's block moves)
    copy_segment, // a segment of a strided copy (strip rows, mask blocks)
    lut_word,     // a word of the LUT's serialisation or deserialisation
    poll_round,   // a round of poll32
    irq_context,  // an interrupt handler's context save, restore and return
    irq_dispatch, // one pending source in the handler
};
inline constexpr std::size_t firmware_loop_count = 6;

struct loop_cost {
    const char* name;
    int stage; // 1..10 for a kernel loop; 0 for a firmware loop
    const char* trip;
    std::vector<insn> sequence;
    const char* source; // where the sequence comes from
    const char* note;   // what the sequence leaves out, and why; "" when nothing
    op_mix mix;         // the sequence's instructions by class, view accesses excluded
};

// The kernel loops, in the order of lnt::loop, then the firmware loops, in theirs.
const std::vector<loop_cost>& loop_costs();
inline const loop_cost& cost_of(lnt::loop l) {
    return loop_costs()[static_cast<std::size_t>(l)];
}
inline const loop_cost& cost_of(firmware_loop l) {
    return loop_costs()[lnt::loop_count + static_cast<std::size_t>(l)];
}

} // namespace lnt::models
