// SIGINT and SIGTERM: a clean stop. The handler only records the signal and writes a byte to
// a pipe (both async-signal-safe); the run notices at its next check (a frame read or
// completed, a child process reaped) and unwinds by throwing `interrupted`, so every staging
// directory is removed by its destructor and every child process killed and reaped. A
// SystemC simulation is stopped mid-frame by `simulation_interrupter`. main() prints one line
// and exits 128 + the signal (130 for SIGINT, 143 for SIGTERM).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace lnt::cli {

struct interrupted : std::runtime_error {
    explicit interrupted(int sig);
    int signal;
};

// Installs the handlers for SIGINT and SIGTERM. A signal ignored when lnt-sim started (a
// background job of a non-interactive shell, nohup) stays ignored.
void install_interrupt_handlers();

// The first signal received since the handlers were installed, 0 when none was.
int interrupt_signal();

// Throws `interrupted` when a signal was received.
void throw_if_interrupted();

// "SIGINT", "SIGTERM".
std::string signal_name(int sig);

// The self-pipe as simulation_interrupter (simulation_interrupter.cpp) uses it: the end its
// watcher reads (created on first use), and a byte that wakes the watcher without a signal.
namespace detail {
int signal_pipe_read_end();
void wake_signal_pipe();
} // namespace detail

// In lnt_cli_simulation, the one part that needs SystemC. While it lives, a signal stops the
// SystemC simulation at the end of the delta cycle it arrives in (mid-frame): a thread waits on the
// handler's pipe and asks the kernel, through a primitive channel's async_request_update (the
// thread-safe way into a running simulation), to sc_stop(). sc_start then returns as if the units
// had run out of work; the caller checks interrupt_signal() before reading anything into that.
// Construct it before the simulation is elaborated (sc_start) and at most once per process.
class simulation_interrupter {
  public:
    simulation_interrupter();
    ~simulation_interrupter();
    simulation_interrupter(const simulation_interrupter&) = delete;
    simulation_interrupter& operator=(const simulation_interrupter&) = delete;

  private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

} // namespace lnt::cli
