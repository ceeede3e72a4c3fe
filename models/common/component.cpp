#include "models/common/component.hpp"

#include <algorithm>
#include <stdexcept>

namespace lnt::models {
namespace {
std::vector<component*>& registry_list() {
    static std::vector<component*> list;
    return list;
}
} // namespace

component::component(const sc_core::sc_module_name& name, const config::scope& params)
    : sc_core::sc_module(name), params_(params),
      clock_mhz_(params.get_real("clock_mhz", 100.0, 1.0, 1000.0,
                                 "component clock in MHz (timing-facts: target, everything at "
                                 "100 MHz)")),
      period_(1000.0 / clock_mhz_, sc_core::SC_NS) {
    for (uint64_t n = 0; n < short_cycles; ++n)
        short_.push_back(sc_core::sc_time::from_value(period_.value() * n));
    registry_list().push_back(this);
}

component::~component() {
    auto& list = registry_list();
    list.erase(std::remove(list.begin(), list.end(), this), list.end());
}

uint64_t component::stat(const std::string& name) const {
    if (name == "transactions") return transactions_;
    if (name == "bytes") return bytes_;
    if (name == "busy_cycles") return busy_cycles_;
    if (name == "stall_cycles") return stall_cycles_;
    const auto it = extra_.find(name);
    if (it == extra_.end())
        throw std::out_of_range(std::string(this->name()) + ": no statistic '" + name + "'");
    return it->second;
}

std::vector<std::pair<std::string, uint64_t>> component::statistics() const {
    std::vector<std::pair<std::string, uint64_t>> rows = {{"transactions", transactions_},
                                                          {"bytes", bytes_},
                                                          {"busy_cycles", busy_cycles_},
                                                          {"stall_cycles", stall_cycles_}};
    for (const auto& [k, v] : extra_) rows.emplace_back(k, v);
    return rows;
}

const std::vector<component*>& component::all() {
    return registry_list();
}

std::vector<stat_row> all_statistics() {
    std::vector<const component*> sorted(component::all().begin(), component::all().end());
    std::sort(sorted.begin(), sorted.end(), [](const component* a, const component* b) {
        return std::string(a->name()) < std::string(b->name());
    });
    std::vector<stat_row> rows;
    for (const component* c : sorted)
        for (const auto& [k, v] : c->statistics()) rows.push_back({c->name(), k, v});
    return rows;
}

void write_statistics_csv(std::ostream& out) {
    out << "component,stat,value\n";
    for (const auto& r : all_statistics())
        out << r.component << ',' << r.stat << ',' << r.value << '\n';
}

} // namespace lnt::models
