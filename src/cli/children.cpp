#include "cli/children.hpp"

#include "cli/interrupt.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sched.h>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace lnt::cli {
namespace {

int open_for_child(const std::string& path, int flags) {
    const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
    return fd;
}

} // namespace

std::string first_error_line(const std::string& path) {
    std::ifstream in(path);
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

pid_t spawn_self(const std::vector<std::string>& args, const std::string& stdout_path,
                 const std::string& stderr_path, const std::string& what) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int in = open_for_child("/dev/null", O_RDONLY);
    const int out = open_for_child(stdout_path, O_WRONLY | O_CREAT | O_TRUNC);
    const int err = open_for_child(stderr_path, O_WRONLY | O_CREAT | O_TRUNC);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec. A child must not outlive us
        // (killed with SIGKILL, the parent cannot kill its children itself).
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
        dup2(in, STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        execv("/proc/self/exe", argv.data());
        static const char msg[] = "lnt-sim: error: cannot execute /proc/self/exe\n";
        [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
        _exit(127);
    }
    const int fork_errno = errno;
    ::close(in);
    ::close(out);
    ::close(err);
    if (pid < 0)
        throw std::runtime_error("cannot start the process for " + what + " (" +
                                 std::strerror(fork_errno) + ")");
    return pid;
}

int available_cpus() {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? int(n) : 1;
}

child_pool::child_pool(std::vector<child_spec> specs, int jobs, std::vector<int> ok_codes)
    : specs_(std::move(specs)), jobs_(std::max(1, jobs)), ok_codes_(std::move(ok_codes)),
      results_(specs_.size()), pids_(specs_.size(), 0), ended_(specs_.size(), false),
      killed_(specs_.size(), false) {}

child_pool::~child_pool() {
    kill_all();
}

void child_pool::start(std::size_t i) {
    const child_spec& spec = specs_[i];
    pids_[i] = spawn_self(spec.argv, spec.stdout_path, spec.stderr_path, spec.name);
}

std::vector<std::string> child_pool::running() const {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < specs_.size(); ++i)
        if (pids_[i] != 0) names.push_back(specs_[i].name);
    return names;
}

bool child_pool::reap(bool block) {
    for (;;) {
        bool any = false;
        for (std::size_t i = 0; i < specs_.size(); ++i) {
            if (pids_[i] == 0) continue;
            int status = 0;
            const pid_t r = waitpid(pids_[i], &status, WNOHANG);
            if (r == 0 || (r < 0 && errno == EINTR)) continue;
            pids_[i] = 0;
            ended_[i] = true;
            any = true;
            if (r < 0) { // not our child any more: cannot happen, but must not hang
                results_[i].exit_code = 127;
                continue;
            }
            if (WIFEXITED(status)) results_[i].exit_code = WEXITSTATUS(status);
            if (WIFSIGNALED(status)) results_[i].signal = WTERMSIG(status);
        }
        if (any || !block) return any;
        throw_if_interrupted(); // the destructor kills and reaps the children
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

void child_pool::kill_all() {
    for (std::size_t i = 0; i < specs_.size(); ++i)
        if (pids_[i] != 0) {
            ::kill(pids_[i], SIGKILL); // only processes this pool started, by their id
            killed_[i] = true;
        }
    for (std::size_t i = 0; i < specs_.size(); ++i)
        if (pids_[i] != 0) {
            int status = 0;
            while (waitpid(pids_[i], &status, 0) < 0 && errno == EINTR) {
            }
            pids_[i] = 0;
            ended_[i] = true;
        }
    next_ = specs_.size(); // start nothing more
}

void child_pool::fail() {
    kill_all();
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        const child_result& r = results_[i];
        if (!ended_[i] || killed_[i]) continue;
        const bool ok = r.signal == 0 && std::find(ok_codes_.begin(), ok_codes_.end(),
                                                   r.exit_code) != ok_codes_.end();
        if (ok) continue;
        const std::string status = r.signal ? "killed by signal " + std::to_string(r.signal) +
                                                  " (" + std::string(strsignal(r.signal)) + ")"
                                            : "exit " + std::to_string(r.exit_code);
        throw std::runtime_error(specs_[i].name + " failed in its process (" + status +
                                 "): " + first_error_line(specs_[i].stderr_path));
    }
    throw std::logic_error("child_pool: a child failed but none is named");
}

void child_pool::poll() {
    // An interrupted run kills its children (the destructor, as the exception unwinds) before
    // it looks at how they ended: a terminal's SIGINT reaches them too, and their exit 130 is
    // not their failure.
    throw_if_interrupted();
    for (;;) {
        reap(false);
        for (std::size_t i = 0; i < specs_.size(); ++i) {
            if (!ended_[i] || killed_[i]) continue;
            const child_result& r = results_[i];
            if (r.signal ||
                std::find(ok_codes_.begin(), ok_codes_.end(), r.exit_code) == ok_codes_.end())
                fail();
        }
        if (next_ >= specs_.size() || running().size() >= std::size_t(jobs_)) return;
        start(next_++);
    }
}

void child_pool::wait(const std::function<void()>& progress) {
    poll();
    while (!running().empty()) {
        if (reap(true) && progress) progress();
        poll();
    }
}

} // namespace lnt::cli
