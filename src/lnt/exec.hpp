// Execution policy for the LNT kernels: one source of arithmetic for every variant.
//
// Each kernel is a template on a context `Ctx` and on memory views. The golden model
// instantiates them with `free_ctx` and `direct_view` (plain arrays, no cost, everything
// inlines away). A processor's firmware instantiates the same kernels with a context that
// charges the instruction mix of each loop iteration to its pipeline model, and with views
// whose loads and stores go through the modelled memories (and cost their latency).
//
// A context provides:
//   void charge(const op_mix& mix, uint64_t times = 1);   // instructions executed
// A view over T provides:
//   T load(size_t i);  void store(size_t i, T v);
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace lnt {

// MicroBlaze instruction classes (timing-facts.md, "MicroBlaze"). Loads and stores listed in
// a mix are to LMB-resident locals (stack, scalars the compiler spilled); accesses through a
// view are charged by the view, so they are not repeated here.
enum class op : uint8_t {
    alu,              // add, sub, logic, compare, move, immediate
    load,             // LMB load
    store,            // LMB store
    mul,              // 32-bit multiply (mul, mulh)
    bshift,           // barrel shift by an immediate or register amount
    div,              // integer divide
    branch_taken,     // taken branch or jump (no delay slot used)
    branch_not_taken, // conditional branch falling through
    fsl_put,
    fsl_get,
};
inline constexpr std::size_t op_count = 10;

// Instruction counts of one iteration of a loop (or one call of a routine): what the
// MicroBlaze code a compiler emits for it would execute.
struct op_mix {
    std::array<uint32_t, op_count> n{};

    constexpr op_mix() = default;
    constexpr op_mix(uint32_t alu, uint32_t load, uint32_t store, uint32_t mul, uint32_t bshift,
                     uint32_t div, uint32_t br_taken, uint32_t br_not_taken)
        : n{alu, load, store, mul, bshift, div, br_taken, br_not_taken, 0, 0} {}
    constexpr uint32_t operator[](op o) const { return n[static_cast<std::size_t>(o)]; }
    constexpr op_mix operator+(const op_mix& o) const {
        op_mix r;
        for (std::size_t i = 0; i < op_count; ++i) r.n[i] = n[i] + o.n[i];
        return r;
    }
    constexpr uint32_t instructions() const {
        uint32_t s = 0;
        for (uint32_t v : n) s += v;
        return s;
    }
};

// The golden model's context: costs nothing.
struct free_ctx {
    void charge(const op_mix&, uint64_t = 1) {}
};

// A plain array as a view.
template <class T>
struct direct_view {
    T* data;
    T load(std::size_t i) const { return data[i]; }
    void store(std::size_t i, T v) const { data[i] = v; }
};

} // namespace lnt
