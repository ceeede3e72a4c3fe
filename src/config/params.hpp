// Hierarchical, self-describing parameters: `v1.pu1.pipeline = 5`.
//
// Values come from a TOML config file (`key = value` lines, `#` comments, `[v1.pu0]` tables)
// and `--set key=value` overrides (later wins). Code declares each parameter where it is used, with
// its default, range and description, and reads it through the registry; after elaboration,
// `check_all_used()` makes any key that was given but never declared an error, so a typo
// can't silently fall back to a default.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lnt::config {

class error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct param_info {
    std::string key;
    std::string type; // "int", "real", "bool", "string"
    std::string default_text;
    std::string range_text; // "[lo, hi]" or "a|b|c", empty when unconstrained
    std::string description;
    std::string value_text; // the value in force
    std::string origin;     // "default", "FILE:LINE" or "--set"
};

class registry {
  public:
    // Reads a TOML file: `a.b = 1` and `[a]` then `b = 1` both set `a.b`. A value TOML cannot
    // read as one (a bare word such as `drop` or `yes`, `010`, `0X1f`) is taken as the text it
    // is, as the `key = value` files before TOML were read. Errors name the file and line.
    void load_file(const std::string& path);
    // Takes "key=value" (from --set). Errors name the argument.
    void set_override(const std::string& assignment);
    void set(const std::string& key, const std::string& value, const std::string& origin);

    // Declares a parameter and returns the value in force. Declaring the same key twice with
    // a different default or type is a programming error (throws).
    int64_t get_int(const std::string& key, int64_t def, int64_t lo, int64_t hi,
                    const std::string& description);
    double get_real(const std::string& key, double def, double lo, double hi,
                    const std::string& description);
    bool get_bool(const std::string& key, bool def, const std::string& description);
    std::string get_string(const std::string& key, const std::string& def,
                           const std::vector<std::string>& allowed, const std::string& description);

    // Throws naming every key that was set but never declared, and the declared key each
    // most likely meant.
    void check_all_used() const;

    bool has_value(const std::string& key) const { return values_.count(key) != 0; }
    // Every key the config file and --set gave, in order of key.
    std::vector<std::string> given_keys() const;
    const std::vector<param_info>& declared() const { return declared_; }
    // One line per declared parameter: key, value, origin, range, description.
    std::string describe() const;

  private:
    struct raw_value {
        std::string text;
        std::string origin;
        mutable bool used = false;
    };
    const raw_value* lookup(const std::string& key) const;
    void record(param_info info);

    std::map<std::string, raw_value> values_;
    std::vector<param_info> declared_;
};

// The candidate `word` is most likely a typo of: the fewest edits (a character inserted,
// removed, replaced, or two swapped), at most a quarter of the word's length (one at least).
// Empty when none is that close.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

// A view of the registry under a key prefix: scope(reg, "v1.pu1").get_int("pipeline", ...)
// declares `v1.pu1.pipeline`. Components take one so their parameters are named by hierarchy.
class scope {
  public:
    scope(registry& reg, std::string prefix) : reg_(&reg), prefix_(std::move(prefix)) {}
    scope sub(const std::string& name) const { return scope(*reg_, key(name)); }
    std::string key(const std::string& name) const {
        return prefix_.empty() ? name : prefix_ + "." + name;
    }
    const std::string& prefix() const { return prefix_; }
    registry& reg() const { return *reg_; }

    int64_t get_int(const std::string& name, int64_t def, int64_t lo, int64_t hi,
                    const std::string& description) const {
        return reg_->get_int(key(name), def, lo, hi, description);
    }
    double get_real(const std::string& name, double def, double lo, double hi,
                    const std::string& description) const {
        return reg_->get_real(key(name), def, lo, hi, description);
    }
    bool get_bool(const std::string& name, bool def, const std::string& description) const {
        return reg_->get_bool(key(name), def, description);
    }
    std::string get_string(const std::string& name, const std::string& def,
                           const std::vector<std::string>& allowed,
                           const std::string& description) const {
        return reg_->get_string(key(name), def, allowed, description);
    }

  private:
    registry* reg_;
    std::string prefix_;
};

} // namespace lnt::config
