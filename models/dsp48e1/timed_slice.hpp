// A DSP48E1 slice as a scheduled resource of a datapath (a V2 co-processor, a V3 processing
// element): one operation issued a cycle (initiation interval 1), its result usable `latency`
// cycles after issue, the slice's pipeline registers. The arithmetic is the bit-accurate
// model's (`slice::eval`, every input meeting at P as the pipeline's alignment gives).
#pragma once

#include "config/params.hpp"
#include "models/dsp48e1/dsp48e1.hpp"

#include <cstdint>
#include <string>

namespace lnt::models::dsp48e1 {

// The pipeline registers a datapath's slices share: `<dsp>.areg` (AREG and BREG), `.creg`,
// `.mreg` (only where a slice multiplies), `.preg` and `.ctrlreg` (OPMODEREG, ALUMODEREG,
// INMODEREG, CARRYINSELREG, CARRYINREG), each 0 or 1 (default 1). The FSM presents an
// operation's controls with its operands, so a slice's latency is its longest path to P,
// controls included (attributes::latency): removing AREG alone leaves it as long as OPMODE's
// path, and shortens nothing until `ctrlreg` = 0 too.
struct pipeline_registers {
    explicit pipeline_registers(const config::scope& dsp);
    // `a` with these registers, validated (throws `illegal` naming the attribute).
    attributes apply(attributes a) const;
    // For slices that accumulate in P (OPMODE Z = P): throws config::error naming `.preg`
    // when it is 0; `slices` says which (e.g. "the S co-processor's L and H slices").
    void require_preg(const std::string& slices) const;
    unsigned areg = 1, creg = 1, mreg = 1, preg = 1, ctrlreg = 1;

  private:
    std::string preg_key_;
};

class timed_slice {
  public:
    // `ops`: the owner's counter of operations issued on this slice (components.csv).
    timed_slice(const attributes& a, uint64_t& ops) : core_(a), latency_(a.latency()), ops_(&ops) {}

    // One operation at the first cycle >= `at` the slice is free; `ready` receives the cycle
    // its result is usable.
    outputs issue(const inputs& op, uint64_t at, uint64_t& ready) {
        book(at, 1, ready);
        return core_.eval(op);
    }
    // `n` operations of one configuration (slice::eval_each), issued back to back from the
    // first cycle >= `at` the slice is free, as `n` issue() calls with that `at` would be;
    // `ready` receives the cycle the last one's result is usable.
    outputs issue_each(const inputs& op, const slice::ab_ports* ports, std::size_t n, uint64_t at,
                       uint64_t& ready) {
        book(at, n, ready);
        return core_.eval_each(op, ports, n);
    }
    // A chain (slice::plan_chain, slice::eval_chain): `head` then n - 1 operations of `op`,
    // issued back to back as issue() and issue_each() with that `at` would be.
    outputs issue_chain(const slice::chain& c, const inputs& head, const inputs& op,
                        const slice::ab_ports* ports, std::size_t n, uint64_t at, uint64_t& ready) {
        book(at, n, ready);
        return core_.eval_chain(c, head, op, ports, n);
    }
    slice::chain plan_chain(const inputs& head, const inputs& op) {
        return core_.plan_chain(head, op);
    }
    // The issue cycle `issue` would take, without issuing.
    uint64_t next_issue(uint64_t at) const { return at > free_ ? at : free_; }
    // Operations the hardware issues that the simulator did not evaluate (a remembered
    // result): counted, not computed; the caller keeps their schedule.
    void count(uint64_t n) { *ops_ += n; }
    // Marks the slice busy through cycle `last` (operations the caller scheduled itself).
    void occupy_until(uint64_t last) {
        if (last + 1 > free_) free_ = last + 1;
    }

    unsigned latency() const { return latency_; }
    uint64_t ops() const { return *ops_; }
    uint64_t free_cycle() const { return free_; }
    // P as the last operation left it (the `preg` input of a datapath's multiplexers).
    uint64_t p() const { return core_.p_reg().p; }
    const slice& core() const { return core_; }

  private:
    // `n` operations back to back from the first cycle >= `at` the slice is free: counted, the
    // slice busy through the last, `ready` the cycle the last one's result is usable.
    void book(uint64_t at, std::size_t n, uint64_t& ready) {
        const uint64_t start = next_issue(at);
        free_ = start + n;
        *ops_ += n;
        ready = start + n - 1 + latency_;
    }

    slice core_;
    unsigned latency_;
    uint64_t free_ = 0;
    uint64_t* ops_;
};

} // namespace lnt::models::dsp48e1
