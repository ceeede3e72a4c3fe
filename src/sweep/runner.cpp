#include "sweep/runner.hpp"

#include "cli/children.hpp"
#include "cli/interrupt.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace lnt::sweep {
process_pool::process_pool(int jobs) : jobs_(std::max(1, jobs)) {}

process_pool::~process_pool() {
    kill_all();
}

void process_pool::start(std::size_t tag, const process_spec& spec) {
    std::vector<std::string> argv = {"lnt-sim"};
    argv.insert(argv.end(), spec.args.begin(), spec.args.end());
    running_.push_back({cli::spawn_self(argv, spec.stdout_path, spec.stderr_path, "a point"), tag});
}

std::optional<process_end> process_pool::wait_one() {
    for (;;) {
        // A terminal's Ctrl-C reaches the children too: their exit 130 is the signal's doing,
        // not their point's failure, so the signal is looked at first.
        if (cli::interrupt_signal()) return std::nullopt;
        for (auto it = running_.begin(); it != running_.end(); ++it) {
            int status = 0;
            const pid_t r = waitpid(it->pid, &status, WNOHANG);
            if (r == 0 || (r < 0 && errno == EINTR)) continue;
            process_end e;
            e.tag = it->tag;
            if (r < 0)
                e.exit_code = 127; // not our child any more: cannot happen, but must not hang
            else if (WIFEXITED(status))
                e.exit_code = WEXITSTATUS(status);
            else if (WIFSIGNALED(status))
                e.signal = WTERMSIG(status);
            running_.erase(it);
            return e;
        }
        if (running_.empty()) throw std::logic_error("process_pool::wait_one: nothing runs");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

void process_pool::kill_all() {
    for (const child& c : running_) ::kill(c.pid, SIGKILL); // only this pool's, by their id
    for (const child& c : running_) {
        int status = 0;
        while (waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
        }
    }
    running_.clear();
}

} // namespace lnt::sweep
