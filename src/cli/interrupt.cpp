#include "cli/interrupt.hpp"

#include <systemc>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <thread>
#include <unistd.h>

namespace lnt::cli {
namespace {

// Written by the handler, read by any thread: a lock-free atomic is async-signal-safe.
std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free);
// The self-pipe: the handler writes a byte a signal; a simulation_interrupter's thread reads.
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

// The one primitive channel lnt-sim adds to a simulation: its update (in the kernel's update
// phase, on the simulation's thread) stops the simulation.
struct stop_channel : sc_core::sc_prim_channel {
    stop_channel() : sc_core::sc_prim_channel("lnt_sim_interrupt") {}
    void update() override {
        if (stopped_) return; // a second sc_stop is a SystemC warning
        stopped_ = true;
        sc_core::sc_stop();
    }
    bool stopped_ = false;
};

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

struct simulation_interrupter::impl {
    stop_channel channel;
    std::atomic<bool> quit{false};
    std::thread watcher;
};

simulation_interrupter::simulation_interrupter() {
    make_pipe();
    // sc_stop() makes the kernel report "Simulation stopped by user." as an info on stdout.
    sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                            sc_core::SC_DO_NOTHING);
    impl_ = std::make_unique<impl>();
    impl* p = impl_.get();
    p->watcher = std::thread([p] {
        for (;;) {
            char byte;
            const ssize_t n = ::read(pipe_read, &byte, 1);
            if (n < 0 && errno == EINTR) continue;
            if (p->quit.load() || n <= 0) return;
            if (received.load()) {
                p->channel.async_request_update(); // once is enough: the stop is for good
                return;
            }
        }
    });
}

simulation_interrupter::~simulation_interrupter() {
    if (impl_->watcher.joinable()) {
        impl_->quit.store(true);
        const char byte = 0;
        [[maybe_unused]] const ssize_t n = ::write(pipe_write, &byte, 1); // wakes the watcher
        impl_->watcher.join();
    }
}

} // namespace lnt::cli
