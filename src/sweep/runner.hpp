// The processes of a sweep: this binary (/proc/self/exe) re-executed once per step of a point
// (`params` to learn its effective parameters, `run` to time it), since SystemC elaborates once
// a process. Unlike cli::child_pool, a child that fails is only its point's failure: the pool
// reports how each child ended and the sweep goes on.
#pragma once

#include "cli/children.hpp"

#include <cstddef>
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

} // namespace lnt::sweep
