// `lnt-sim sweep`: many runs of simulated variants over a plan of parameter values, each point
// in a process of its own, cached and resumable (README, "Sweeps").
#pragma once

#include <string>
#include <vector>

namespace lnt::sweep {

// The usage lines of `lnt-sim sweep`, for lnt-sim's usage text.
extern const char* const usage_lines;
// `lnt-sim sweep --help` (and `lnt-sim help sweep`): every option described.
extern const char* const help_text;

// `args`: what follows `lnt-sim sweep`. Prints its own errors; returns the exit code: 0 every
// point ran (or --help), 1 a point failed (its error is in the results) or the sweep could not run,
// 2 bad input, 128 + the signal when SIGINT or SIGTERM stopped it.
int sweep_command(const std::vector<std::string>& args);

} // namespace lnt::sweep
