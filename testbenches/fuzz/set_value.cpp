// Harness: `--set KEY=VALUE`, the value read back as each parameter type (int, real, bool,
// string, with a wide and a narrow range or a list of allowed strings), each in a registry of
// its own as a parameter is declared once. Documented failures: config::error. A value the
// registry returns must be in its range (or one of the allowed strings), and once read the key
// is used.
#include "config/params.hpp"
#include "fuzz_support.hpp"

#include <cmath>
#include <functional>
#include <limits>

using namespace lnt;

namespace {

std::string trimmed(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Sets the assignment in a fresh registry, declares KEY through `get`, and checks that the key
// then counts as used.
void read_back(const std::string& assignment, const std::string& key,
               const std::function<void(config::registry&)>& get) {
    config::registry reg;
    reg.set_override(assignment); // accepted once already: must be again
    if (!fuzz::expect_only<config::error>([&] { get(reg); }, key)) return;
    fuzz::check(reg.declared().size() == 1, "one get_* declared other than one parameter");
    fuzz::check(fuzz::expect_only<config::error>([&] { reg.check_all_used(); }),
                "the key read back is still reported unused");
    fuzz::check(!reg.describe().empty(), "describe() lists nothing");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string assignment = fuzz::as_string(data, size);
    // A command-line argument cannot hold a NUL byte (config files can: config_file.cpp).
    if (assignment.find('\0') != std::string::npos) return 0;
    {
        config::registry reg;
        if (!fuzz::expect_only<config::error>([&] { reg.set_override(assignment); }, "--set"))
            return 0;
    }
    const std::size_t eq = assignment.find('=');
    fuzz::check(eq != std::string::npos, "an assignment without '=' was accepted");
    const std::string key = trimmed(assignment.substr(0, eq));
    const std::string value = trimmed(assignment.substr(eq + 1));
    {
        config::registry reg;
        reg.set_override(assignment);
        fuzz::check(reg.has_value(key), "the key set is not the key before '=', trimmed");
    }
    const int64_t i64_min = std::numeric_limits<int64_t>::min();
    const int64_t i64_max = std::numeric_limits<int64_t>::max();
    read_back(assignment, key,
              [&](config::registry& r) { r.get_int(key, 0, i64_min, i64_max, "fuzz"); });
    read_back(assignment, key, [&](config::registry& r) {
        const int64_t v = r.get_int(key, 1, 1, 64, "fuzz");
        fuzz::check(v >= 1 && v <= 64, "get_int returned a value outside [1, 64]");
    });
    read_back(assignment, key, [&](config::registry& r) {
        const double v = r.get_real(key, 0.0, -std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::max(), "fuzz");
        fuzz::check(std::isfinite(v), "get_real returned a value that is not finite");
    });
    read_back(assignment, key, [&](config::registry& r) {
        const double v = r.get_real(key, 1.0, 0.5, 2.0, "fuzz");
        fuzz::check(v >= 0.5 && v <= 2.0, "get_real returned a value outside [0.5, 2]");
    });
    read_back(assignment, key, [&](config::registry& r) { r.get_bool(key, false, "fuzz"); });
    read_back(assignment, key, [&](config::registry& r) {
        const std::string v = r.get_string(key, "stall", {"stall", "drop"}, "fuzz");
        fuzz::check(v == "stall" || v == "drop", "get_string returned a string not allowed");
    });
    read_back(assignment, key, [&](config::registry& r) {
        fuzz::check(r.get_string(key, "", {}, "fuzz") == value,
                    "get_string returned another string than the value set");
    });
    return 0;
}
