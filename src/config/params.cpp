#include "config/params.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace lnt::config {
namespace {

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

bool valid_key(const std::string& key) {
    if (key.empty() || key.front() == '.' || key.back() == '.') return false;
    for (char c : key) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '_' || c == '.';
        if (!ok) return false;
    }
    return key.find("..") == std::string::npos;
}

std::string where(const std::string& key, const std::string& text, const std::string& origin) {
    return "parameter '" + key + "' = '" + text + "' (from " + origin + ")";
}

std::string format_real(double v) {
    std::ostringstream os;
    os.precision(12);
    os << v;
    return os.str();
}

} // namespace

void registry::load_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw error("config file '" + path + "': cannot be opened");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        // A NUL byte would end every message that quotes the line before it names the file
        // (a UTF-16 file has one in every other byte).
        if (line.find('\0') != std::string::npos)
            throw error("config file " + path + ":" + std::to_string(number) +
                        ": a NUL byte; a config file is text (ASCII or UTF-8)");
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        line = trim(line);
        if (line.empty()) continue;
        const auto eq = line.find('=');
        const std::string origin = path + ":" + std::to_string(number);
        if (eq == std::string::npos)
            throw error("config file " + origin + ": expected 'key = value', got '" + line + "'");
        set(trim(line.substr(0, eq)), trim(line.substr(eq + 1)), origin);
    }
    if (in.bad()) throw error("config file '" + path + "': read error");
}

void registry::set_override(const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos) throw error("--set '" + assignment + "': expected KEY=VALUE");
    set(trim(assignment.substr(0, eq)), trim(assignment.substr(eq + 1)), "--set");
}

void registry::set(const std::string& key, const std::string& value, const std::string& origin) {
    if (!valid_key(key))
        throw error("parameter key '" + key + "' (from " + origin +
                    "): keys are dot-separated names of letters, digits and '_'");
    if (value.empty()) throw error("parameter '" + key + "' (from " + origin + "): empty value");
    values_[key] = raw_value{value, origin, false};
}

const registry::raw_value* registry::lookup(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) return nullptr;
    it->second.used = true;
    return &it->second;
}

void registry::record(param_info info) {
    for (const auto& d : declared_) {
        if (d.key != info.key) continue;
        if (d.type != info.type || d.default_text != info.default_text ||
            d.range_text != info.range_text)
            throw error("parameter '" + info.key + "' declared twice with different definitions");
        return;
    }
    declared_.push_back(std::move(info));
}

int64_t registry::get_int(const std::string& key, int64_t def, int64_t lo, int64_t hi,
                          const std::string& description) {
    if (def < lo || def > hi) throw error("parameter '" + key + "': default outside its range");
    int64_t value = def;
    std::string origin = "default";
    if (const raw_value* raw = lookup(key)) {
        errno = 0;
        char* end = nullptr;
        const long long parsed = std::strtoll(raw->text.c_str(), &end, 0);
        if (errno != 0 || end == raw->text.c_str() || *end != '\0')
            throw error(where(key, raw->text, raw->origin) + ": not an integer");
        value = parsed;
        origin = raw->origin;
        if (value < lo || value > hi)
            throw error(where(key, raw->text, raw->origin) + ": out of range [" +
                        std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    record({key, "int", std::to_string(def),
            "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", description,
            std::to_string(value), origin});
    return value;
}

double registry::get_real(const std::string& key, double def, double lo, double hi,
                          const std::string& description) {
    if (def < lo || def > hi) throw error("parameter '" + key + "': default outside its range");
    double value = def;
    std::string origin = "default";
    if (const raw_value* raw = lookup(key)) {
        errno = 0;
        char* end = nullptr;
        value = std::strtod(raw->text.c_str(), &end);
        if (errno != 0 || end == raw->text.c_str() || *end != '\0' || !std::isfinite(value))
            throw error(where(key, raw->text, raw->origin) + ": not a number");
        origin = raw->origin;
        if (value < lo || value > hi)
            throw error(where(key, raw->text, raw->origin) + ": out of range [" + format_real(lo) +
                        ", " + format_real(hi) + "]");
    }
    record({key, "real", format_real(def), "[" + format_real(lo) + ", " + format_real(hi) + "]",
            description, format_real(value), origin});
    return value;
}

bool registry::get_bool(const std::string& key, bool def, const std::string& description) {
    bool value = def;
    std::string origin = "default";
    if (const raw_value* raw = lookup(key)) {
        if (raw->text == "true" || raw->text == "1" || raw->text == "on")
            value = true;
        else if (raw->text == "false" || raw->text == "0" || raw->text == "off")
            value = false;
        else
            throw error(where(key, raw->text, raw->origin) + ": not a boolean (true|false)");
        origin = raw->origin;
    }
    record({key, "bool", def ? "true" : "false", "true|false", description,
            value ? "true" : "false", origin});
    return value;
}

std::string registry::get_string(const std::string& key, const std::string& def,
                                 const std::vector<std::string>& allowed,
                                 const std::string& description) {
    std::string value = def;
    std::string origin = "default";
    std::string range;
    for (const auto& a : allowed) range += (range.empty() ? "" : "|") + a;
    if (const raw_value* raw = lookup(key)) {
        value = raw->text;
        origin = raw->origin;
        if (!allowed.empty()) {
            bool ok = false;
            for (const auto& a : allowed) ok = ok || a == value;
            if (!ok) throw error(where(key, raw->text, raw->origin) + ": must be one of " + range);
        }
    }
    record({key, "string", def, range, description, value, origin});
    return value;
}

void registry::check_all_used() const {
    std::string unused;
    for (const auto& [key, raw] : values_) {
        if (raw.used) continue;
        unused += (unused.empty() ? "" : ", ") + ("'" + key + "' (from " + raw.origin + ")");
    }
    if (!unused.empty())
        throw error("unknown or unused parameter" +
                    std::string(unused.find(", '") != std::string::npos ? "s " : " ") + unused);
}

std::string registry::describe() const {
    std::ostringstream os;
    for (const auto& d : declared_) {
        os << d.key << " = " << d.value_text << "  (" << d.type;
        if (!d.range_text.empty()) os << " " << d.range_text;
        os << ", default " << d.default_text << ", from " << d.origin << ")  " << d.description
           << "\n";
    }
    return os.str();
}

} // namespace lnt::config
