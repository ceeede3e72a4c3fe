#include "config/params.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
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

enum class parsed { ok, not_integer, out_of_range };

// An integer: an optional sign, then decimal digits or 0x and hexadecimal digits (addresses
// and masks read better in hex). A leading zero does not mean octal: 010 is ten.
parsed parse_integer(const std::string& text, int64_t& value) {
    std::size_t i = 0;
    const bool negative = !text.empty() && text[0] == '-';
    if (!text.empty() && (text[0] == '-' || text[0] == '+')) i = 1;
    int base = 10;
    if (text.size() > i + 1 && text[i] == '0' && (text[i + 1] == 'x' || text[i + 1] == 'X'))
        base = 16, i += 2;
    const char* first = text.data() + i;
    const char* last = text.data() + text.size();
    if (first == last) return parsed::not_integer;
    uint64_t magnitude = 0;
    const auto [end, ec] = std::from_chars(first, last, magnitude, base);
    // Digits of the base to the end: "1.5", "12abc", "--3" and "0x" are not integers.
    if (end == first || end != last) return parsed::not_integer;
    if (ec == std::errc::result_out_of_range) return parsed::out_of_range;
    const uint64_t limit = uint64_t(std::numeric_limits<int64_t>::max()) + (negative ? 1 : 0);
    if (magnitude > limit) return parsed::out_of_range;
    value = negative ? int64_t(0 - magnitude) : int64_t(magnitude);
    return parsed::ok;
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
    if (!in)
        throw error("config file '" + path + "': cannot be opened (" + std::strerror(errno) + ")");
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
        const parsed p = parse_integer(raw->text, value);
        if (p == parsed::not_integer)
            throw error(where(key, raw->text, raw->origin) +
                        ": not an integer (decimal, or hexadecimal after 0x)");
        origin = raw->origin;
        if (p == parsed::out_of_range || value < lo || value > hi)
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
        if (end == raw->text.c_str() || *end != '\0' || std::isnan(value))
            throw error(where(key, raw->text, raw->origin) + ": not a number");
        origin = raw->origin;
        // Too large for a double (1e999), or inf: out of range as any value past hi is. A
        // value too small for one (1e-999) is read as the nearest, as strtod gives it.
        const bool overflow = errno == ERANGE && std::fabs(value) > 1;
        if (overflow || !std::isfinite(value) || value < lo || value > hi)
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
        const std::string& t = raw->text;
        if (t == "true" || t == "1" || t == "on" || t == "yes")
            value = true;
        else if (t == "false" || t == "0" || t == "off" || t == "no")
            value = false;
        else
            throw error(where(key, raw->text, raw->origin) +
                        ": not a boolean (true|false, 1|0, on|off or yes|no)");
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
