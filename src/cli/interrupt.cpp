#include "cli/interrupt.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace lnt::cli {
namespace {

// Written by the handler, read by any thread: a lock-free atomic is async-signal-safe.
std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free);
// The self-pipe: the handler writes a byte a signal; a simulation_interrupter's thread
// reads (simulation_interrupter.cpp, through detail::).
int pipe_read = -1, pipe_write = -1;

extern "C" void on_signal(int sig) {
    const int saved_errno = errno;
    int none = 0;
    received.compare_exchange_strong(none, sig); // the first signal is the one reported
    if (pipe_write >= 0) {
        const char byte = 1;
        [[maybe_unused]] const ssize_t n = ::write(pipe_write, &byte, 1); // full: one is there
    }
    errno = saved_errno;
}

void make_pipe() {
    if (pipe_read >= 0) return;
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
        throw std::runtime_error(std::string("cannot create a pipe for the signal handlers (") +
                                 std::strerror(errno) + ")");
    // The handler must never block; the reader blocks until a byte comes.
    ::fcntl(fds[1], F_SETFL, ::fcntl(fds[1], F_GETFL) | O_NONBLOCK);
    pipe_read = fds[0];
    pipe_write = fds[1];
}

} // namespace

interrupted::interrupted(int sig)
    : std::runtime_error("interrupted (" + signal_name(sig) + ")"), signal(sig) {}

std::string signal_name(int sig) {
    switch (sig) {
    case SIGINT:
        return "SIGINT";
    case SIGTERM:
        return "SIGTERM";
    default:
        return "signal " + std::to_string(sig);
    }
}

void install_interrupt_handlers() {
    make_pipe();
    for (int sig : {SIGINT, SIGTERM}) {
        struct sigaction old {};
        if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        struct sigaction sa {};
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        // Restart interrupted system calls: the run checks the flag, library code (decoders,
        // file writes) must not see EINTR.
        sa.sa_flags = SA_RESTART;
        ::sigaction(sig, &sa, nullptr);
    }
}

int interrupt_signal() {
    return received.load();
}

void throw_if_interrupted() {
    if (const int sig = received.load()) throw interrupted(sig);
}

namespace detail {

int signal_pipe_read_end() {
    make_pipe();
    return pipe_read;
}

void wake_signal_pipe() {
    const char byte = 0;
    [[maybe_unused]] const ssize_t n = ::write(pipe_write, &byte, 1);
}

} // namespace detail

} // namespace lnt::cli
