// What a sweep leaves: DIR/results.csv (a row a point, in plan order) and DIR/results.jsonl (an
// object a point), with the Pareto marks when --pareto asks. Both hold only what the points'
// summaries say, so a rerun from the cache or another -j writes the same bytes.
#pragma once

#include "sweep/plan.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace lnt::sweep {

struct point_result {
    point where;
    bool ok = false;
    std::string error;      // why it failed
    int exit_code = -1;     // of its run: 0, 3 (an output differs from golden), 4 (detected)
    nlohmann::json summary; // its variant's object in summary.json
    std::string key_hash;   // its cache file's hash
};

// A metric column's value in a point's summary (see plan.cpp's is_metric_column for the
// names); none when the summary has no such field (a stage the variant does not have).
std::optional<double> metric(const nlohmann::json& summary, const std::string& column);

// `pareto`: each point's mark (pareto.hpp), empty without --pareto.
std::string results_csv(const sweep_options& o, const std::vector<point_result>& results,
                        const std::vector<std::optional<bool>>& pareto);
std::string results_jsonl(const std::vector<point_result>& results,
                          const std::vector<std::optional<bool>>& pareto);

} // namespace lnt::sweep
