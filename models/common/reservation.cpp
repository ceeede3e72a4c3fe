#include "models/common/reservation.hpp"

#include <algorithm>

namespace lnt::models {

sc_core::sc_time reservation::reserve(const sc_core::sc_time& arrival,
                                      const sc_core::sc_time& occupancy) {
    // No request can arrive before the current SystemC time, so older bookings are history.
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    const auto first_live = std::find_if(booked_.begin(), booked_.end(),
                                         [&](const interval& i) { return i.end > now; });
    booked_.erase(booked_.begin(), first_live);

    sc_core::sc_time start = arrival;
    auto pos = booked_.begin();
    for (; pos != booked_.end(); ++pos) {
        if (pos->end <= start) continue;
        if (start + occupancy <= pos->start) break; // fits in the gap before this booking
        start = pos->end;
    }
    if (occupancy > sc_core::SC_ZERO_TIME) booked_.insert(pos, interval{start, start + occupancy});
    busy_until_ = std::max(busy_until_, start + occupancy);
    ++bookings_;
    if (start > arrival) {
        ++conflicts_;
        total_wait_ += start - arrival;
    }
    return start;
}

} // namespace lnt::models
