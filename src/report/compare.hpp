// `lnt-sim compare OLD NEW`: per-stage timing differences between two runs' summary.json.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace lnt::report {

struct comparison {
    std::string notes; // what differs in how the two runs were made (input, frames, parameters)
    std::string table; // one line per variant and stage: old, new, difference, %
    int beyond = 0;    // stages whose mean differs by more than the tolerance
    int missing = 0;   // variants or stages present in one run only
};

// Compares mean cycles per stage and of the frame latency, variant by variant, matched by name.
// Either summary may be a single run's (`variants` a list) or a --variant all run's (an object
// keyed by variant): two `all` runs compare variant by variant, and a variant in one run only
// counts as missing.
comparison compare_summaries(const nlohmann::json& old_run, const nlohmann::json& new_run,
                             double tolerance_percent);

// Reads DIR/summary.json, or the file itself when given one; errors name the path.
nlohmann::json read_summary(const std::string& path);

} // namespace lnt::report
