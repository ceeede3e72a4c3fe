#include "config/params.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include <toml++/toml.h>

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

bool is_toml_value(const std::string& text) {
    try {
        return !toml::parse("x = " + text).empty();
    } catch (const toml::parse_error&) {
        return false;
    }
}

// A line `KEY = VALUE` of the files before TOML whose VALUE is no TOML value (a bare word such
// as `drop` or `yes`, `010`, `-0x14`, `1.`) becomes `KEY = "VALUE"`: the registry reads the text
// by the parameter's type, as it reads --set. Only lines without quotes or brackets qualify, so
// a TOML string, array or table is never rewritten; line numbers stay as they were.
std::vector<std::string> with_legacy_values_quoted(std::vector<std::string> lines) {
    std::string in_multiline; // the delimiter of the multi-line string being read
    for (std::string& line : lines) {
        if (!in_multiline.empty()) {
            if (line.find(in_multiline) != std::string::npos) in_multiline.clear();
            continue;
        }
        const std::string code = line.substr(0, line.find('#'));
        for (const char* delimiter : {"\"\"\"", "'''"}) {
            std::size_t count = 0;
            for (auto at = code.find(delimiter); at != std::string::npos;
                 at = code.find(delimiter, at + 3))
                ++count;
            if (count % 2) in_multiline = delimiter;
        }
        const auto eq = code.find('=');
        if (!in_multiline.empty() || eq == std::string::npos ||
            code.find_first_of("\"'[]{}") != std::string::npos)
            continue;
        const std::string key = trim(code.substr(0, eq)), value = trim(code.substr(eq + 1));
        if (key.empty() || value.empty()) continue; // TOML's error says what is missing
        if (is_toml_value(value)) continue;
        std::string escaped;
        for (char c : value) escaped += c == '\\' ? std::string("\\\\") : std::string(1, c);
        line = key + " = \"" + escaped + "\"";
    }
    return lines;
}

// A TOML value as the text the registry reads by the parameter's type. A float keeps a
// decimal point or exponent, so that an integer parameter refuses it as it refuses "3.0".
std::string value_text(const toml::node& node, const std::string& key, const std::string& origin) {
    if (const auto* s = node.as_string()) return s->get();
    if (const auto* i = node.as_integer()) return std::to_string(i->get());
    if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
    if (const auto* f = node.as_floating_point()) {
        char buf[64];
        const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f->get());
        std::string t(buf, ec == std::errc() ? end : buf);
        if (t.find_first_of(".eEni") == std::string::npos) t += ".0"; // not inf, nan
        return t;
    }
    const char* what = node.is_array() ? "an array" : "a date or time";
    throw error("parameter '" + key + "' (from " + origin + "): " + what +
                " is not a parameter value (a number, a boolean or a string)");
}

// Every value of `table` and its sub-tables, keyed by their dotted path.
void set_from_table(registry& reg, const toml::table& table, const std::string& prefix,
                    const std::string& path) {
    for (const auto& [name, node] : table) {
        const std::string key =
            prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
        if (const auto* sub = node.as_table()) {
            set_from_table(reg, *sub, key, path);
            continue;
        }
        const std::string origin = path + ":" + std::to_string(node.source().begin.line);
        const std::string text = value_text(node, key, origin);
        // An escaped NUL ("\u0000") would end the messages that quote the key or value.
        if ((key + text).find('\0') != std::string::npos)
            throw error("config file " + origin + ": a NUL character in a key or value");
        reg.set(key, text, origin);
    }
}

} // namespace

void registry::load_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw error("config file '" + path + "': cannot be opened (" + std::strerror(errno) + ")");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        // A NUL byte would end every message that quotes the line before it names the file
        // (a UTF-16 file has one in every other byte).
        if (line.find('\0') != std::string::npos)
            throw error("config file " + path + ":" + std::to_string(lines.size() + 1) +
                        ": a NUL byte; a config file is text (ASCII or UTF-8)");
        lines.push_back(line);
    }
    if (in.bad()) throw error("config file '" + path + "': read error");
    std::string text;
    for (const std::string& line : with_legacy_values_quoted(lines)) text += line + "\n";
    toml::table table;
    try {
        table = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        const std::size_t line = e.source().begin.line;
        std::string description(e.description()); // "Error while parsing ...": in our sentence
        if (!description.empty()) description[0] = char(std::tolower(description[0]));
        std::string quoted;
        if (line >= 1 && line <= lines.size()) {
            const std::string l = trim(lines[line - 1]);
            quoted = ", in '" + (l.size() > 80 ? l.substr(0, 77) + "..." : l) + "'";
        }
        throw error("config file " + path + ":" + std::to_string(line) + ":" +
                    std::to_string(e.source().begin.column) + ": not TOML: " + description +
                    quoted);
    }
    set_from_table(*this, table, "", path);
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
    std::vector<std::string> declared_keys;
    for (const auto& d : declared_) declared_keys.push_back(d.key);
    std::string unused;
    for (const auto& [key, raw] : values_) {
        if (raw.used) continue;
        const std::string meant = nearest(key, declared_keys);
        unused += (unused.empty() ? "" : ", ") + ("'" + key + "' (from " + raw.origin) +
                  (meant.empty() ? ")" : "; did you mean '" + meant + "'?)");
    }
    if (!unused.empty())
        throw error("unknown or unused parameter" +
                    std::string(unused.find(", '") != std::string::npos ? "s " : " ") + unused);
}

std::vector<std::string> registry::given_keys() const {
    std::vector<std::string> keys;
    for (const auto& kv : values_) keys.push_back(kv.first);
    return keys;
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

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
    // Edit distance with adjacent swaps (optimal string alignment), over three rows.
    const auto distance = [](const std::string& a, const std::string& b) {
        std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1),
            current(b.size() + 1);
        for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
        for (std::size_t i = 1; i <= a.size(); ++i) {
            current[0] = i;
            for (std::size_t j = 1; j <= b.size(); ++j) {
                const std::size_t replace = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
                current[j] = std::min({previous[j] + 1, current[j - 1] + 1, replace});
                if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                    current[j] = std::min(current[j], before[j - 2] + 1);
            }
            before.swap(previous);
            previous.swap(current);
        }
        return previous[b.size()];
    };
    const std::size_t limit = std::max<std::size_t>(1, word.size() / 4);
    std::string best;
    std::size_t best_distance = limit + 1;
    for (const std::string& c : candidates) {
        // Lengths that differ by more than the limit are that many edits at least.
        if (c == word ||
            (c.size() > word.size() ? c.size() - word.size() : word.size() - c.size()) > limit)
            continue;
        const std::size_t d = distance(word, c);
        if (d < best_distance) best = c, best_distance = d;
    }
    return best;
}

} // namespace lnt::config
