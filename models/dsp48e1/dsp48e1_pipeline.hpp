// Operations onto a cycle-stepped DSP48E1 `slice`, one a cycle (initiation interval 1). Each
// input of an operation goes to the slice's ports in the cycle that makes all of them meet at
// P on the same edge, `latency()` edges after the issue: with the defaults C and OPMODE one
// cycle after A and B, since they pass one register fewer. CEP is on only for the edges that
// load a result, so an idle cycle leaves P (and the feedback it gives) alone. Usable without
// SystemC: the owner calls `clock()` once a cycle.
#pragma once

#include "config/params.hpp"
#include "models/dsp48e1/dsp48e1.hpp"

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace lnt::models::dsp48e1 {

// Reads the register attributes as parameters under `s` (`areg`, `breg`, `acascreg`,
// `bcascreg`, `creg`, `dreg`, `adreg`, `mreg`, `preg`, `inmodereg`, `opmodereg`, `alumodereg`,
// `carryinreg`, `carryinselreg`), over `base` for everything else.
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
    // Presents an operation in the current cycle. Throws std::logic_error, and issues nothing,
    // for a second one in the same cycle (II = 1) or when two operations need one port in the
    // same cycle with different values (a multiply right after an A:B operation, whose path
    // skips MREG). Idle cycles are clock edges too: AUTORESET_PATDET acts on them. With latency 0
    // the result is combinational and returned at once.
    std::optional<outputs> issue(const inputs& op);
    // The clock edge ending the current cycle: returns the result of the operation that is at
    // P in the cycle it starts. Throws `illegal` as slice::clock() does.
    std::optional<outputs> clock();
    // Operations issued whose result has not been returned yet.
    unsigned in_flight() const { return static_cast<unsigned>(due_.size()); }
    // Cycles from the first issue to the last result for `n` back-to-back operations.
    uint64_t cycles_for(uint64_t n) const { return n == 0 ? 0 : n + latency_ - 1; }

    uint64_t cycle() const { return stats_.cycles; }
    const statistics& stats() const { return stats_; }
    // The slice, whose ports the pipeline drives (a cascade partner reads its outputs).
    const slice& core() const { return slice_; }

  private:
    // INMODE is two fields: with the D port and ADREG its bit 4 acts one stage after [3:0].
    enum class field : uint8_t {
        a,
        b,
        c,
        d,
        pcin,
        acin,
        bcin,
        opmode,
        alumode,
        inmode_pre,
        inmode_b,
        carryinsel,
        carryin,
        carrycascin,
        multsignin
    };
    struct write {
        field f;
        uint64_t value;
        unsigned offset; // cycles after the issue
    };
    static const char* name(field f);
    void apply(const write& w);

    slice slice_;
    unsigned latency_;
    std::vector<std::vector<write>> pending_; // port writes by cycle, modulo latency + 1
    std::deque<uint64_t> due_;                // cycle each operation in flight is at P
    bool issued_ = false;
    statistics stats_;
};

} // namespace lnt::models::dsp48e1
