// simulation_interrupter: the one part of the signal handling that needs SystemC, kept apart
// (lnt_cli_simulation) so that the sweep, which only checks for signals, links without it.
#include "cli/interrupt.hpp"

#include <systemc>

#include <atomic>
#include <cerrno>
#include <thread>
#include <unistd.h>

namespace lnt::cli {
namespace {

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

struct simulation_interrupter::impl {
    stop_channel channel;
    std::atomic<bool> quit{false};
    std::thread watcher;
};

simulation_interrupter::simulation_interrupter() {
    const int pipe_read = detail::signal_pipe_read_end();
    // sc_stop() makes the kernel report "Simulation stopped by user." as an info on stdout.
    sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                            sc_core::SC_DO_NOTHING);
    impl_ = std::make_unique<impl>();
    impl* p = impl_.get();
    p->watcher = std::thread([p, pipe_read] {
        for (;;) {
            char byte;
            const ssize_t n = ::read(pipe_read, &byte, 1);
            if (n < 0 && errno == EINTR) continue;
            if (p->quit.load() || n <= 0) return;
            if (interrupt_signal()) {
                p->channel.async_request_update(); // once is enough: the stop is for good
                return;
            }
        }
    });
}

simulation_interrupter::~simulation_interrupter() {
    if (impl_->watcher.joinable()) {
        impl_->quit.store(true);
        detail::wake_signal_pipe();
        impl_->watcher.join();
    }
}

} // namespace lnt::cli
