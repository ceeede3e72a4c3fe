// --pareto OBJ1,OBJ2: which points of a sweep are non-dominated.
#pragma once

#include "sweep/results.hpp"

#include <optional>
#include <vector>

namespace lnt::sweep {

// Which points are non-dominated: no other point is at least as good in every objective and
// better in one (equal points are both non-dominated). `costs[i]` is point i's objectives,
// each to be minimised.
std::vector<bool> non_dominated(const std::vector<std::vector<double>>& costs);

// The Pareto mark of each result among the points that ran and report every objective; none
// for the others (failed, or an objective their variant does not have, such as a stage).
std::vector<std::optional<bool>> pareto_marks(const std::vector<point_result>& results,
                                              const std::vector<objective>& objectives);

} // namespace lnt::sweep
