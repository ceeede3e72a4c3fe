#include "report/compare.hpp"

#include "report/summary.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

namespace lnt::report {
namespace {

const nlohmann::json* find_variant(const nlohmann::json& run, const std::string& name) {
    for (const nlohmann::json* v : summary_variants(run))
        if (v->at("variant") == name) return v;
    return nullptr;
}

// A timing statistic compare reads: an object with a numeric mean_cycles.
void check_stat(const nlohmann::json& stat, const std::string& what) {
    if (!stat.is_object() || !stat.contains("mean_cycles") || !stat["mean_cycles"].is_number())
        throw std::runtime_error(what + " without a numeric mean_cycles");
}

// Everything compare_summaries reads has the type it reads it as, so that a summary edited or
// written by another tool is an error naming the file, not a JSON library exception.
void check_summary(const nlohmann::json& j) {
    // A list (a single run's) or an object keyed by variant (a --variant all run's).
    if (!j.is_object() || !j.contains("variants") ||
        !(j["variants"].is_array() || j["variants"].is_object()))
        throw std::runtime_error("no \"variants\" list or object");
    if (j.contains("run")) {
        const nlohmann::json& run = j["run"];
        if (!run.is_object()) throw std::runtime_error("\"run\" is not an object");
        if (run.contains("input") && !run["input"].is_string())
            throw std::runtime_error("run.input is not a string");
        if (run.contains("frames") && !run["frames"].is_number())
            throw std::runtime_error("run.frames is not a number");
        if (run.contains("parameters")) {
            if (!run["parameters"].is_object())
                throw std::runtime_error("run.parameters is not an object");
            for (const auto& [key, value] : run["parameters"].items())
                if (!value.is_string())
                    throw std::runtime_error("parameter " + key + " is not a string");
        }
    }
    for (const nlohmann::json* v : summary_variants(j)) {
        if (!v->is_object() || !v->contains("variant") || !v->contains("stages") ||
            !v->contains("frame_latency"))
            throw std::runtime_error("a variant without its name, stages or frame latency");
        if (!(*v)["variant"].is_string())
            throw std::runtime_error("a variant whose name is not a string");
        const std::string name = (*v)["variant"];
        if (!(*v)["stages"].is_object())
            throw std::runtime_error("variant " + name + ": \"stages\" is not an object");
        for (const auto& [stage, stat] : (*v)["stages"].items())
            check_stat(stat, "variant " + name + ": stage " + stage);
        check_stat((*v)["frame_latency"], "variant " + name + ": frame_latency");
        if (v->contains("processing_latency"))
            check_stat((*v)["processing_latency"], "variant " + name + ": processing_latency");
    }
}

} // namespace

nlohmann::json read_summary(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const std::string file =
        fs::is_directory(path, ec) ? (fs::path(path) / "summary.json").string() : path;
    std::ifstream in(file);
    if (!in)
        throw std::runtime_error(file +
                                 ": cannot be read (expected a run directory or summary.json)");
    try {
        nlohmann::json j = nlohmann::json::parse(in);
        check_summary(j);
        return j;
    } catch (const std::exception& e) {
        throw std::runtime_error(file + ": not an lnt-sim summary (" + e.what() + ")");
    }
}

comparison compare_summaries(const nlohmann::json& old_run, const nlohmann::json& new_run,
                             double tolerance_percent) {
    comparison c;
    // Context: a difference in input or parameters explains (or invalidates) the numbers.
    const nlohmann::json none = nlohmann::json::object();
    const nlohmann::json& ro = old_run.contains("run") ? old_run["run"] : none;
    const nlohmann::json& rn = new_run.contains("run") ? new_run["run"] : none;
    for (const char* key : {"input", "frames"})
        if (ro.value(key, nlohmann::json()) != rn.value(key, nlohmann::json()))
            c.notes += std::string("note: ") + key +
                       " differs: " + ro.value(key, nlohmann::json()).dump() + " vs " +
                       rn.value(key, nlohmann::json()).dump() + "\n";
    // Parameters: what each run was given, and (summaries since parameter_values) the value
    // in force of every parameter, so a parameter one run did not set still has its value.
    const nlohmann::json po = ro.value("parameters", none), pn = rn.value("parameters", none);
    const nlohmann::json vo = ro.value("parameter_values", none),
                         vn = rn.value("parameter_values", none);
    auto text = [](const nlohmann::json& v) {
        return v.is_string() ? v.get<std::string>() : v.dump();
    };
    // A run's value of `k` as the note says it, and the value alone ("" when not recorded).
    auto value_in = [&](const nlohmann::json& given, const nlohmann::json& values,
                        const std::string& k) -> std::pair<std::string, std::string> {
        if (given.contains(k)) return {text(given[k]), text(given[k])};
        if (values.contains(k)) return {text(values[k]) + " (not set)", text(values[k])};
        return {"its default", ""};
    };
    std::set<std::string> keys;
    for (const auto& [k, v] : po.items()) keys.insert(k);
    for (const auto& [k, v] : pn.items()) keys.insert(k);
    for (const auto& [k, v] : vo.items())
        if (vn.contains(k)) keys.insert(k); // the defaults may differ (a model change)
    for (const std::string& k : keys) {
        const auto [old_note, old_value] = value_in(po, vo, k);
        const auto [new_note, new_value] = value_in(pn, vn, k);
        if (po.contains(k) == pn.contains(k) && old_value == new_value) continue; // the same
        std::string note = "note: parameter " + k + " = " + old_note + " vs " + new_note;
        if (!old_value.empty() && old_value == new_value)
            note += ": the same value";
        else if (!po.contains(k) && !pn.contains(k))
            note += ": the defaults differ";
        c.notes += note + "\n";
    }
    char line[200];
    std::snprintf(line, sizeof line, "%-8s %-14s %16s %16s %14s %9s\n", "variant", "stage",
                  "old cycles", "new cycles", "difference", "%");
    c.table += line;
    auto row = [&](const std::string& variant, const std::string& stage, const nlohmann::json* o,
                   const nlohmann::json* n) {
        if (!o || !n) {
            ++c.missing;
            std::snprintf(line, sizeof line, "%-8s %-14s %s\n", variant.c_str(), stage.c_str(),
                          o ? "only in OLD" : "only in NEW");
            c.table += line;
            return;
        }
        const double a = o->at("mean_cycles").get<double>(), b = n->at("mean_cycles").get<double>();
        const double pct = a != 0 ? 100.0 * (b - a) / a : (b != 0 ? INFINITY : 0.0);
        const bool out = std::fabs(pct) > tolerance_percent;
        c.beyond += out;
        std::snprintf(line, sizeof line, "%-8s %-14s %16.1f %16.1f %+14.1f %+8.3f%s\n",
                      variant.c_str(), stage.c_str(), a, b, b - a, pct,
                      out ? "  <-- beyond tolerance" : "");
        c.table += line;
    };
    for (const nlohmann::json* ovp : summary_variants(old_run)) {
        const nlohmann::json& ov = *ovp;
        const std::string name = ov.at("variant");
        const nlohmann::json* nv = find_variant(new_run, name);
        if (!nv) {
            row(name, "(variant)", &ov, nullptr);
            continue;
        }
        for (int s = 1; s <= 10; ++s) {
            const std::string key = "S" + std::to_string(s);
            const bool in_old = ov.at("stages").contains(key),
                       in_new = nv->at("stages").contains(key);
            if (!in_old && !in_new) continue;
            row(name, key, in_old ? &ov.at("stages").at(key) : nullptr,
                in_new ? &nv->at("stages").at(key) : nullptr);
        }
        row(name, "frame latency", &ov.at("frame_latency"), &nv->at("frame_latency"));
        for (const char* extra : {"processing_latency"})
            row(name, "processing", ov.contains(extra) ? &ov.at(extra) : nullptr,
                nv->contains(extra) ? &nv->at(extra) : nullptr);
    }
    for (const nlohmann::json* nv : summary_variants(new_run))
        if (!find_variant(old_run, nv->at("variant")))
            row(nv->at("variant"), "(variant)", nullptr, nv);
    return c;
}

} // namespace lnt::report
