#include "sweep/pareto.hpp"

namespace lnt::sweep {

std::vector<bool> non_dominated(const std::vector<std::vector<double>>& costs) {
    auto dominates = [](const std::vector<double>& a, const std::vector<double>& b) {
        bool better = false;
        for (std::size_t k = 0; k < a.size(); ++k) {
            if (a[k] > b[k]) return false;
            better = better || a[k] < b[k];
        }
        return better;
    };
    // Sweeps are hundreds of points: the pairwise test is quick enough and plainly right.
    std::vector<bool> front(costs.size(), true);
    for (std::size_t i = 0; i < costs.size(); ++i)
        for (std::size_t j = 0; j < costs.size() && front[i]; ++j)
            if (j != i && dominates(costs[j], costs[i])) front[i] = false;
    return front;
}

std::vector<std::optional<bool>> pareto_marks(const std::vector<point_result>& results,
                                              const std::vector<objective>& objectives) {
    std::vector<std::optional<bool>> marks(results.size());
    if (objectives.empty()) return {};
    std::vector<std::size_t> compared;
    std::vector<std::vector<double>> costs;
    for (std::size_t i = 0; i < results.size(); ++i) {
        if (!results[i].ok) continue;
        std::vector<double> c;
        for (const objective& o : objectives) {
            const std::optional<double> v = metric(results[i].summary, o.column);
            if (!v) break;
            c.push_back(o.maximise ? -*v : *v);
        }
        if (c.size() != objectives.size()) continue;
        compared.push_back(i);
        costs.push_back(std::move(c));
    }
    const std::vector<bool> front = non_dominated(costs);
    for (std::size_t n = 0; n < compared.size(); ++n) marks[compared[n]] = front[n];
    return marks;
}

} // namespace lnt::sweep
