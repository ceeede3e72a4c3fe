// Base of every modelled hardware component: its clock, its parameters and its statistics.
//
// Times inside a component are counted in cycles of its own clock (`<scope>.clock_mhz`) and
// converted to sc_time only at the TLM edges, so a clock change rescales a component
// consistently. Every component registers itself in a global list so the testbench can export
// all statistics by hierarchical name (components.csv).
#pragma once

#include "config/params.hpp"

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <systemc>
#include <utility>
#include <vector>

namespace lnt::models {

// One row of components.csv.
struct stat_row {
    std::string component; // hierarchical SystemC name
    std::string stat;
    uint64_t value = 0;
};

class component : public sc_core::sc_module {
  public:
    // Declares `<params>.clock_mhz`.
    component(const sc_core::sc_module_name& name, const config::scope& params);
    ~component() override;
    component(const component&) = delete;
    component& operator=(const component&) = delete;

    const config::scope& params() const { return params_; }
    double clock_mhz() const { return clock_mhz_; }
    const sc_core::sc_time& clock_period() const { return period_; }
    // Whole cycles in integer time units (no floating-point rounding on the hot path).
    sc_core::sc_time cycles(uint64_t n) const {
        // sc_time::from_value is out of line in the SystemC library; short waits (an FSL put,
        // a co-processor's pipeline) come from a table.
        return n < short_cycles ? short_[n] : sc_core::sc_time::from_value(period_.value() * n);
    }
    // Whole cycles in `t`, rounded up (a partial cycle occupies the clock edge after it).
    uint64_t cycles_in(const sc_core::sc_time& t) const {
        const uint64_t p = period_.value();
        return t.value() == 0 ? 0 : (t.value() + p - 1) / p;
    }

    // The four statistics every component has, and any number of named extra counters.
    void count_transaction(uint64_t bytes = 0) {
        ++transactions_;
        bytes_ += bytes;
    }
    void add_busy_cycles(uint64_t n) { busy_cycles_ += n; }
    void add_stall_cycles(uint64_t n) { stall_cycles_ += n; }
    uint64_t& counter(const std::string& name) { return extra_[name]; }
    // Any statistic by name ("transactions", "bytes", "busy_cycles", "stall_cycles" or an
    // extra counter); throws std::out_of_range naming the component for an unknown one.
    uint64_t stat(const std::string& name) const;
    // Core statistics first, then extra counters in name order.
    std::vector<std::pair<std::string, uint64_t>> statistics() const;

    // Every live component, in construction order.
    static const std::vector<component*>& all();

  private:
    config::scope params_;
    double clock_mhz_;
    sc_core::sc_time period_;
    static constexpr uint64_t short_cycles = 64;
    std::vector<sc_core::sc_time> short_;
    uint64_t transactions_ = 0;
    uint64_t bytes_ = 0;
    uint64_t busy_cycles_ = 0;
    uint64_t stall_cycles_ = 0;
    std::map<std::string, uint64_t> extra_;
};

// All statistics of all live components, sorted by component name (deterministic export).
std::vector<stat_row> all_statistics();
// components.csv: header "component,stat,value" then one line per row.
void write_statistics_csv(std::ostream& out);

} // namespace lnt::models
