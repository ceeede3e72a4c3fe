#include "sweep/sweep.hpp"

#include "cli/children.hpp"
#include "cli/interrupt.hpp"
#include "report/report.hpp"
#include "sweep/cache.hpp"
#include "sweep/campaign.hpp"
#include "sweep/pareto.hpp"
#include "sweep/plan.hpp"
#include "sweep/results.hpp"
#include "sweep/runner.hpp"
#include "sweep/slurm.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <sys/file.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace lnt::sweep {

const char* const usage_lines =
    R"(  lnt-sim sweep --variant VARIANT[,VARIANT...] [--grid KEY=A,B,...]...
                [--random N [--seed S] --range KEY=LO:HI...] [--input SRC] [--frames N]
                [-j N | --backend slurm [--points-per-task N] [--slurm-opt OPT]...]
                [--pareto [max:]COLUMN,[max:]COLUMN...] --out DIR
  lnt-sim sweep --variant VARIANT[,VARIANT...] --campaign N --targets MEMORY[,MEMORY...]
                [--seed S] [--input SRC] [--frames N]
                [-j N | --backend slurm [--points-per-task N] [--slurm-opt OPT]...] --out DIR
)";

// In the layout of CLI11's help of the other commands (src/cli/main.cpp).
const char* const help_text =
    R"(Runs simulated variants over a plan of parameter values, each point in a process of its own, cached and resumable.
Usage: lnt-sim sweep [OPTIONS]

Options:
  -h,--help               print this help and exit
  --variant V[,V...]      the simulated variants each point of the plan runs (required; below)
  --grid KEY=A,B,...      a dimension: the values of a parameter (repeatable; KEY1,KEY2=... ties
                          keys, input=SRC,SRC sweeps the input)
  --random N              N points drawn from the --range parameters
  --seed S                the seed of --random's draws or --campaign's upsets (default 1)
  --range KEY=LO:HI       a parameter --random draws uniformly (repeatable; whole numbers for an
                          int one)
  --input SRC             images (a directory), a video, an image or synthetic[:SEED] (the default)
  --frames N              at most N frames of the input a point (a campaign's default: 2)
  -j N                    N points' processes at once (default: the CPUs; local backend)
  --backend KIND          local (the default: processes of this machine) or slurm (a job array)
  --points-per-task N     with --backend slurm: the points a Slurm task runs (default: spread)
  --slurm-opt OPT         with --backend slurm: one more sbatch argument (repeatable)
  --pareto OBJ,OBJ...     mark the points no other beats in these results.csv columns (each
                          minimised unless max:COLUMN)
  --campaign N            N single-bit upsets a variant in the --targets memories (below)
  --targets MEM[,MEM...]  the memories a campaign's upsets hit (lnt-sim map names them)
  --out DIR               the sweep's directory: results, cache/, work/ (required; a rerun
                          resumes)


Points: each variant x the grids' cross product (the last --grid varying fastest) x
the --random draws; a key a variant does not have is left out of its points. Every
swept value is checked against its parameter's type and range (lnt-sim params) before
any point runs.
Exit codes: 0 every point ran, 1 a point failed (its error is in DIR/results.csv) or
the sweep could not run, 2 bad input (nothing run, DIR not made).
)";

namespace {

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// `lnt-sim params` lines: "KEY = VALUE  (TYPE [RANGE], default D, from ORIGIN)  DESCRIPTION".
declared_params read_listing(const std::string& text) {
    declared_params d;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        const std::size_t eq = line.find(" = "), open = line.find("  (", eq + 3);
        if (eq == std::string::npos || open == std::string::npos)
            throw std::runtime_error("lnt-sim params printed a line it should not: " + line);
        const std::size_t type_end = line.find_first_of(" ,)", open + 3);
        const std::size_t range_end = line.find(", default ", type_end);
        param_decl decl{line.substr(open + 3, type_end - open - 3)};
        if (line[type_end] == ' ' && range_end != std::string::npos)
            decl.range = line.substr(type_end + 1, range_end - type_end - 1);
        d[line.substr(0, eq)] = decl;
    }
    return d;
}

std::string duration_text(double s) {
    const long t = long(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
    else if (t >= 60)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%lds", t);
    return buf;
}

// On a terminal (stderr): points done and failed, the processes running and the time left at
// the rate of the points run so far (points found in the cache cost nothing).
class progress_bar {
  public:
    explicit progress_bar(std::size_t total)
        : total_(total), tty_(isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}
    ~progress_bar() {
        if (tty_ && shown_) std::fputs("\r\033[K", stderr);
    }
    void show(std::size_t done, std::size_t failed, std::size_t ran, std::size_t running) {
        if (!tty_) return;
        shown_ = true;
        const std::size_t finished = done + failed, width = 30;
        const std::size_t filled = total_ ? finished * width / total_ : width;
        std::string bar(filled, '#');
        bar.resize(width, '.');
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        std::string eta = "ETA -";
        if (ran) eta = "ETA " + duration_text(elapsed / double(ran) * double(total_ - finished));
        std::fprintf(stderr, "\r\033[K  sweep [%s] %zu/%zu done, %zu failed, %zu running, %s",
                     bar.c_str(), done, total_, failed, running, eta.c_str());
    }

  private:
    std::size_t total_;
    bool tty_, shown_ = false;
    std::chrono::steady_clock::time_point start_;
};

// DIR, held for this sweep alone: two sweeps writing one cache and one work directory would
// run each other's points twice and remove each other's files.
class locked_dir {
  public:
    explicit locked_dir(const std::string& dir) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (!fs::is_directory(dir))
            throw std::runtime_error("--out " + dir + ": cannot create the directory");
        const std::string lock = dir + "/.lock";
        fd_ = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw std::runtime_error(lock + ": cannot open (" + std::strerror(errno) + ")");
        if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            ::close(fd_);
            throw std::runtime_error("--out " + dir + ": another sweep is using it");
        }
    }
    ~locked_dir() { ::close(fd_); }
    locked_dir(const locked_dir&) = delete;
    locked_dir& operator=(const locked_dir&) = delete;

  private:
    int fd_ = -1;
};

// A directory of its own under the system's temporary directory, removed with what is in it.
class scratch_dir {
  public:
    scratch_dir() {
        std::string t = (fs::temp_directory_path() / "lnt-sim-sweep-XXXXXX").string();
        if (!mkdtemp(t.data())) throw std::runtime_error(t + ": cannot create");
        path_ = t;
    }
    ~scratch_dir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    scratch_dir(const scratch_dir&) = delete;
    scratch_dir& operator=(const scratch_dir&) = delete;
    const std::string& path() const { return path_; }

  private:
    std::string path_;
};

class sweep_run {
  public:
    explicit sweep_run(const sweep_options& o)
        : o_(o), work_(o.out + "/work"), context_{o.input, input_identities(o), o.frames,
                                                  binary_version()},
          jobs_(o.jobs ? o.jobs : cli::available_cpus()), pool_(jobs_) {}

    int run() {
        if (o_.campaign) return run_campaign();
        const auto start = std::chrono::steady_clock::now();
        learn_variants();
        points_ = expand(o_, declared_);
        if (on_slurm()) check_slurm_clients();
        open_out();
        results_.resize(points_.size());
        for (std::size_t i = 0; i < points_.size(); ++i) results_[i].where = points_[i];
        if (!run_points_from(0)) return interrupted();
        fs::remove_all(work_);

        const std::vector<std::optional<bool>> marks = pareto_marks(results_, o_.pareto);
        report::write_text_atomic(o_.out + "/results.csv", results_csv(o_, results_, marks));
        report::write_text_atomic(o_.out + "/results.jsonl", results_jsonl(results_, marks));
        std::string variants;
        for (const std::string& v : o_.variants) variants += (variants.empty() ? "" : ", ") + v;
        std::printf("lnt-sim sweep: %zu point%s of %s: %zu run, %zu from the cache, %zu failed; "
                    "%.1f s, %s\n",
                    points_.size(), points_.size() == 1 ? "" : "s", variants.c_str(), ran_,
                    from_cache_, failed_,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                    where_.c_str());
        if (!o_.pareto.empty()) {
            std::size_t front = 0, compared = 0;
            for (const std::optional<bool>& m : marks) compared += bool(m), front += m && *m;
            std::string objectives;
            for (const objective& ob : o_.pareto)
                objectives += (objectives.empty() ? "" : ", ") +
                              std::string(ob.maximise ? "max " : "min ") + ob.column;
            std::printf("  pareto (%s): %zu non-dominated of %zu points\n", objectives.c_str(),
                        front, compared);
        }
        std::printf("  output: %s/results.csv, results.jsonl\n", o_.out.c_str());
        std::fflush(stdout);
        if (!failed_) return 0;
        std::fprintf(stderr,
                     "lnt-sim: %zu of %zu points failed (their errors are in %s/results.csv)\n",
                     failed_, points_.size(), o_.out.c_str());
        return 1;
    }

  private:
    // The input is good: DIR is made (not before, so that bad input leaves nothing) and
    // cleared of what a sweep killed outright left (its cache entries are whole: rename).
    void open_out() {
        lock_.emplace(o_.out);
        cache_.emplace(o_.out + "/cache");
        fs::remove_all(work_);
        fs::create_directories(work_);
    }

    // What `lnt-sim COMMAND --variant V` prints for each variant (`what` it lists, for errors).
    std::map<std::string, std::string> ask_each_variant(const char* command, const char* what) {
        const scratch_dir tmp;
        std::map<std::string, std::string> printed;
        std::size_t next = 0;
        while (next < o_.variants.size() || pool_.running()) {
            while (next < o_.variants.size() && !pool_.full()) {
                pool_.start(next, {{command, "--variant", o_.variants[next]},
                                   tmp.path() + "/" + std::to_string(next) + ".stdout",
                                   tmp.path() + "/" + std::to_string(next) + ".stderr"});
                ++next;
            }
            const std::optional<process_end> e = pool_.wait_one();
            if (!e) cli::throw_if_interrupted();
            const std::string& v = o_.variants[e->tag];
            const std::string out = tmp.path() + "/" + std::to_string(e->tag);
            if (e->signal || e->exit_code != 0) {
                const std::string why = first_error_line(out + ".stderr");
                // Exit 2 is lnt-sim's usage error: an unknown variant. The child's list is of
                // what its command takes (golden, all): the sweep's suggestion alone is kept.
                if (e->exit_code == 2) {
                    const std::size_t meant = why.find("; did you mean");
                    throw usage_error("--variant " + v +
                                      ": not a simulated variant of this build (lnt-sim help "
                                      "lists them)" +
                                      (meant == std::string::npos ? "" : why.substr(meant)));
                }
                throw std::runtime_error("--variant " + v + ": its " + what +
                                         " could not be listed (" +
                                         how_it_ended(*e, out + ".stderr") + ")");
            }
            printed[v] = read_text(out + ".stdout");
        }
        return printed;
    }

    // Each variant's parameters and their types, from `lnt-sim params --variant V`: what the
    // swept keys are checked against before any point runs.
    void learn_variants() {
        for (const auto& [v, listing] : ask_each_variant("params", "parameters"))
            declared_[v] = read_listing(listing);
    }

    void fail(std::size_t i, const std::string& why) {
        results_[i].ok = false;
        results_[i].error = why;
        ++failed_;
    }

    void succeed(std::size_t i, const point_outcome& o) {
        results_[i].ok = true;
        results_[i].exit_code = o.value.at("exit_code").get<int>();
        results_[i].summary = o.value.at("summary");
        results_[i].key_hash = o.key_hash;
        ++done_;
    }

    void record(std::size_t i, const point_outcome& o) {
        if (o.ok)
            succeed(i, o);
        else
            fail(i, o.error);
    }

    void take(std::size_t i) {
        if (const std::optional<point_outcome> hit = find_cached(*cache_, context_, points_[i])) {
            succeed(i, *hit);
            ++from_cache_;
            return;
        }
        pool_.start(i, run_spec(context_, points_[i], work_path(i)));
    }

    std::string work_path(std::size_t i) const { return work_ + "/point-" + std::to_string(i); }

    void run_ended(const process_end& e) {
        ++ran_;
        record(e.tag, record_run(*cache_, context_, points_[e.tag], e, work_path(e.tag)));
    }

    // Runs every point from `first` on not in the cache; false when a signal stopped it (the
    // running points then killed and reaped, the finished ones in the cache).
    bool run_points(std::size_t first = 0) {
        progress_bar progress(points_.size());
        for (std::size_t next = first;;) {
            if (cli::interrupt_signal()) return false;
            while (!pool_.full() && next < points_.size()) take(next++);
            progress.show(done_, failed_, ran_, pool_.running());
            if (!pool_.running()) return true;
            const std::optional<process_end> e = pool_.wait_one();
            if (!e) return false;
            run_ended(*e);
        }
    }

    bool on_slurm() const { return o_.backend == sweep_options::backend_kind::slurm; }

    // --backend slurm: the points not in the cache run as one Slurm job array (slurm.hpp),
    // whose tasks store their results in DIR/cache as run_ended does; they are read from there.
    bool run_points_on_slurm(std::size_t first = 0) {
        std::vector<std::size_t> todo;
        for (std::size_t i = first; i < points_.size(); ++i)
            if (const std::optional<point_outcome> hit =
                    find_cached(*cache_, context_, points_[i])) {
                succeed(i, *hit);
                ++from_cache_;
            } else
                todo.push_back(i);
        where_ = "nothing to run on Slurm";
        if (todo.empty()) return true;
        progress_bar progress(points_.size());
        const slurm_run r = run_on_slurm(o_, context_, *cache_, points_, todo,
                                         [&](std::size_t n, std::size_t f, std::size_t running) {
                                             progress.show(done_ + n - f, failed_ + f, n, running);
                                         });
        for (std::size_t k = 0; k < todo.size(); ++k)
            if (r.outcomes[k].ok || !r.outcomes[k].error.empty()) {
                ++ran_;
                record(todo[k], r.outcomes[k]);
            }
        where_ = "on Slurm (job " + r.job_id + ", " + std::to_string(r.tasks) + " task" +
                 (r.tasks == 1 ? "" : "s") + " of up to " + std::to_string(r.points_per_task) +
                 " point" + (r.points_per_task == 1 ? "" : "s") + ")";
        return !r.interrupted;
    }

    // The points from `first` on, on the backend asked for.
    bool run_points_from(std::size_t first) {
        return on_slurm() ? run_points_on_slurm(first) : run_points(first);
    }

    // --- a soft-error campaign (campaign.hpp) --------------------------------------------------

    // Each variant's target memories from `lnt-sim map --variant V`, checked before any point.
    void learn_targets() {
        const std::map<std::string, std::string> maps = ask_each_variant("map", "memories");
        for (const std::string& v : o_.variants)
            targets_[v] = resolve_targets(o_.targets, o_.variants, v, read_memories(maps.at(v)));
    }

    void add_points(const std::vector<point>& more) {
        for (const point& p : more) {
            points_.push_back(p);
            results_.emplace_back();
            results_.back().where = p;
        }
    }

    // Each variant's fault-free run (a point like the others, cached), whose length in PU
    // cycles bounds its upsets' cycles; then the upsets, one point each.
    int run_campaign() {
        const auto start = std::chrono::steady_clock::now();
        learn_targets();
        if (on_slurm()) check_slurm_clients();
        open_out();
        std::vector<point> references;
        for (const std::string& v : o_.variants) references.push_back({v, {}});
        add_points(references);
        if (!run_points_from(0)) return interrupted();
        std::vector<point> upsets;
        std::vector<std::string> memories; // each upset's
        std::string lengths;
        for (std::size_t i = 0; i < references.size(); ++i) {
            const std::string& v = o_.variants[i];
            if (!results_[i].ok)
                throw std::runtime_error(v +
                                         "'s fault-free run, which the campaign draws its "
                                         "cycles from, failed: " +
                                         results_[i].error);
            const uint64_t cycles = results_[i].summary.value("end_cycle", uint64_t(0));
            if (!cycles) throw std::runtime_error(v + "'s fault-free run reports no end_cycle");
            for (const upset& u : draw_upsets(o_.seed, v, targets_.at(v), cycles, o_.campaign)) {
                upsets.push_back({v, {}, "", inject_spec(u)});
                memories.push_back(u.memory);
            }
            lengths += (lengths.empty() ? "" : ", ") + v + " " + std::to_string(cycles);
        }
        add_points(upsets);
        if (!run_points_from(references.size())) return interrupted();
        fs::remove_all(work_);

        std::vector<upset_outcome> outcomes;
        for (std::size_t i = 0; i < upsets.size(); ++i) {
            const point_result& r = results_[references.size() + i];
            upset_outcome u{r.where.variant, memories[i], "failed"};
            if (r.ok) {
                u.outcome = r.summary.value("outcome", std::string());
                const nlohmann::json& f = r.summary.at("faults");
                u.fired = f.size() == 1 && f[0].value("fired", false);
                u.wrong_mask_pixels = r.summary.value("wrong_mask_pixels", uint64_t(0));
            }
            outcomes.push_back(u);
        }
        std::string what = "Soft-error campaign: " + std::to_string(o_.campaign) +
                           " single-bit upsets a variant (seed " + std::to_string(o_.seed) +
                           ") on " + o_.input + ", " + std::to_string(o_.frames) + " frame" +
                           (o_.frames == 1 ? "" : "s") + " a run; targets:";
        for (const std::string& v : o_.variants) {
            std::string names;
            for (const target_memory& t : targets_.at(v))
                names += (names.empty() ? "" : ", ") + t.name;
            what += " " + names + ";";
        }
        what.back() = '.';
        what += " Fault-free runs (PU cycles, the upsets' range): " + lengths + ".";
        const std::vector<campaign_row> rows = tabulate(o_.variants, targets_, outcomes);
        const std::string md = campaign_md(rows, what);
        report::write_text_atomic(o_.out + "/results.csv", results_csv(o_, results_, {}));
        report::write_text_atomic(o_.out + "/results.jsonl", results_jsonl(results_, {}));
        report::write_text_atomic(o_.out + "/campaign.csv", campaign_csv(rows));
        report::write_text_atomic(o_.out + "/campaign.md", md);

        std::string variants;
        for (const std::string& v : o_.variants) variants += (variants.empty() ? "" : ", ") + v;
        std::printf("lnt-sim sweep: campaign of %d upsets a variant on %s: %zu points (%zu "
                    "fault-free): %zu run, %zu from the cache, %zu failed; %.1f s, %s\n\n",
                    o_.campaign, variants.c_str(), points_.size(), references.size(), ran_,
                    from_cache_, failed_,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                    where_.c_str());
        std::fputs(md.c_str(), stdout);
        std::printf("\n  output: %s/campaign.csv, campaign.md, results.csv, results.jsonl\n",
                    o_.out.c_str());
        std::fflush(stdout);
        if (!failed_) return 0;
        std::fprintf(stderr,
                     "lnt-sim: %zu of %zu points failed (their errors are in %s/results.csv)\n",
                     failed_, points_.size(), o_.out.c_str());
        return 1;
    }

    int interrupted() {
        pool_.kill_all();
        std::error_code ec;
        fs::remove_all(work_, ec);
        const int sig = cli::interrupt_signal();
        std::fflush(stdout);
        std::fprintf(stderr,
                     "lnt-sim: interrupted (%s): %zu of %zu points done, kept in %s/cache; the "
                     "same command resumes\n",
                     cli::signal_name(sig).c_str(), done_, points_.size(), o_.out.c_str());
        return 128 + sig;
    }

    const sweep_options& o_;
    std::string work_;
    run_context context_;
    int jobs_;
    std::optional<locked_dir> lock_;
    std::optional<result_cache> cache_;
    process_pool pool_; // after lock_: an error kills and reaps the points before DIR is let go
    std::map<std::string, declared_params> declared_;
    std::map<std::string, std::vector<target_memory>> targets_; // a campaign's, by variant
    std::vector<point> points_;
    std::vector<point_result> results_;
    std::size_t done_ = 0, failed_ = 0, ran_ = 0, from_cache_ = 0;
    std::string where_ = std::to_string(jobs_) + " at a time"; // how the points ran
};

} // namespace

int sweep_command(const std::vector<std::string>& args) {
    // An array task of --backend slurm, started by Slurm on a node (not for users).
    if (!args.empty() && args[0] == "--slurm-task") return slurm_task_command(args);
    try {
        const sweep_options o = parse_options(args);
        if (o.help) {
            std::fputs(help_text, stdout);
            return 0;
        }
        sweep_run s(o);
        return s.run();
    } catch (const usage_error& e) {
        std::fprintf(stderr, "lnt-sim: error: %s\nusage:\n%s", e.what(), usage_lines);
        return 2;
    } catch (const std::exception& e) {
        if (const int sig = cli::interrupt_signal()) {
            std::fprintf(stderr, "lnt-sim: interrupted (%s) before any point ran\n",
                         cli::signal_name(sig).c_str());
            return 128 + sig;
        }
        std::fprintf(stderr, "lnt-sim: error: %s\n", e.what());
        return 1;
    }
}

} // namespace lnt::sweep
