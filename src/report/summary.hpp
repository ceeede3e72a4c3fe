// The run summary (DIR/summary.json, DIR/summary.md and the terminal table) from its JSON. A
// single run's summary.json has `variants` as a list (one object per timed variant, none for a
// golden-only run); a `--variant all` run's has it as an object keyed by variant name, each
// value the object a single run of that variant has, plus `speedup_vs_v1` in every variant but
// V1. Both have `run` (what was run) and `golden` (the golden model's quality figures).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace lnt::report {

// The variant every other is measured against.
inline const char* const speedup_baseline = "v1";

// The variants of a summary in presentation order, whichever form `variants` has (an object's
// in the order of run.variants, then any others by name). Empty when there is none.
std::vector<const nlohmann::json*> summary_variants(const nlohmann::json& summary);

// Per stage S1-S10, `processing_latency` and `frame_latency`: base mean µs / variant mean µs
// (greater than 1: the variant is faster); null where either lacks it or the variant's is 0.
nlohmann::json speedup(const nlohmann::json& base, const nlohmann::json& variant);

// An `all` run's `variants` object from each variant's single-run object (their `variant`
// names them), with `speedup_vs_v1` added to each but V1 when V1 is among them.
nlohmann::json merge_variants(const std::vector<nlohmann::json>& variants);

// "2.41×"; "-" for null.
std::string format_speedup(const nlohmann::json& ratio);

// A variant's outcome against golden, from its summary object: "v1: everything ... identical
// to golden on every frame" (with faults: "v1: masked: ..."), "v1: differs: N frames differ
// from golden, first at ..." ("sdc" with faults), "v1: detected: ...".
std::string check_line(const nlohmann::json& variant);
// One line per planted fault: "fault SPEC: what it did at cycle C" or "... never fired";
// `name_variant` adds " (v1)" after SPEC.
std::vector<std::string> fault_lines(const nlohmann::json& variant, bool name_variant);
// lnt-sim run's exit code for the variant's outcome: 0 identical, 3 differs, 4 detected.
int outcome_exit_code(const nlohmann::json& variant);

// The side-by-side terminal table: a row per stage, per variant its mean cycles and mean µs
// (min-max), a speed-up column per variant but V1, then the latencies, fps and a line per
// variant.
std::string summary_table(const nlohmann::json& summary);
// summary.md: what was run, the checks against golden, the same table with cycles and µs
// (mean, min–max) per variant.
std::string summary_markdown(const nlohmann::json& summary);

} // namespace lnt::report
