// MicroBlaze instruction classes (timing-facts.md "MicroBlaze") and instruction mixes: what the
// PU's cost model charges, and what the loop table (loop_costs.hpp) and firmware count in.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace lnt::models {

// Loads and stores in a mix are to LMB-resident locals (stack, scalars the compiler spilled);
// accesses through a kernel view are charged by the view, so a mix does not repeat them.
enum class op : uint8_t {
    alu,          // add, sub, logic, compare, move, immediate
    load,         // LMB load
    store,        // LMB store
    mul,          // 32-bit multiply (mul, mulh)
    bshift,       // barrel shift by an immediate or register amount
    div,          // integer divide
    branch_taken, // taken branch or jump whose delay slot the code can fill (delay_slot_filled)
    branch_taken_unfilled, // taken branch with nothing independent of it for the delay slot
    branch_not_taken,      // conditional branch falling through
    fsl_put,
    fsl_get,
};
inline constexpr std::size_t op_count = 11;

constexpr const char* op_name(op o) {
    constexpr const char* names[op_count] = {"alu",
                                             "load",
                                             "store",
                                             "mul",
                                             "bshift",
                                             "div",
                                             "branch_taken",
                                             "branch_taken_unfilled",
                                             "branch_not_taken",
                                             "fsl_put",
                                             "fsl_get"};
    return names[static_cast<std::size_t>(o)];
}

// Instruction counts of one iteration of a loop (or one call of a routine): what the
// MicroBlaze code a compiler emits for it would execute.
struct op_mix {
    std::array<uint32_t, op_count> n{};

    constexpr op_mix() = default;
    constexpr op_mix(uint32_t alu, uint32_t load, uint32_t store, uint32_t mul, uint32_t bshift,
                     uint32_t div, uint32_t br_taken, uint32_t br_not_taken)
        : n{alu, load, store, mul, bshift, div, br_taken, 0, br_not_taken, 0, 0} {}
    constexpr uint32_t operator[](op o) const { return n[static_cast<std::size_t>(o)]; }
    constexpr uint32_t instructions() const {
        uint32_t s = 0;
        for (uint32_t v : n) s += v;
        return s;
    }
};

} // namespace lnt::models
