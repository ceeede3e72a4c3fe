#include "sweep/runner.hpp"

#include "cli/children.hpp"
#include "cli/interrupt.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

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

std::string how_it_ended(const process_end& e, const std::string& stderr_path) {
    if (e.signal)
        return "killed by signal " + std::to_string(e.signal) + " (" + strsignal(e.signal) + ")";
    return "exit " + std::to_string(e.exit_code) + ": " + first_error_line(stderr_path);
}

std::map<std::string, std::string> input_identities(const sweep_options& o) {
    std::vector<std::string> sources = {o.input};
    for (const grid_axis& g : o.grid)
        if (g.key == input_axis) sources = g.values;
    std::map<std::string, std::string> identities;
    for (const std::string& s : sources) identities[s] = input_identity(s);
    return identities;
}

std::string params_key(const run_context& c, const point& p) {
    nlohmann::json sets = nlohmann::json::object();
    for (const auto& [k, v] : p.sets) sets[k] = v;
    return canonical({{"variant", p.variant}, {"set", sets}, {"version", c.version}});
}

std::string result_key(const run_context& c, const point& p, const nlohmann::json& effective) {
    nlohmann::json d = {{"variant", p.variant},
                        {"parameters", effective},
                        {"input", c.input_identities.at(c.input_of(p))},
                        {"frames", c.frames ? nlohmann::json(c.frames) : nlohmann::json("all")},
                        {"version", c.version}};
    // A campaign's upset: only then, so that a sweep's points keep their keys.
    if (!p.inject.empty()) d["inject"] = p.inject;
    return canonical(d);
}

// A point's effective parameters are known once it ran (its summary lists them): then its
// (variant, --set) names them in the cache, and a later sweep finds its result without
// starting a process. A point not seen before runs: asking `lnt-sim params` first would cost a
// process (half a second) a point to spare only points spelt differently that mean the same.
std::optional<point_outcome> find_cached(const result_cache& cache, const run_context& c,
                                         const point& p) {
    const std::optional<nlohmann::json> effective = cache.find("params", params_key(c, p));
    if (!effective) return std::nullopt;
    const std::string key = result_key(c, p, *effective);
    const std::optional<nlohmann::json> hit = cache.find("result", key);
    if (!hit) return std::nullopt;
    point_outcome o;
    o.ok = true;
    o.value = *hit;
    o.key_hash = hex(stable_hash(key));
    return o;
}

process_spec run_spec(const run_context& c, const point& p, const std::string& base) {
    std::vector<std::string> args = {"run", "--variant", p.variant, "--input", c.input_of(p)};
    if (c.frames) args.insert(args.end(), {"--frames", std::to_string(c.frames)});
    for (const auto& [k, v] : p.sets) args.insert(args.end(), {"--set", k + "=" + v});
    if (!p.inject.empty()) args.insert(args.end(), {"--inject", p.inject});
    args.insert(args.end(), {"--out", base});
    return {args, base + ".stdout", base + ".stderr"};
}

point_outcome record_run(const result_cache& cache, const run_context& c, const point& p,
                         const process_end& e, const std::string& base) {
    point_outcome o;
    // 0: every output identical to golden; 3: one differs; 4: a unit detected an error or the
    // run hung. Each is a result of the point, its summary written.
    if (e.signal || (e.exit_code != 0 && e.exit_code != 3 && e.exit_code != 4))
        o.error = "lnt-sim run: " + how_it_ended(e, base + ".stderr");
    else {
        std::ifstream in(base + "/summary.json", std::ios::binary);
        const nlohmann::json s = nlohmann::json::parse(
            std::string(std::istreambuf_iterator<char>(in), {}), nullptr, false);
        if (s.is_discarded() || !s.contains("variants") || s["variants"].size() != 1 ||
            !s["run"].contains("parameter_values"))
            o.error = "lnt-sim run left no summary of one variant with its parameters";
        else {
            const nlohmann::json& effective = s["run"]["parameter_values"];
            const std::string key = result_key(c, p, effective);
            nlohmann::json summary = s["variants"][0];
            // How long the simulation took on this machine: not a result of the point (a rerun
            // or another -j would write other results).
            summary.erase("simulation_wall_s");
            o.value = {{"exit_code", e.exit_code}, {"summary", summary}};
            // Its name first: a result file then always has one, so a sweep killed between the
            // two leaves a name for no result (that point runs again), never a result no later
            // sweep can find.
            cache.store("params", params_key(c, p), effective);
            cache.store("result", key, o.value);
            o.key_hash = hex(stable_hash(key));
            o.ok = true;
        }
    }
    std::error_code ec;
    fs::remove_all(base, ec);
    for (const char* ext : {".stdout", ".stderr"}) fs::remove(base + ext, ec);
    return o;
}

} // namespace lnt::sweep
