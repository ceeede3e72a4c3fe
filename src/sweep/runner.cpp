#include "sweep/runner.hpp"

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
namespace {

int open_for_child(const std::string& path, int flags) {
    const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
    return fd;
}

} // namespace

std::string first_error_line(const std::string& stderr_path) {
    std::ifstream in(stderr_path);
    std::string line, first;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        if (first.empty()) first = line;
        if (line.rfind("lnt-sim: ", 0) != 0) continue;
        line.erase(0, 9);
        if (line.rfind("error: ", 0) == 0) line.erase(0, 7);
        return line;
    }
    return first.empty() ? "no error message" : first;
}

process_pool::process_pool(int jobs) : jobs_(std::max(1, jobs)) {}

process_pool::~process_pool() {
    kill_all();
}

void process_pool::start(std::size_t tag, const process_spec& spec) {
    std::vector<std::string> argv = {"lnt-sim"};
    argv.insert(argv.end(), spec.args.begin(), spec.args.end());
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const int in = open_for_child("/dev/null", O_RDONLY);
    const int out = open_for_child(spec.stdout_path, O_WRONLY | O_CREAT | O_TRUNC);
    const int err = open_for_child(spec.stderr_path, O_WRONLY | O_CREAT | O_TRUNC);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec. A child must not outlive the
        // sweep (killed with SIGKILL, it cannot kill them itself).
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
        dup2(in, STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        execv("/proc/self/exe", cargv.data());
        static const char msg[] = "lnt-sim: error: cannot execute /proc/self/exe\n";
        [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
        _exit(127);
    }
    const int fork_errno = errno;
    ::close(in);
    ::close(out);
    ::close(err);
    if (pid < 0)
        throw std::runtime_error(std::string("cannot start a process (") +
                                 std::strerror(fork_errno) + ")");
    running_.push_back({pid, tag});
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
