#include "models/common/trace.hpp"

#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

namespace lnt::models::trace {
namespace {

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (const char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

// Microseconds with picosecond resolution, printed exactly (no floating-point rounding).
std::string micros(const sc_core::sc_time& t) {
    const auto ps = static_cast<unsigned long long>(t.to_seconds() * 1e12 + 0.5);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%llu.%06llu", ps / 1000000ULL, ps % 1000000ULL);
    return buf;
}

} // namespace

void recorder::add(const std::string& track, const std::string& name, const sc_core::sc_time& start,
                   const sc_core::sc_time& end, trace::args extra) {
    if (!enabled_) return;
    spans_.push_back(span{track, name, start, end < start ? start : end, std::move(extra)});
}

void recorder::write_chrome_json(std::ostream& out) const {
    // Tracks numbered in name order, so that a unit's own tracks sit together (a PU, its
    // M_AXI_DP port and its co-processors: v2.pu0, v2.pu0.M_AXI_DP, v2.pu0_rgbfil_b, ...);
    // the sort index makes viewers keep that order.
    std::map<std::string, int> tid;
    for (const auto& s : spans_) tid.emplace(s.track, 0);
    std::vector<std::string> order;
    for (auto& [track, n] : tid) {
        order.push_back(track);
        n = static_cast<int>(order.size());
    }

    out << "{\"traceEvents\":[";
    bool first = true;
    const auto sep = [&] {
        out << (first ? "\n" : ",\n");
        first = false;
    };
    for (const auto& track : order) {
        sep();
        out << "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":1,\"tid\":" << tid[track]
            << ",\"args\":{\"name\":" << json_string(track) << "}}";
        sep();
        out << "{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":1,\"tid\":" << tid[track]
            << ",\"args\":{\"sort_index\":" << tid[track] << "}}";
    }
    for (const auto& s : spans_) {
        sep();
        out << "{\"name\":" << json_string(s.name) << ",\"ph\":\"X\",\"ts\":" << micros(s.start)
            << ",\"dur\":" << micros(s.end - s.start) << ",\"pid\":1,\"tid\":" << tid[s.track];
        if (!s.args.empty()) {
            out << ",\"args\":{";
            for (size_t i = 0; i < s.args.size(); ++i)
                out << (i ? "," : "") << json_string(s.args[i].first) << ':'
                    << json_string(s.args[i].second);
            out << '}';
        }
        out << '}';
    }
    out << "\n]}\n";
}

void recorder::write_chrome_json(const std::string& path) const {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("trace file '" + path + "': cannot be opened");
    write_chrome_json(out);
    if (!out) throw std::runtime_error("trace file '" + path + "': write error");
}

recorder& global() {
    static recorder r;
    return r;
}

} // namespace lnt::models::trace
