// Reports of a variant run, computed from what the units logged: stages.csv (one row per unit
// and, where a stage ran on several units, one `all` row spanning them), frames.csv,
// components.csv, and each variant's object in summary.json (its text, summary.md and the
// terminal table, is report/summary's).
#pragma once

#include "report/summary.hpp"
#include "testbench/testbench.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace lnt::testbench {

// Unit rows plus `all` rows, ordered by frame, stage number, unit (`all` last).
std::vector<variants::stage_record> stage_rows(const variant_run& run);

std::string stages_csv(const variant_run& run);
std::string frames_csv(const variant_run& run);
std::string components_csv(const variant_run& run);

// A single run's summary.json `variants` list, an object per run: per stage (its `all` span,
// or its only unit's) mean/min/max cycles and µs; frame latency; processing time; achieved
// and steady-state fps; deadline misses; dropped frames; the outcome against golden (the
// first difference and how many frames differ) and the faults.
nlohmann::json summary_json(const std::vector<variant_run>& runs);
// The side-by-side terminal table and summary.md, whichever form the summary has
// (report/summary.hpp; lnt_report, which whoever calls these links).
inline std::string summary_table(const nlohmann::json& summary) {
    return report::summary_table(summary);
}
inline std::string summary_markdown(const nlohmann::json& summary) {
    return report::summary_markdown(summary);
}

} // namespace lnt::testbench
