// Child processes of `lnt-sim run|params --variant all`: SystemC elaborates once per process,
// so each simulated variant runs in a process of its own, this same binary (/proc/self/exe)
// re-executed with its own arguments, its stdout and stderr in files.
#pragma once

#include <functional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace lnt::cli {

struct child_spec {
    std::string name;              // what it runs (a variant), for messages
    std::vector<std::string> argv; // argv[0] first
    std::string stdout_path, stderr_path;
};

// Starts this binary again (/proc/self/exe) with `argv` (argv[0] first), stdin from /dev/null,
// stdout and stderr into the files; the child dies with its parent. Throws naming `what` when
// a file cannot be opened or the process cannot start.
pid_t spawn_self(const std::vector<std::string>& argv, const std::string& stdout_path,
                 const std::string& stderr_path, const std::string& what);
// The line of a child's stderr that says what went wrong: its first "lnt-sim: " line (without
// that prefix and "error: "), else its first line.
std::string first_error_line(const std::string& stderr_path);

struct child_result {
    int exit_code = -1; // when it exited
    int signal = 0;     // when a signal ended it
};

// Runs `specs`' children, at most `jobs` at once, in order. A child whose exit code is not in
// `ok_codes` failed: poll() or wait() then kills the ones still running and throws one line
// naming the first failed child (in `specs` order), its exit status and its first error line.
// Destroyed before every child ended (an error elsewhere), it kills and reaps the rest. Once
// SIGINT or SIGTERM came (interrupt.hpp), poll() and wait() throw `interrupted`.
class child_pool {
  public:
    child_pool(std::vector<child_spec> specs, int jobs, std::vector<int> ok_codes);
    ~child_pool();
    child_pool(const child_pool&) = delete;
    child_pool& operator=(const child_pool&) = delete;

    // Reaps the children that ended and starts the next ones; does not block.
    void poll();
    // Blocks until every child ended; `progress` is called whenever one does.
    void wait(const std::function<void()>& progress = {});

    const std::vector<child_spec>& specs() const { return specs_; }
    const std::vector<child_result>& results() const { return results_; }
    // Names of the children started and not yet ended.
    std::vector<std::string> running() const;

  private:
    void start(std::size_t i);
    bool reap(bool block); // true when a child ended
    void kill_all();
    [[noreturn]] void fail();

    std::vector<child_spec> specs_;
    int jobs_;
    std::vector<int> ok_codes_;
    std::vector<child_result> results_;
    std::vector<pid_t> pids_; // 0: not started or reaped
    std::vector<bool> ended_, killed_;
    std::size_t next_ = 0;
};

// The number of CPUs this process may run on: the default number of children at once.
int available_cpus();

} // namespace lnt::cli
