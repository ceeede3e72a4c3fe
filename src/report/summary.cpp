#include "report/summary.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

namespace lnt::report {
namespace {

using nlohmann::json;

// "1 frame", "2 frames".
std::string frames_text(long n) {
    return std::to_string(n) + (n == 1 ? " frame" : " frames");
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

double number(const json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

// "mean (min<dash>max)" of a statistics object, in µs or in cycles.
std::string us_cell(const json& s, const char* dash) {
    return fmt("%.1f", number(s, "mean_us")) + " (" + fmt("%.1f", number(s, "min_us")) + dash +
           fmt("%.1f", number(s, "max_us")) + ")";
}
std::string cycles_cell(const json& s, const char* dash) {
    return fmt("%.1f", number(s, "mean_cycles")) + " (" + fmt("%.0f", number(s, "min_cycles")) +
           dash + fmt("%.0f", number(s, "max_cycles")) + ")";
}

// Display width of UTF-8 text: its code points (µ, ×, – are one column each).
std::size_t width(const std::string& s) {
    return std::size_t(std::count_if(
        s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}
std::string pad(std::string s, std::size_t w) {
    const std::size_t n = width(s);
    if (n < w) s.append(w - n, ' ');
    return s;
}

std::string name_of(const json& v) {
    return v.contains("variant") && v["variant"].is_string() ? v["variant"].get<std::string>()
                                                             : "?";
}

// The rows every table has: a stage, or a latency object of each variant, and its speed-up key.
struct timed_row {
    std::string key;   // S1..S10, frame_latency, processing_latency
    std::string label; // the terminal's
    std::string md_label;
};
std::vector<timed_row> timed_rows() {
    std::vector<timed_row> rows;
    for (int s = 1; s <= 10; ++s) {
        const std::string k = "S" + std::to_string(s);
        rows.push_back({k, k, k});
    }
    rows.push_back({"frame_latency", "frame latency", "frame latency (written to mask in DDR)"});
    rows.push_back({"processing_latency", "processing", "processing (S1 start to mask in DDR)"});
    return rows;
}
// The statistics object of `row` in variant `v`, or null.
const json* stats_of(const json& v, const std::string& key) {
    if (key.rfind("S", 0) == 0)
        return v.contains("stages") && v["stages"].contains(key) ? &v["stages"][key] : nullptr;
    return v.contains(key) ? &v[key] : nullptr;
}
const json* speedup_of(const json& v, const std::string& key) {
    return v.contains("speedup_vs_v1") && v["speedup_vs_v1"].contains(key)
               ? &v["speedup_vs_v1"][key]
               : nullptr;
}
bool has_speedup(const json& v) {
    return v.contains("speedup_vs_v1");
}

} // namespace

std::vector<const json*> summary_variants(const json& summary) {
    std::vector<const json*> out;
    if (!summary.is_object() || !summary.contains("variants")) return out;
    const json& vs = summary["variants"];
    if (vs.is_array()) {
        for (const json& v : vs) out.push_back(&v);
        return out;
    }
    if (!vs.is_object()) return out;
    std::set<std::string> taken;
    if (summary.contains("run") && summary["run"].is_object() &&
        summary["run"].contains("variants") && summary["run"]["variants"].is_array())
        for (const json& n : summary["run"]["variants"])
            if (n.is_string() && vs.contains(n.get<std::string>()) &&
                taken.insert(n.get<std::string>()).second)
                out.push_back(&vs[n.get<std::string>()]);
    for (const auto& [k, v] : vs.items())
        if (taken.insert(k).second) out.push_back(&v);
    return out;
}

json speedup(const json& base, const json& variant) {
    json out = json::object();
    for (const timed_row& r : timed_rows()) {
        const json* b = stats_of(base, r.key);
        const json* v = stats_of(variant, r.key);
        if (!b && !v) continue;
        const double vx = v ? number(*v, "mean_us") : 0.0;
        out[r.key] = b && v && vx > 0 ? json(number(*b, "mean_us") / vx) : json(nullptr);
    }
    return out;
}

json merge_variants(const std::vector<json>& variants) {
    json out = json::object();
    const json* base = nullptr;
    for (const json& v : variants)
        if (name_of(v) == speedup_baseline) base = &v;
    for (const json& v : variants) {
        json entry = v;
        if (base && name_of(v) != speedup_baseline) entry["speedup_vs_v1"] = speedup(*base, v);
        out[name_of(v)] = std::move(entry);
    }
    return out;
}

std::string format_speedup(const json& ratio) {
    return ratio.is_number() ? fmt("%.2f", ratio.get<double>()) + "×" : "-";
}

std::string summary_table(const json& summary) {
    std::ostringstream os;
    const std::vector<const json*> vs = summary_variants(summary);
    const std::size_t label_w = 15, cycles_w = 14, us_w = 34, speed_w = 11;
    os << pad("stage", label_w);
    for (const json* v : vs) {
        const std::string n = name_of(*v);
        os << pad(n + " cycles", cycles_w) << pad(n + " us: mean (min-max)", us_w);
        if (has_speedup(*v)) os << pad(n + " vs " + speedup_baseline, speed_w);
    }
    os << "\n";
    for (const timed_row& r : timed_rows()) {
        os << pad(r.label, label_w);
        for (const json* v : vs) {
            const json* s = stats_of(*v, r.key);
            os << pad(s ? fmt("%.1f", number(*s, "mean_cycles")) : "-", cycles_w)
               << pad(s ? us_cell(*s, "-") : "-", us_w);
            if (has_speedup(*v)) {
                const json* x = speedup_of(*v, r.key);
                os << pad(x ? format_speedup(*x) : "-", speed_w);
            }
        }
        os << "\n";
    }
    os << pad("fps", label_w);
    for (const json* v : vs) {
        os << pad("", cycles_w)
           << pad(fmt("%.2f", number(*v, "achieved_fps")) + " (steady " +
                      fmt("%.2f", number(*v, "steady_state_fps")) + ")",
                  us_w);
        if (has_speedup(*v)) os << pad("", speed_w);
    }
    os << "\n";
    for (const json* v : vs) {
        const int frames = v->value("frames", 0);
        os << name_of(*v) << ": " << frames_text(frames) << ", "
           << fmt("%.2f", number(*v, "achieved_fps")) << " fps achieved, "
           << v->value("deadline_misses", 0) << " of " << frames << " frames over the "
           << fmt("%.1f", number(*v, "frame_period_us") / 1000) << " ms frame period; simulated in "
           << fmt("%.2f", number(*v, "simulation_wall_s")) << " s\n";
    }
    // The columns' padding, not at the ends of lines.
    std::string text = os.str(), out;
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t nl = text.find('\n', at);
        std::string line = text.substr(at, nl - at);
        line.erase(line.find_last_not_of(' ') + 1);
        out += line + "\n";
        at = nl + 1;
    }
    return out;
}

std::string summary_markdown(const json& summary) {
    std::ostringstream os;
    const std::vector<const json*> vs = summary_variants(summary);
    os << "# lnt-sim summary\n";
    if (summary.contains("run") && summary["run"].is_object()) {
        const json& run = summary["run"];
        os << "\n## What was run\n\n";
        if (run.contains("command"))
            os << "- command: `" << run["command"].get<std::string>() << "`\n";
        if (run.contains("variants")) {
            std::string list;
            for (const json& n : run["variants"])
                list += (list.empty() ? "" : ", ") + n.get<std::string>();
            os << "- variants: " << list;
            if (run.value("variant", std::string()) == "all")
                os << " (golden in the lnt-sim process, each simulated variant in its own)";
            os << "\n";
        }
        if (run.contains("input"))
            os << "- input: " << run["input"].get<std::string>() << ", "
               << frames_text(run.value("frames", 0L)) << "\n";
        if (run.contains("parameters")) {
            std::string list;
            for (const auto& [k, v] : run["parameters"].items())
                list += (list.empty() ? "`" : ", `") + k + " = " +
                        (v.is_string() ? v.get<std::string>() : v.dump()) + "`";
            os << "- parameters: " << (list.empty() ? "the defaults (none given)" : list) << "\n";
        }
    }
    if (summary.contains("golden") && summary["golden"].is_object()) {
        const json& g = summary["golden"];
        os << "\n## Golden model\n\n- " << frames_text(g.value("frames", 0L))
           << "; integer and float masks differ on "
           << fmt("%.3f", 100.0 * number(g, "float_diff_mean")) << "% of pixels (mean)";
        if (g.value("iou_frames", 0) > 0)
            os << "; IoU vs ground truth (" << frames_text(g.value("iou_frames", 0L))
               << "): integer " << fmt("%.4f", number(g, "iou_mean")) << ", float "
               << fmt("%.4f", number(g, "iou_float_mean"));
        os << "\n";
    }
    if (vs.empty()) {
        os << "\nNo simulated variant was run: nothing was timed.\n";
        return os.str();
    }
    os << "\n## Checks against golden\n\n";
    for (const json* v : vs) {
        os << "- " << check_line(*v) << "\n";
        for (const std::string& f : fault_lines(*v, true)) os << "- " << f << "\n";
    }
    os << "\n## Per-stage latency\n\nMean (min–max) over the processed frames, in µs and in "
          "cycles of the variant's clock (";
    for (std::size_t i = 0; i < vs.size(); ++i)
        os << (i ? ", " : "") << name_of(*vs[i]) << ": " << fmt("%g", number(*vs[i], "clock_mhz"))
           << " MHz";
    os << "); a stage run on several units spans from the first start to the last end.";
    bool any_speedup = false;
    for (const json* v : vs) any_speedup = any_speedup || has_speedup(*v);
    if (any_speedup)
        os << " \"vs " << speedup_baseline << "\": " << speedup_baseline
           << "'s mean µs over the variant's (above 1×: the variant is faster).";
    os << "\n\n| stage |";
    std::size_t columns = 0;
    for (const json* v : vs) {
        const std::string n = name_of(*v);
        os << ' ' << n << " µs | " << n << " cycles |";
        columns += 2;
        if (has_speedup(*v)) os << ' ' << n << " vs " << speedup_baseline << " |", ++columns;
    }
    os << "\n|---|";
    for (std::size_t i = 0; i < columns; ++i) os << "---|";
    os << "\n";
    for (const timed_row& r : timed_rows()) {
        os << "| " << r.md_label << " |";
        for (const json* v : vs) {
            const json* s = stats_of(*v, r.key);
            os << ' ' << (s ? us_cell(*s, "–") : "–") << " | " << (s ? cycles_cell(*s, "–") : "–")
               << " |";
            if (has_speedup(*v)) {
                const json* x = speedup_of(*v, r.key);
                os << ' ' << (x ? format_speedup(*x) : "–") << " |";
            }
        }
        os << "\n";
    }
    // Rows with one value a variant, in its µs column.
    auto row = [&](const std::string& label, auto&& value) {
        os << "| " << label << " |";
        for (const json* v : vs) os << ' ' << value(*v) << " | |" << (has_speedup(*v) ? " |" : "");
        os << "\n";
    };
    row("achieved fps", [](const json& v) { return fmt("%.2f", number(v, "achieved_fps")); });
    row("steady-state fps (median mask-to-mask interval)",
        [](const json& v) { return fmt("%.2f", number(v, "steady_state_fps")); });
    row("dropped frames", [](const json& v) {
        return std::to_string(v.value("dropped_frames", json::array()).size());
    });
    row("outcome", [](const json& v) { return v.value("outcome", std::string("-")); });
    row("deadline misses (latency over the frame period)", [](const json& v) {
        return std::to_string(v.value("deadline_misses", 0)) + " / " +
               std::to_string(v.value("frames", 0)) + " (" +
               fmt("%.1f", number(v, "frame_period_us") / 1000) + " ms)";
    });
    row("simulated in (wall-clock s)",
        [](const json& v) { return fmt("%.2f", number(v, "simulation_wall_s")); });
    return os.str();
}

std::vector<std::string> fault_lines(const json& variant, bool name_variant) {
    std::vector<std::string> out;
    if (!variant.contains("faults")) return out;
    for (const json& f : variant["faults"]) {
        std::string line = "fault " + f.value("spec", std::string());
        if (name_variant) line += " (" + name_of(variant) + ")";
        line += ": ";
        if (f.value("fired", false))
            line += f.value("what", std::string()) + " at cycle " +
                    std::to_string(f.value("cycle", uint64_t(0)));
        else
            line += "never fired (its trigger did not come)";
        out.push_back(line);
    }
    return out;
}

std::string check_line(const json& v) {
    const std::string name = name_of(v);
    const bool faults = v.contains("faults") && !v["faults"].empty();
    if (v.value("outcome", std::string()) == "detected")
        return name + ": detected: " + v.value("detection", std::string());
    const std::string first = v.value("first_difference", std::string());
    if (first.empty())
        return name + ": " + (faults ? "masked: " : "") +
               "everything the units moved and produced is identical to golden on every frame";
    const int n = v.value("mismatched_frames", 1);
    return name + ": " + (faults ? "sdc" : "differs") + ": " + std::to_string(n) + " frame" +
           (n == 1 ? "" : "s") + " differ from golden, first at " + first;
}

int outcome_exit_code(const json& variant) {
    if (variant.value("outcome", std::string()) == "detected") return 4;
    return variant.value("first_difference", std::string()).empty() ? 0 : 3;
}

} // namespace lnt::report
