#include "sweep/slurm.hpp"

#include "cli/interrupt.hpp"
#include "report/report.hpp"
#include "sweep/cache.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lnt::sweep {
namespace {

const char* const slurm_clients[] = {"sbatch", "squeue", "scancel", "sinfo"};

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string trimmed(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string task_file(const std::string& dir, std::size_t t) {
    return dir + "/task-" + std::to_string(t) + ".json";
}
std::string task_log(const std::string& dir, std::size_t t) {
    return dir + "/task-" + std::to_string(t) + ".log";
}
// Written by a task as its last act: it ended of itself (not cancelled, not killed).
std::string task_ended(const std::string& dir, std::size_t t) {
    return dir + "/task-" + std::to_string(t) + ".ended";
}
// Written by a task for each point it finished: empty when the result is in the cache, else
// why the point failed.
std::string point_ended(const std::string& dir, std::size_t i) {
    return dir + "/point-" + std::to_string(i) + ".ended";
}

// A Slurm command run to its end, stdin from /dev/null, its stdout and stderr in files.
process_end run_command(const std::vector<std::string>& args, const std::string& stdout_path,
                        const std::string& stderr_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int out = ::open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (in < 0 || out < 0 || err < 0)
        throw std::runtime_error(stdout_path + ": cannot write (" + std::strerror(errno) + ")");
    const pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        dup2(in, STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        execvp(argv[0], argv.data());
        _exit(127);
    }
    ::close(in);
    ::close(out);
    ::close(err);
    if (pid < 0)
        throw std::runtime_error(args[0] + ": cannot start (" + std::strerror(errno) + ")");
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    process_end e;
    if (WIFEXITED(status))
        e.exit_code = WEXITSTATUS(status);
    else
        e.signal = WTERMSIG(status);
    return e;
}

// The partition the job goes to: the one --slurm-opt names, else the cluster's default.
std::string named_partition(const std::vector<std::string>& sbatch_options) {
    std::string p;
    for (std::size_t i = 0; i < sbatch_options.size(); ++i) {
        const std::string& a = sbatch_options[i];
        if (a.rfind("--partition=", 0) == 0)
            p = a.substr(12);
        else if ((a == "--partition" || a == "-p") && i + 1 < sbatch_options.size())
            p = sbatch_options[++i];
        else if (a.rfind("-p", 0) == 0 && a.size() > 2 && a[2] != '-')
            p = a.substr(2);
    }
    return p;
}

// The CPUs of the partition the job goes to, from sinfo ("%P %C": name, then
// allocated/idle/other/total; the default partition's name ends in '*').
int partition_cpus(const std::string& dir, const std::vector<std::string>& sbatch_options) {
    const std::string wanted = named_partition(sbatch_options);
    const process_end e =
        run_command({"sinfo", "-h", "-o", "%P %C"}, dir + "/sinfo.out", dir + "/sinfo.err");
    if (e.signal || e.exit_code != 0)
        throw std::runtime_error("--backend slurm: sinfo failed (" +
                                 how_it_ended(e, dir + "/sinfo.err") +
                                 "): is Slurm's controller reachable (SLURM_CONF)?");
    std::istringstream lines(read_text(dir + "/sinfo.out"));
    for (std::string name, cpus; lines >> name >> cpus;) {
        const bool is_default = !name.empty() && name.back() == '*';
        if (is_default) name.pop_back();
        if (wanted.empty() ? !is_default : name != wanted) continue;
        const std::size_t slash = cpus.rfind('/');
        return std::max(1, std::atoi(cpus.c_str() + (slash == std::string::npos ? 0 : slash + 1)));
    }
    throw std::runtime_error(
        "--backend slurm: sinfo lists no " +
        (wanted.empty() ? std::string("default partition") : "partition '" + wanted + "'") +
        ": name one with --slurm-opt --partition=NAME, or give --points-per-task");
}

// The job's state from squeue: true while any of its tasks is pending or running (squeue
// lists only those; a job it no longer knows has ended too). A failing squeue (the
// controller busy) says nothing, so the job is taken as still there.
bool job_listed(const std::string& dir, const std::string& job_id) {
    const process_end e = run_command({"squeue", "-h", "-j", job_id, "-o", "%i"},
                                      dir + "/squeue.out", dir + "/squeue.err");
    if (e.signal) return true;
    if (e.exit_code != 0)
        return read_text(dir + "/squeue.err").find("Invalid job id") == std::string::npos;
    return !trimmed(read_text(dir + "/squeue.out")).empty();
}

// How far the array is, from the files its tasks leave: the points finished (their .ended
// files), how many of those failed, and the tasks running (started, a log made by Slurm, and
// not ended).
struct array_state {
    std::size_t finished = 0, failed = 0, tasks_running = 0;
};

array_state state_of(const std::string& dir) {
    array_state a;
    std::size_t started = 0, ended = 0;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string(), ext = e.path().extension();
        if (name.rfind("point-", 0) == 0 && ext == ".ended") {
            ++a.finished;
            a.failed += e.file_size(ec) > 0;
        } else if (name.rfind("task-", 0) == 0) {
            started += ext == ".log";
            ended += ext == ".ended";
        }
    }
    a.tasks_running = started > ended ? started - ended : 0;
    return a;
}

// Why a task stopped, from its log: Slurm's own line when it ended the task (a time limit, a
// cancellation: "slurmstepd-n12: error: *** JOB … CANCELLED AT … ***"), which says more than the
// task's "interrupted (SIGTERM)" before it; else the task's error line.
std::string task_log_reason(const std::string& log) {
    std::istringstream lines(read_text(log));
    for (std::string line; std::getline(lines, line);)
        if (line.rfind("slurmstepd", 0) == 0) return trimmed(line); // slurmstepd[-HOST]:
    return first_error_line(log);
}

void sleep_unless_interrupted(std::chrono::milliseconds d) {
    const auto until = std::chrono::steady_clock::now() + d;
    while (!cli::interrupt_signal() && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

} // namespace

void check_slurm_clients() {
    const char* path = std::getenv("PATH");
    for (const char* name : slurm_clients) {
        bool found = false;
        std::istringstream dirs(path ? path : "");
        for (std::string d; !found && std::getline(dirs, d, ':');)
            found = !d.empty() && ::access((d + "/" + name).c_str(), X_OK) == 0;
        if (!found)
            throw std::runtime_error(std::string("--backend slurm: ") + name +
                                     " is not on PATH (Slurm's client commands are needed on "
                                     "the machine that runs the sweep; or use --backend local)");
    }
}

int default_points_per_task(std::size_t points, int partition_cpus) {
    const std::size_t by_cpus = std::size_t(4) * std::size_t(std::max(1, partition_cpus));
    const std::size_t max_tasks = 1000;
    const std::size_t per_task =
        std::max((points + by_cpus - 1) / by_cpus, (points + max_tasks - 1) / max_tasks);
    return int(std::max<std::size_t>(1, per_task));
}

slurm_run run_on_slurm(const sweep_options& o, const run_context& context,
                       const result_cache& cache, const std::vector<point>& points,
                       const std::vector<std::size_t>& todo, const slurm_progress& progress) {
    slurm_run r;
    r.outcomes.resize(todo.size());
    // Absolute paths: the tasks start on other machines, in whatever directory.
    const std::string out = fs::absolute(o.out).lexically_normal().string();
    const std::string dir = out + "/work/slurm";
    fs::create_directories(dir);
    const std::string binary = fs::read_symlink("/proc/self/exe").string();
    auto shared_path = [](const std::string& source) {
        return source.rfind("synthetic", 0) == 0 ? source
                                                 : fs::absolute(source).lexically_normal().string();
    };
    run_context task_context = context;
    task_context.input = shared_path(context.input);
    task_context.input_identities.clear();
    for (const auto& [source, identity] : context.input_identities)
        task_context.input_identities[shared_path(source)] = identity;

    r.points_per_task =
        o.points_per_task
            ? o.points_per_task
            : default_points_per_task(todo.size(), partition_cpus(dir, o.sbatch_options));
    const std::size_t per_task = std::size_t(r.points_per_task);
    r.tasks = (todo.size() + per_task - 1) / per_task;
    for (std::size_t t = 0; t < r.tasks; ++t) {
        nlohmann::json batch = nlohmann::json::array();
        for (std::size_t k = t * per_task; k < std::min(todo.size(), (t + 1) * per_task); ++k) {
            const point& p = points[todo[k]];
            nlohmann::json entry = {{"point", todo[k]}, {"variant", p.variant}, {"set", p.sets}};
            if (!p.input.empty()) entry["input"] = shared_path(p.input);
            if (!p.inject.empty()) entry["inject"] = p.inject;
            batch.push_back(entry);
        }
        const nlohmann::json task = {{"version", task_context.version},
                                     {"input", task_context.input},
                                     {"input_identities", task_context.input_identities},
                                     {"frames", task_context.frames},
                                     {"cache", out + "/cache"},
                                     {"points", batch}};
        report::write_text_atomic(task_file(dir, t), task.dump() + "\n");
    }
    const std::string script = dir + "/task.sh";
    report::write_text_atomic(script, "#!/bin/sh\n"
                                      "# lnt-sim sweep --backend slurm: array task N runs the "
                                      "points of task-N.json.\n"
                                      "exec " +
                                          shell_quote(binary) + " sweep --slurm-task " +
                                          shell_quote(dir) + " \"$SLURM_ARRAY_TASK_ID\"\n");

    std::vector<std::string> sbatch = {"sbatch", "--parsable", "--job-name=lnt-sim-sweep",
                                       "--array=0-" + std::to_string(r.tasks - 1),
                                       "--output=" + dir + "/task-%a.log"};
    sbatch.insert(sbatch.end(), o.sbatch_options.begin(), o.sbatch_options.end());
    sbatch.push_back(script);
    const process_end submitted = run_command(sbatch, dir + "/sbatch.out", dir + "/sbatch.err");
    r.job_id = trimmed(read_text(dir + "/sbatch.out"));
    r.job_id = r.job_id.substr(0, r.job_id.find(';')); // "ID;CLUSTER" on a federation
    if (r.job_id.empty()) { // else submitted, whatever else happened to sbatch
        if (cli::interrupt_signal()) {
            r.interrupted = true;
            return r;
        }
        throw std::runtime_error("--backend slurm: sbatch did not submit the array (" +
                                 how_it_ended(submitted, dir + "/sbatch.err") + ")");
    }

    // Done when every task says it ended, or when squeue no longer lists the job (a task
    // killed, by a time limit or a node's failure, says nothing).
    auto all_tasks_ended = [&] {
        for (std::size_t t = 0; t < r.tasks; ++t)
            if (!fs::exists(task_ended(dir, t))) return false;
        return true;
    };
    auto last_squeue = std::chrono::steady_clock::now();
    for (;;) {
        if (cli::interrupt_signal()) {
            r.interrupted = true;
            run_command({"scancel", r.job_id}, dir + "/scancel.out", dir + "/scancel.err");
            // Its tasks stop within Slurm's KillWait (30 s by default): wait for them, so that
            // none still writes into DIR once this sweep has let it go.
            const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(90);
            while (job_listed(dir, r.job_id) && std::chrono::steady_clock::now() < give_up)
                std::this_thread::sleep_for(std::chrono::milliseconds(500));
            break;
        }
        const array_state a = state_of(dir);
        progress(a.finished, a.failed, a.tasks_running);
        if (all_tasks_ended()) break;
        if (std::chrono::steady_clock::now() - last_squeue > std::chrono::seconds(5)) {
            last_squeue = std::chrono::steady_clock::now();
            if (!job_listed(dir, r.job_id)) break;
        }
        sleep_unless_interrupted(std::chrono::milliseconds(250));
    }

    for (std::size_t k = 0; k < todo.size(); ++k) {
        const std::size_t i = todo[k], t = k / per_task;
        point_outcome& outcome = r.outcomes[k];
        if (const std::optional<point_outcome> hit = find_cached(cache, context, points[i])) {
            outcome = *hit;
            continue;
        }
        if (r.interrupted) continue; // unfinished: the same command runs it again
        const std::string ended = point_ended(dir, i), log = task_log(dir, t);
        const std::string task = "task " + std::to_string(t) + " of Slurm job " + r.job_id;
        std::error_code ec;
        if (fs::exists(ended, ec))
            outcome.error = trimmed(read_text(ended));
        else if (!fs::exists(log, ec))
            outcome.error = task + " left no log: are " + out + " and " + binary +
                            " on a filesystem every node shares?";
        else if (trimmed(read_text(log)).empty())
            outcome.error = task + " ended before it ran this point, with nothing in its log";
        else
            outcome.error = task + " ended before it ran this point: " + task_log_reason(log);
        if (outcome.error.empty())
            outcome.error = task + " ran this point, but its result is not in " + out + "/cache";
    }
    return r;
}

int slurm_task_command(const std::vector<std::string>& args) {
    try {
        if (args.size() != 3) throw std::runtime_error("--slurm-task needs DIR and a task number");
        const std::string dir = args[1];
        const std::size_t t = std::stoul(args[2]);
        const nlohmann::json task =
            nlohmann::json::parse(read_text(task_file(dir, t)), nullptr, false);
        if (task.is_discarded() || !task.is_object())
            throw std::runtime_error(task_file(dir, t) + ": not a sweep task (cannot read it)");
        const run_context context{task.at("input"), task.at("input_identities"), task.at("frames"),
                                  task.at("version")};
        char host[256] = "this node";
        gethostname(host, sizeof host - 1);
        // A node that sees another binary, input or cache than the sweep that submitted the
        // task would store results no one finds, or wrong ones.
        const std::string shared = ": the lnt-sim binary, the input and the sweep's directory "
                                   "must be on a filesystem every node shares, unchanged while "
                                   "the sweep runs";
        if (binary_version() != context.version)
            throw std::runtime_error("the lnt-sim on " + std::string(host) + " (" +
                                     fs::read_symlink("/proc/self/exe").string() +
                                     ") is not the one that submitted the sweep" + shared);
        for (const auto& [source, identity] : context.input_identities)
            if (input_identity(source) != identity)
                throw std::runtime_error("the input " + source + " on " + host +
                                         " is not what the sweep that submitted it read" + shared);
        const std::string cache_dir = task.at("cache");
        if (!fs::is_directory(cache_dir))
            throw std::runtime_error(cache_dir + ": not on " + std::string(host) + shared);
        const result_cache cache(cache_dir);

        std::vector<point> batch;
        std::vector<std::size_t> index;
        for (const nlohmann::json& p : task.at("points")) {
            batch.push_back({p.at("variant"), p.at("set"), p.value("input", std::string()),
                             p.value("inject", std::string())});
            index.push_back(p.at("point"));
        }
        // As many points at once as the CPUs Slurm gave the task (--cpus-per-task), else one.
        const char* cpus = std::getenv("SLURM_CPUS_PER_TASK");
        process_pool pool(cpus ? std::max(1, std::atoi(cpus)) : 1);
        std::size_t next = 0, failed = 0;
        auto base = [&](std::size_t k) { return dir + "/point-" + std::to_string(index[k]); };
        while (next < batch.size() || pool.running()) {
            while (next < batch.size() && !pool.full()) {
                pool.start(next, run_spec(context, batch[next], base(next)));
                ++next;
            }
            const std::optional<process_end> e = pool.wait_one();
            if (!e) cli::throw_if_interrupted();
            const point_outcome o = record_run(cache, context, batch[e->tag], *e, base(e->tag));
            failed += !o.ok;
            report::write_text_atomic(point_ended(dir, index[e->tag]), o.ok ? "" : o.error + "\n");
        }
        std::printf("lnt-sim sweep: task %zu on %s: %zu points, %zu failed\n", t, host,
                    batch.size(), failed);
        std::fflush(stdout);
        report::write_text_atomic(task_ended(dir, t), "");
        return 0;
    } catch (const std::exception& e) {
        if (const int sig = cli::interrupt_signal()) {
            std::fprintf(stderr, "lnt-sim: task interrupted (%s)\n", cli::signal_name(sig).c_str());
            return 128 + sig;
        }
        std::fprintf(stderr, "lnt-sim: error: %s\n", e.what());
        return 1;
    }
}

} // namespace lnt::sweep
