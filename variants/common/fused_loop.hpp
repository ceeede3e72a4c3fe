// A firmware loop that steps a thread-less co-processor itself, word by word (PU0's S1 rows
// with their RGBfil, V2's S9 and S10 rows with HD and S): the PU's puts hand each word straight to
// the co-processor's FSM (fsl_link::direct_put, the co-processor's take_direct), and its gets take
// the results from the link. What the HAL calls the loop stands for do is written out here in
// their order, with the PU's local time, its fraction of a cycle and its counts in locals:
// pu_ctx::flush before each FSL access (the view stores counted since), put_stream's trips and
// puts (microblaze::put_stream, fsl_link::put_burst), get() (fsl_link::get,
// microblaze::after_fsl) and charge() (microblaze::spend). settle() hands the counts and the
// time to the PU; the link and the co-processor keep their own as they go. The same times,
// data and counts as the HAL calls (tests pu0_rgbfil.*, every_variant fused_variant.*).
#pragma once

#include "config/params.hpp"
#include "models/fsl/fsl_link.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/pu_context.hpp"

#include <cstdint>
#include <initializer_list>

namespace lnt::variants {

// `sim.fused_loops`: whether the PUs step their co-processors' row loops fused (fused_loop) or
// through the HAL calls; the results are the same, the fused loops cheaper to simulate.
inline bool fused_loops(config::registry& reg) {
    return config::scope(reg, "sim")
        .get_bool(
            "fused_loops", true,
            "PUs step their co-processors' row loops (V2's and V3's S1 with RGBfil, V2's S9 and "
            "S10 "
            "with HD and S) in one loop with the PU's time in locals instead of through "
            "put_stream/get/charge: the same cycles, statistics and results (tested), faster to "
            "simulate; false for comparing; V1 has no co-processors");
}

class fused_loop {
  public:
    // Starts at the PU's local time, putting into `to` and getting from `from` (the
    // co-processor's links); nothing may be pending in `ctx` (it was just flushed by an FSL
    // access or is flushed here).
    fused_loop(pu_ctx& ctx, models::fsl_link& to, models::fsl_link& from)
        : ctx_(ctx), pu_(ctx.pu()), to_(to), from_(from), put_cycles_(to.put_cycles()),
          get_cycles_(from.get_cycles()),
          // put_stream's puts take the PU's cycles, get() the link's.
          put_time_(pu_.cycles(put_cycles_)), latency_(to.cycles(to.latency_cycles())),
          get_time_(from.cycles(get_cycles_)) {
        ctx.flush();
        now_ = pu_.now();
        fraction_ = pu_.fraction_milli();
    }
    fused_loop(const fused_loop&) = delete;
    fused_loop& operator=(const fused_loop&) = delete;

    // A mix the loop charges again and again: its time split once (as put_stream splits its
    // trip), its trips counted.
    struct trip {
        const op_mix& mix;
        models::microblaze::trip_time time;
        uint64_t count = 0;
    };
    trip costed(const op_mix& mix) const { return {mix, pu_.trip_time_of(mix)}; }
    // spend() of the trip's cost, without its division.
    void charge(trip& t) {
        t.time.step(now_, fraction_, busy_);
        ++t.count;
    }

    // `n` stores through `view`, counted as the view's store() would count them; charged, as
    // pu_ctx's, before the next put or get.
    template <class T>
    void stored(const local_view<T>& view, uint64_t n) {
        stores_ += n;
        store_port_ += n * view.extra;
    }

    // A put after the trip `body` (put_stream's word): returns when the word is readable, for
    // the co-processor's take_direct.
    sc_core::sc_time put(trip& body) {
        flush();
        charge(body);
        const sc_core::sc_time start = to_.direct_put(now_);
        if (start != now_) {
            const uint64_t waited = pu_.cycles_in(start - now_);
            put_stall_ += waited;
            put_milli_ += waited * milli;
            busy_ += waited;
        }
        put_milli_ += put_cycles_ * milli;
        busy_ += put_cycles_;
        now_ = start + put_time_;
        ++puts_;
        return start + latency_;
    }

    // A blocking get of a word the co-processor has sent (in simulation order it is there).
    models::fsl_word get() {
        flush();
        const sc_core::sc_time asked = now_;
        sc_core::sc_time taken;
        const models::fsl_word w = from_.take(now_, taken);
        now_ = taken + get_time_;
        const uint64_t took = pu_.cycles_in(now_ - asked);
        ++gets_;
        get_milli_ += took * milli;
        get_stall_ += took > get_cycles_ ? took - get_cycles_ : 0;
        busy_ += took;
        return w;
    }

    // The loop ends: the PU gets the counts of `trips`, of the stores charged and of the FSL
    // instructions, and the local time; the stores not yet charged go back to ctx, to be
    // charged at its next flush.
    void settle(std::initializer_list<const trip*> trips) {
        for (const trip* t : trips) pu_.count_charge(t->mix, t->count);
        pu_.count_charge(one_store, charged_stores_);
        pu_.count_fsl(op::fsl_put, puts_, put_milli_, put_stall_);
        pu_.count_fsl(op::fsl_get, gets_, get_milli_, get_stall_);
        pu_.settle(now_, fraction_, busy_);
        ctx_.count({0, stores_, store_port_});
    }

  private:
    static constexpr uint64_t milli = models::microblaze::milli_per_cycle;
    static constexpr op_mix one_store{0, 0, 1, 0, 0, 0, 0, 0}; // pu_ctx::flush's stores

    void spend(uint64_t m) {
        fraction_ += m;
        const uint64_t whole = fraction_ / milli;
        fraction_ %= milli;
        if (whole) {
            busy_ += whole;
            now_ += pu_.cycles(whole);
        }
    }
    // pu_ctx::flush: the stores, then their port cycles.
    void flush() {
        if (!stores_) return;
        spend(stores_ * pu_.cost_millicycles(op::store));
        if (store_port_) spend(store_port_ * milli);
        charged_stores_ += stores_;
        stores_ = store_port_ = 0;
    }

    pu_ctx& ctx_;
    models::microblaze& pu_;
    models::fsl_link &to_, &from_;
    const uint64_t put_cycles_, get_cycles_;
    const sc_core::sc_time put_time_, latency_, get_time_;
    sc_core::sc_time now_;
    uint64_t fraction_ = 0, busy_ = 0;
    uint64_t stores_ = 0, store_port_ = 0, charged_stores_ = 0;
    uint64_t puts_ = 0, put_milli_ = 0, put_stall_ = 0;
    uint64_t gets_ = 0, get_milli_ = 0, get_stall_ = 0;
};

} // namespace lnt::variants
