// Harness: a summary.json as `lnt-sim compare` reads it (report::read_summary), then compared
// with itself and with the committed V1 baseline both ways (report::compare_summaries).
// Documented failures: std::runtime_error from read_summary naming the file; a summary it
// accepts must compare without an exception.
#include "fuzz_support.hpp"
#include "report/compare.hpp"

#include <stdexcept>

using namespace lnt;

namespace {

void compare_must_not_throw(const nlohmann::json& a, const nlohmann::json& b, const char* what) {
    try {
        report::compare_summaries(a, b, 1.0);
    } catch (const std::exception& e) {
        fuzz::finding(std::string("compare ") + what + " threw on a summary read_summary " +
                      "accepted: " + e.what());
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const nlohmann::json baseline =
        report::read_summary(LNT_SOURCE_DIR "/traces/v1/synthetic-1.summary.json");
    const std::string path = fuzz::write_input(data, size, "summary.json");
    nlohmann::json run;
    if (!fuzz::expect_only<std::runtime_error>([&] { run = report::read_summary(path); }, path))
        return 0;
    compare_must_not_throw(run, run, "with itself");
    compare_must_not_throw(baseline, run, "the baseline with it");
    compare_must_not_throw(run, baseline, "it with the baseline");
    return 0;
}
