#include "sweep/results.hpp"

#include <algorithm>
#include <cctype>
#include <set>

namespace lnt::sweep {
namespace {

const char* const stats[] = {"mean_cycles", "min_cycles", "max_cycles",
                             "mean_us",     "min_us",     "max_us"};

// S2 before S10: a stage's number sorts as a number.
bool stage_before(const std::string& a, const std::string& b) {
    auto split = [](const std::string& s) {
        std::size_t d = s.size();
        while (d > 0 && std::isdigit(static_cast<unsigned char>(s[d - 1]))) --d;
        const std::string digits = s.substr(d);
        return std::make_pair(s.substr(0, d), digits.empty() ? -1L : std::stol(digits));
    };
    return split(a) < split(b);
}

// A CSV field: quoted when it holds a separator, a quote or a line break (RFC 4180).
std::string field(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// A summary's value as its JSON text, so that results.csv shows exactly what summary.json
// holds; empty when absent.
std::string cell(const nlohmann::json* v) {
    if (!v || v->is_null()) return "";
    return v->is_string() ? v->get<std::string>() : v->dump();
}

const nlohmann::json* at_path(const nlohmann::json& j, const std::string& a,
                              const std::string& b = "", const std::string& c = "") {
    const nlohmann::json* p = &j;
    for (const std::string* k : {&a, &b, &c}) {
        if (k->empty()) break;
        if (!p->is_object() || !p->contains(*k)) return nullptr;
        p = &(*p)[*k];
    }
    return p;
}

// The column's field in a variant's summary object.
const nlohmann::json* column_value(const nlohmann::json& summary, const std::string& column,
                                   nlohmann::json& scratch) {
    if (column == "dropped_frames") {
        const nlohmann::json* d = at_path(summary, "dropped_frames");
        if (!d || !d->is_array()) return nullptr;
        scratch = d->size();
        return &scratch;
    }
    const std::size_t dot = column.find('.');
    if (dot == std::string::npos) return at_path(summary, column);
    const std::string group = column.substr(0, dot), stat = column.substr(dot + 1);
    if (group == "processing_latency" || group == "frame_latency")
        return at_path(summary, group, stat);
    return at_path(summary, "stages", group, stat);
}

} // namespace

std::optional<double> metric(const nlohmann::json& summary, const std::string& column) {
    nlohmann::json scratch;
    const nlohmann::json* v = column_value(summary, column, scratch);
    if (!v || !v->is_number()) return std::nullopt;
    return v->get<double>();
}

std::string results_csv(const sweep_options& o, const std::vector<point_result>& results,
                        const std::vector<std::optional<bool>>& pareto) {
    std::vector<std::string> metrics = {"achieved_fps", "steady_state_fps", "deadline_misses",
                                        "dropped_frames"};
    for (const char* group : {"processing_latency", "frame_latency"})
        for (const char* s : stats) metrics.push_back(std::string(group) + "." + s);
    // Every stage any point reports (variants differ), in stage order.
    std::set<std::string, decltype(&stage_before)> stages(&stage_before);
    for (const point_result& r : results)
        if (const nlohmann::json* s = at_path(r.summary, "stages"); s && s->is_object())
            for (const auto& [name, v] : s->items()) stages.insert(name);
    for (const std::string& st : stages)
        for (const char* s : stats) metrics.push_back(st + "." + s);

    const std::vector<std::string> keys = swept_keys(o);
    std::string csv = "variant";
    for (const std::string& k : keys) csv += "," + field(k);
    // A campaign's point: its upset (none for a variant's reference run), whether it fired and
    // the mask pixels it got wrong.
    if (o.campaign) csv += ",inject";
    csv += ",status,exit_code,outcome";
    if (o.campaign) csv += ",fault_fired,wrong_mask_pixels";
    for (const std::string& m : metrics) csv += "," + m;
    if (!pareto.empty()) csv += ",pareto";
    csv += ",error\n";
    for (std::size_t i = 0; i < results.size(); ++i) {
        const point_result& r = results[i];
        std::string row = field(r.where.variant);
        for (const std::string& k : keys) row += "," + field(swept_value(r.where, k));
        if (o.campaign) row += "," + field(r.where.inject);
        row += std::string(",") + (r.ok ? "ok" : "failed");
        row += "," + (r.ok ? std::to_string(r.exit_code) : std::string());
        row += "," + field(r.ok ? cell(at_path(r.summary, "outcome")) : std::string());
        if (o.campaign) {
            const nlohmann::json* faults = at_path(r.summary, "faults");
            const bool one = r.ok && !r.where.inject.empty() && faults && faults->is_array() &&
                             faults->size() == 1;
            row += "," + (one ? cell(at_path((*faults)[0], "fired")) : std::string());
            row += "," + (r.ok ? cell(at_path(r.summary, "wrong_mask_pixels")) : std::string());
        }
        nlohmann::json scratch;
        for (const std::string& m : metrics)
            row += "," + field(r.ok ? cell(column_value(r.summary, m, scratch)) : std::string());
        if (!pareto.empty()) row += std::string(",") + (!pareto[i] ? "" : *pareto[i] ? "1" : "0");
        csv += row + "," + field(r.error) + "\n";
    }
    return csv;
}

std::string results_jsonl(const std::vector<point_result>& results,
                          const std::vector<std::optional<bool>>& pareto) {
    std::string out;
    for (std::size_t i = 0; i < results.size(); ++i) {
        const point_result& r = results[i];
        nlohmann::json sets = nlohmann::json::object();
        for (const auto& [k, v] : r.where.sets) sets[k] = v;
        nlohmann::json j = {{"point", i},
                            {"variant", r.where.variant},
                            {"set", sets},
                            {"status", r.ok ? "ok" : "failed"},
                            {"key", r.key_hash}};
        if (!r.where.input.empty()) j["input"] = r.where.input;
        if (!r.where.inject.empty()) j["inject"] = r.where.inject;
        if (r.ok) {
            j["exit_code"] = r.exit_code;
            j["summary"] = r.summary;
        } else
            j["error"] = r.error;
        if (!pareto.empty())
            j["pareto"] = pareto[i] ? nlohmann::json(*pareto[i]) : nlohmann::json();
        out += j.dump() + "\n";
    }
    return out;
}

} // namespace lnt::sweep
