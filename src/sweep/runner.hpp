// The processes of a sweep: this binary (/proc/self/exe) re-executed once per step of a point
// (`params` to learn its effective parameters, `run` to time it), since SystemC elaborates once
// a process. Unlike cli::child_pool, a child that fails is only its point's failure: the pool
// reports how each child ended and the sweep goes on.
#pragma once

#include "cli/children.hpp"
#include "sweep/cache.hpp"
#include "sweep/plan.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace lnt::sweep {

struct process_spec {
    std::vector<std::string> args; // after argv[0]
    std::string stdout_path, stderr_path;
};

struct process_end {
    std::size_t tag = 0; // what start() was given
    int exit_code = -1;  // when it exited
    int signal = 0;      // when a signal ended it
};

class process_pool {
  public:
    explicit process_pool(int jobs);
    // Kills and reaps every child still running: an interrupted or failed sweep leaves none.
    ~process_pool();
    process_pool(const process_pool&) = delete;
    process_pool& operator=(const process_pool&) = delete;

    bool full() const { return running_.size() >= std::size_t(jobs_); }
    std::size_t running() const { return running_.size(); }
    void start(std::size_t tag, const process_spec& spec);
    // Blocks until a child ends; none once SIGINT or SIGTERM came (cli/interrupt.hpp), the
    // children then still running.
    std::optional<process_end> wait_one();
    void kill_all();

  private:
    struct child {
        pid_t pid;
        std::size_t tag;
    };
    int jobs_;
    std::vector<child> running_;
};

using cli::first_error_line;

// What a point's result depends on besides its variant and parameters: the same for every
// point of a sweep, whichever backend or machine runs it.
struct run_context {
    std::string input; // --input as the points' runs are given it, unless a point has its own
    // Every source a point reads (--input, or each --grid input= value) -> input_identity(it)
    std::map<std::string, std::string> input_identities;
    int frames = 0;      // 0: every frame
    std::string version; // binary_version()

    const std::string& input_of(const point& p) const { return p.input.empty() ? input : p.input; }
};

// Every source the sweep's points read, identified for the cache: a missing file or a
// malformed synthetic source is an error before any point runs.
std::map<std::string, std::string> input_identities(const sweep_options& o);

// The cache's two names of a point (cache.hpp): before it ran, its variant and --set (which
// name its effective parameters); after, every effective parameter (which name its result).
std::string params_key(const run_context& c, const point& p);
std::string result_key(const run_context& c, const point& p, const nlohmann::json& effective);

// A point's outcome: its cached value ({"exit_code", "summary"}) or why it failed.
struct point_outcome {
    bool ok = false;
    std::string error;
    nlohmann::json value;
    std::string key_hash; // the result's cache file's hash
};

// The point's result when the cache has it (a point not seen before is not looked up further).
std::optional<point_outcome> find_cached(const result_cache& cache, const run_context& c,
                                         const point& p);

// `lnt-sim run` for the point, its outputs under `base` (a directory, .stdout, .stderr).
process_spec run_spec(const run_context& c, const point& p, const std::string& base);

// The point's run ended (`e`): its result, read from `base`/summary.json, is stored in the
// cache (its name first) and returned, or why it failed; `base`'s files are removed.
point_outcome record_run(const result_cache& cache, const run_context& c, const point& p,
                         const process_end& e, const std::string& base);

// How a process ended, for an error: "exit 1: its first error line", "killed by signal 9 …".
std::string how_it_ended(const process_end& e, const std::string& stderr_path);

} // namespace lnt::sweep
