// Cycle-stepped DSP48E1: a `slice` behind the latency of its pipeline registers, one operation a
// cycle (initiation interval 1). Usable without SystemC: the owner calls `clock()` once a cycle.
#pragma once

#include "config/params.hpp"
#include "models/dsp48e1/dsp48e1.hpp"

#include <cstdint>
#include <deque>
#include <optional>

namespace lnt::models::dsp48e1 {

// Reads the pipeline-register attributes as parameters under `s` (`areg`, `breg`, `creg`,
// `dreg`, `adreg`, `mreg`, `preg`), over `base` for everything else.
attributes registers_from(const config::scope& s, attributes base = {});

class pipeline {
  public:
    struct statistics {
        uint64_t ops = 0;         // operations issued
        uint64_t cycles = 0;      // clock edges
        uint64_t busy_cycles = 0; // edges with an operation issued or in flight
    };

    explicit pipeline(const attributes& attr = {});

    unsigned latency() const { return latency_; }
    // Presents an operation in the current cycle; a second one in the same cycle is an error
    // (II = 1). The arithmetic is done now, in issue order, so P feedback sees the previous
    // operation, as in the hardware when every operation takes the same path. With latency 0
    // the result is combinational and returned at once.
    std::optional<outputs> issue(const inputs& in);
    // The clock edge ending the current cycle: returns the result that reaches P with it.
    std::optional<outputs> clock();
    // Edges until every issued operation has reached P.
    unsigned in_flight() const { return static_cast<unsigned>(flight_.size()); }
    // Cycles from the first issue to the last result for `n` back-to-back operations.
    uint64_t cycles_for(uint64_t n) const { return n == 0 ? 0 : n + latency_ - 1; }

    uint64_t cycle() const { return stats_.cycles; }
    const statistics& stats() const { return stats_; }
    slice& core() { return slice_; }

  private:
    struct entry {
        uint64_t due; // edge after which the result is at P
        outputs out;
    };
    slice slice_;
    unsigned latency_;
    std::deque<entry> flight_;
    bool issued_ = false;
    statistics stats_;
};

} // namespace lnt::models::dsp48e1
