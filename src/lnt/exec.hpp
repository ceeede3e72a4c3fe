// Execution policy for the LNT kernels: one source of arithmetic for every variant.
//
// Each kernel is a template on a context `Ctx` and on memory views. The golden model
// instantiates them with `free_ctx` and `direct_view` (plain arrays, no cost, everything
// inlines away). A variant instantiates the same kernels with a context that costs the work on
// its processing unit, and with views whose loads and stores go through the modelled memories
// (and cost their latency).
//
// A context provides:
//   void loop(loop l, uint64_t trips = 1);   // `trips` iterations of the named loop (loops.hpp)
// A view over T provides:
//   T load(size_t i);  void store(size_t i, T v);
// A loop's cost is what its body computes besides its view accesses: those are the view's.
#pragma once

#include "lnt/loops.hpp"

#include <cstddef>
#include <cstdint>

namespace lnt {

// The golden model's context: costs nothing.
struct free_ctx {
    void loop(lnt::loop, uint64_t = 1) {}
};

// A plain array as a view.
template <class T>
struct direct_view {
    T* data;
    T load(std::size_t i) const { return data[i]; }
    void store(std::size_t i, T v) const { data[i] = v; }
};

} // namespace lnt
