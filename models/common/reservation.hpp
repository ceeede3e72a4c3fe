// "Busy until" bookkeeping for a shared resource (a crossbar slave port, the DDR controller,
// a BRAM port), so contention delays transactions even when initiators run ahead of SystemC
// time (loosely timed, temporal decoupling).
//
// Bookings are kept as a list of intervals: a request that arrives (in simulated time) before
// an interval booked earlier by a master running further ahead still gets the free gap before
// it, instead of queueing behind it. The result depends only on the order of calls and their
// times, so it is deterministic.
#pragma once

#include <cstdint>
#include <systemc>
#include <vector>

namespace lnt::models {

class reservation {
  public:
    // Books the resource for `occupancy` at the earliest start >= `arrival` where it is free
    // and returns that start. `arrival` is absolute (sc_time_stamp() + annotated delay).
    sc_core::sc_time reserve(const sc_core::sc_time& arrival, const sc_core::sc_time& occupancy);
    // End of the latest booking (SC_ZERO_TIME when never used).
    const sc_core::sc_time& busy_until() const { return busy_until_; }

    uint64_t bookings() const { return bookings_; }
    // Bookings that could not start at their arrival, and the total time they waited.
    uint64_t conflicts() const { return conflicts_; }
    const sc_core::sc_time& total_wait() const { return total_wait_; }

  private:
    struct interval {
        sc_core::sc_time start, end;
    };
    std::vector<interval> booked_; // sorted by start, disjoint
    sc_core::sc_time busy_until_;
    uint64_t bookings_ = 0;
    uint64_t conflicts_ = 0;
    sc_core::sc_time total_wait_;
};

} // namespace lnt::models
