// Faults the testbench plants in a model to study how errors propagate (lnt-sim run --inject).
// A model that accepts faults calls the report when one strikes, so a run can tell a fault
// that fired from one whose trigger never came.
#pragma once

#include <functional>
#include <string>
#include <systemc>

namespace lnt::models {

using fault_report = std::function<void(const std::string& what, const sc_core::sc_time& at)>;

} // namespace lnt::models
