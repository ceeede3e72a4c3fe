// Reports of a variant run, computed from what the units logged: stages.csv (one row per unit
// and, where a stage ran on several units, one `all` row spanning them), frames.csv,
// components.csv, and the cross-variant summary (summary.md, summary.json, terminal table).
#pragma once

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

// Per stage (its `all` span, or its only unit's): mean/min/max cycles and µs; frame latency;
// achieved fps; deadline misses.
nlohmann::json summary_json(const std::vector<variant_run>& runs);
// The side-by-side table: a row per stage, mean µs per variant (min-max in brackets).
std::string summary_table(const nlohmann::json& summary);
std::string summary_markdown(const nlohmann::json& summary);

} // namespace lnt::testbench
