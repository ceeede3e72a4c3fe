// lnt-sim sweep as users run it: the real binary, 2-frame V1 points on the synthetic input,
// its exit code and output lines, DIR/results.csv and results.jsonl checked against each
// point's own `lnt-sim run`, the cache across reruns, a sweep killed and resumed.
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct temp_dir : lnt::test::temp_dir {
    temp_dir() : lnt::test::temp_dir("lnt_sweep") {}
};

using lnt::test::describe;
using lnt::test::lines_of;
using lnt::test::read_file;
using lnt::test::shell_quote;
using result = lnt::test::command_result;

result lnt_sim(const std::vector<std::string>& args) {
    return lnt::test::run_command(LNT_SIM_BINARY, args);
}

// A sweep of 2-frame V1 points on the synthetic input, `more` its plan and options.
result sweep(const std::string& out, const std::vector<std::string>& more) {
    std::vector<std::string> args = {"sweep",    "--variant", "v1",    "--input", "synthetic",
                                     "--frames", "2",         "--out", out};
    args.insert(args.end(), more.begin(), more.end());
    return lnt_sim(args);
}

// results.csv split into fields (the sweep quotes only error messages, which these tests read
// whole from results.jsonl).
struct csv_table {
    std::vector<std::string> header;
    std::vector<std::map<std::string, std::string>> rows;
};

csv_table read_csv(const std::string& path) {
    csv_table t;
    const std::vector<std::string> lines = lines_of(read_file(path));
    auto split = [](const std::string& line) {
        std::vector<std::string> f;
        std::string cur;
        bool quoted = false;
        for (std::size_t i = 0; i < line.size(); ++i) {
            const char c = line[i];
            if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"')
                cur += '"', ++i;
            else if (c == '"')
                quoted = !quoted;
            else if (c == ',' && !quoted)
                f.push_back(cur), cur.clear();
            else
                cur += c;
        }
        f.push_back(cur);
        return f;
    };
    if (lines.empty()) return t;
    t.header = split(lines[0]);
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const std::vector<std::string> f = split(lines[i]);
        std::map<std::string, std::string> row;
        for (std::size_t k = 0; k < t.header.size() && k < f.size(); ++k) row[t.header[k]] = f[k];
        EXPECT_EQ(f.size(), t.header.size()) << lines[i];
        t.rows.push_back(row);
    }
    return t;
}

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
    std::vector<nlohmann::json> v;
    for (const std::string& l : lines_of(read_file(path))) v.push_back(nlohmann::json::parse(l));
    return v;
}

// The files a point's result is kept in, with their contents and modification times (not
// the temporary files a result is written to before its rename, which come and go).
std::map<std::string, std::pair<std::string, fs::file_time_type>>
cache_files(const std::string& dir) {
    std::map<std::string, std::pair<std::string, fs::file_time_type>> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir + "/cache", ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("result-", 0) != 0 || name.size() < 5 ||
            name.compare(name.size() - 5, 5, ".json") != 0)
            continue;
        files[name] = {read_file(e.path().string()), fs::last_write_time(e.path(), ec)};
    }
    return files;
}

// A results.csv metric column's value in a variant's summary object, as the summary's JSON
// text: stages, the two latencies, the fps, the misses, and the dropped frames counted.
std::string summary_text(const nlohmann::json& v, const std::string& column) {
    if (column == "dropped_frames") return std::to_string(v.at("dropped_frames").size());
    if (column == "outcome") return v.at("outcome").get<std::string>();
    const auto dot = column.find('.');
    if (dot == std::string::npos) return v.at(column).dump();
    const std::string group = column.substr(0, dot), stat = column.substr(dot + 1);
    if (group == "processing_latency" || group == "frame_latency")
        return v.at(group).at(stat).dump();
    return v.at("stages").at(group).at(stat).dump();
}

const std::string grid_line = "4 points of v1";

} // namespace

// The grid's cross product, a row each point in order, and every number in a row exactly what
// that point's own `lnt-sim run` puts in its summary.json. The Pareto column is checked
// against the front computed here, pairwise, from the rows' own numbers.
TEST(Sweep, RowsAreThePointsOfTheGridWithTheirRunsNumbers) {
    const temp_dir dir;
    const result r = sweep(dir / "s", {"--grid", "v1.cdma.burst_beats=16,64", "--grid",
                                       "v1.ddr.read_latency_cycles=10,40", "-j", "2", "--pareto",
                                       "frame_latency.mean_us,max:achieved_fps"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_NE(r.out.find("lnt-sim sweep: " + grid_line + ": 4 run, 0 from the cache, 0 failed"),
              std::string::npos)
        << r.out;
    const csv_table t = read_csv(dir / "s/results.csv");
    ASSERT_EQ(t.rows.size(), 4u);
    const std::vector<std::pair<std::string, std::string>> grid = {
        {"16", "10"}, {"16", "40"}, {"64", "10"}, {"64", "40"}};
    for (std::size_t i = 0; i < grid.size(); ++i) {
        SCOPED_TRACE("point " + std::to_string(i));
        const auto& row = t.rows[i];
        EXPECT_EQ(row.at("variant"), "v1");
        EXPECT_EQ(row.at("v1.cdma.burst_beats"), grid[i].first);
        EXPECT_EQ(row.at("v1.ddr.read_latency_cycles"), grid[i].second);
        EXPECT_EQ(row.at("status"), "ok");
        const result own =
            lnt_sim({"run", "--variant", "v1", "--input", "synthetic", "--frames", "2", "--set",
                     "v1.cdma.burst_beats=" + grid[i].first, "--set",
                     "v1.ddr.read_latency_cycles=" + grid[i].second, "--out", dir / "own"});
        ASSERT_EQ(own.code, 0) << describe(own);
        const nlohmann::json v =
            nlohmann::json::parse(read_file(dir / "own/summary.json"))["variants"][0];
        EXPECT_EQ(row.at("exit_code"), "0");
        std::size_t compared = 0;
        for (const std::string& column : t.header) {
            if (column == "variant" || column == "status" || column == "exit_code" ||
                column == "pareto" || column == "error" || column.rfind("v1.", 0) == 0)
                continue;
            EXPECT_EQ(row.at(column), summary_text(v, column)) << column;
            ++compared;
        }
        // 4 counts and fps, the outcome, 2 latencies and 10 stages, 6 statistics each.
        EXPECT_EQ(compared, 5u + 12 * 6) << "a column missing";
        fs::remove_all(dir / "own");
    }
    // The swept values reached the points: the CDMA's burst length changes S1's transfers,
    // the DDR's latency every read.
    EXPECT_NE(t.rows[0].at("S1.mean_cycles"), t.rows[2].at("S1.mean_cycles"));
    EXPECT_NE(t.rows[0].at("S1.mean_cycles"), t.rows[1].at("S1.mean_cycles"));

    std::vector<std::pair<double, double>> objectives; // latency (min), fps (max)
    for (const auto& row : t.rows)
        objectives.emplace_back(std::stod(row.at("frame_latency.mean_us")),
                                std::stod(row.at("achieved_fps")));
    for (std::size_t i = 0; i < objectives.size(); ++i) {
        bool dominated = false;
        for (std::size_t j = 0; j < objectives.size(); ++j) {
            const auto& a = objectives[j];
            const auto& b = objectives[i];
            dominated = dominated || (a.first <= b.first && a.second >= b.second &&
                                      (a.first < b.first || a.second > b.second));
        }
        EXPECT_EQ(t.rows[i].at("pareto"), dominated ? "0" : "1") << "point " << i;
    }
    const std::vector<nlohmann::json> jsonl = read_jsonl(dir / "s/results.jsonl");
    ASSERT_EQ(jsonl.size(), 4u);
    for (std::size_t i = 0; i < jsonl.size(); ++i) {
        EXPECT_EQ(jsonl[i]["set"]["v1.cdma.burst_beats"], grid[i].first);
        EXPECT_EQ(jsonl[i]["summary"]["stages"]["S1"]["mean_cycles"].dump(),
                  t.rows[i].at("S1.mean_cycles"));
        EXPECT_EQ(jsonl[i]["pareto"], t.rows[i].at("pareto") == "1");
    }
}

// A rerun starts no run (every point is in the cache, its file untouched) and writes the same
// bytes; a sweep in a fresh directory with -j 1 writes them too.
TEST(Sweep, RerunUsesTheCacheAndJobsDoNotChangeResults) {
    const temp_dir dir;
    const std::vector<std::string> plan = {"--grid", "v1.cdma.burst_beats=8,32,128"};
    std::vector<std::string> j2 = plan, j1 = plan;
    j2.insert(j2.end(), {"-j", "2"});
    j1.insert(j1.end(), {"-j", "1"});
    const result first = sweep(dir / "a", j2);
    ASSERT_EQ(first.code, 0) << describe(first);
    EXPECT_NE(first.out.find("3 points of v1: 3 run, 0 from the cache, 0 failed"),
              std::string::npos)
        << first.out;
    const auto cached = cache_files(dir / "a");
    EXPECT_EQ(cached.size(), 3u);
    const std::string csv = read_file(dir / "a/results.csv");
    const std::string jsonl = read_file(dir / "a/results.jsonl");

    const result again = sweep(dir / "a", j2);
    ASSERT_EQ(again.code, 0) << describe(again);
    EXPECT_NE(again.out.find("3 points of v1: 0 run, 3 from the cache, 0 failed"),
              std::string::npos)
        << again.out;
    EXPECT_EQ(cache_files(dir / "a"), cached);
    EXPECT_EQ(read_file(dir / "a/results.csv"), csv);
    EXPECT_EQ(read_file(dir / "a/results.jsonl"), jsonl);

    const result serial = sweep(dir / "b", j1);
    ASSERT_EQ(serial.code, 0) << describe(serial);
    EXPECT_NE(serial.out.find("3 run, 0 from the cache"), std::string::npos) << serial.out;
    EXPECT_EQ(read_file(dir / "b/results.csv"), csv);
    EXPECT_EQ(read_file(dir / "b/results.jsonl"), jsonl);
}

// A point the model rejects fails with its error in its row; the others run; the sweep exits
// 1 saying how many failed. A rerun tries the failed point again (no failure is cached). Each
// value is in its parameter's range (lnt.width [16, 8192]): 960 x 480 x 3 bytes is what the
// variant refuses, over its 1 MB frame buffer.
TEST(Sweep, AFailingPointRecordsItsErrorAndTheOthersFinish) {
    const temp_dir dir;
    const std::vector<std::string> plan = {
        "--grid", "v1.cdma.burst_beats=16,64", "--grid", "lnt.width=960,640", "-j", "2"};
    const result r = sweep(dir / "s", plan);
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.out.find("4 points of v1: 4 run, 0 from the cache, 2 failed"), std::string::npos)
        << r.out;
    EXPECT_EQ(lines_of(r.err).back(),
              "lnt-sim: 2 of 4 points failed (their errors are in " + dir / "s" + "/results.csv)");
    const csv_table t = read_csv(dir / "s/results.csv");
    ASSERT_EQ(t.rows.size(), 4u);
    const std::vector<nlohmann::json> jsonl = read_jsonl(dir / "s/results.jsonl");
    for (std::size_t i = 0; i < 4; ++i) {
        SCOPED_TRACE(i);
        const bool too_wide = i % 2 == 0; // the last --grid varies fastest
        EXPECT_EQ(t.rows[i].at("lnt.width"), too_wide ? "960" : "640");
        EXPECT_EQ(t.rows[i].at("status"), too_wide ? "failed" : "ok");
        EXPECT_EQ(t.rows[i].at("S1.mean_cycles").empty(), too_wide);
        if (!too_wide) continue;
        EXPECT_NE(t.rows[i].at("error").find("a frame does not fit its 1 MB buffer"),
                  std::string::npos);
        EXPECT_NE(t.rows[i].at("error").find("960 x 480 x 3 bytes = 1382400 > 1048576"),
                  std::string::npos);
        EXPECT_EQ(jsonl[i]["error"], t.rows[i].at("error"));
    }

    const result again = sweep(dir / "s", plan);
    EXPECT_EQ(again.code, 1) << describe(again);
    EXPECT_NE(again.out.find("4 points of v1: 2 run, 2 from the cache, 2 failed"),
              std::string::npos)
        << again.out;
}

// Bad input is an error before any point runs: exit 2, one line naming it (then the usage),
// and DIR not even made.
TEST(Sweep, BadInputFailsBeforeAnyPointRuns) {
    const temp_dir dir;
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--grid", "v1.no_such_key=1,2"},
         "lnt-sim: error: unknown parameter 'v1.no_such_key': not a parameter of v1"},
        {{"--grid", "v1.cdma.burst_beats"},
         "lnt-sim: error: --grid 'v1.cdma.burst_beats': expected KEY=A,B,C"},
        {{"--grid", "v1.cdma.burst_beats=8,,16"},
         "lnt-sim: error: --grid v1.cdma.burst_beats: an empty value"},
        {{"--random", "3", "--range", "v1.ddr.read_latency_cycles=30:10"},
         "lnt-sim: error: --range v1.ddr.read_latency_cycles: LO 30 > HI 10"},
        {{"--random", "3", "--range", "v1.pu0.pipeline=3:5"},
         "lnt-sim: error: --range v1.pu0.pipeline: a string parameter cannot be drawn from a "
         "range"},
        {{"--pareto", "S1.mean_us"}, "lnt-sim: error: --pareto needs two objectives or more"},
        // Values each point's run would refuse, against the ranges `lnt-sim params` lists.
        {{"--grid", "v1.cdma.burst_beats=16,1,64"},
         "lnt-sim: error: parameter 'v1.cdma.burst_beats' = '1' (from --grid): out of range "
         "[2, 256]"},
        {{"--grid", "v1.pu0.clock_mhz,v1.cdma.burst_beats=100,300"}, // each tied key's range
         "lnt-sim: error: parameter 'v1.cdma.burst_beats' = '300'"},
        {{"--grid", "v1.camera.policy=stall,dorp"},
         "lnt-sim: error: parameter 'v1.camera.policy' = 'dorp' (from --grid): must be one of "
         "stall|drop"},
        {{"--grid", "lnt.k=3,four"},
         "lnt-sim: error: parameter 'lnt.k' = 'four' (from --grid): "
         "not an integer"},
        {{"--random", "2", "--range", "v1.cdma.burst_beats=0:99"},
         "lnt-sim: error: parameter 'v1.cdma.burst_beats' = '0' (from --range LO): out of range "
         "[2, 256]"},
        {{"--random", "2", "--range", "v1.camera.fps=1:2000.5"},
         "lnt-sim: error: parameter 'v1.camera.fps' = '2000.5' (from --range HI): out of range "
         "[0.1, 1000]"},
    };
    for (const auto& [args, line] : cases) {
        SCOPED_TRACE(line);
        const result r = sweep(dir / "s", args);
        EXPECT_EQ(r.code, 2) << describe(r);
        EXPECT_EQ(lines_of(r.err).at(0).rfind(line, 0), 0u) << describe(r);
        EXPECT_EQ(lines_of(r.err).at(1), "usage:");
        EXPECT_FALSE(fs::exists(dir / "s")) << "bad input made DIR";
    }
    const result unknown = lnt_sim({"sweep", "--variant", "v1,v9", "--frames", "2", "--grid",
                                    "v1.cdma.burst_beats=8,16", "--out", dir / "s"});
    EXPECT_EQ(unknown.code, 2) << describe(unknown);
    EXPECT_EQ(lines_of(unknown.err)
                  .at(0)
                  .rfind("lnt-sim: error: --variant v9: not a simulated variant of this build "
                         "(lnt-sim help lists them); did you mean 'v1'?",
                         0),
              0u)
        << describe(unknown);
    EXPECT_FALSE(fs::exists(dir / "s")) << "bad input made DIR";
}

// The same seed draws the same points, whose results are then the same.
TEST(Sweep, RandomPointsWithASeedAreReproducible) {
    const temp_dir dir;
    const std::vector<std::string> plan = {
        "--random", "2", "--seed", "11", "--range", "v1.ddr.read_latency_cycles=5:60"};
    const result a = sweep(dir / "a", plan), b = sweep(dir / "b", plan);
    ASSERT_EQ(a.code, 0) << describe(a);
    ASSERT_EQ(b.code, 0) << describe(b);
    EXPECT_NE(b.out.find("2 run, 0 from the cache"), std::string::npos) << b.out;
    EXPECT_EQ(read_file(dir / "b/results.csv"), read_file(dir / "a/results.csv"));
    const csv_table t = read_csv(dir / "a/results.csv");
    ASSERT_EQ(t.rows.size(), 2u);
    for (const auto& row : t.rows) {
        const int latency = std::stoi(row.at("v1.ddr.read_latency_cycles"));
        EXPECT_GE(latency, 5);
        EXPECT_LE(latency, 60);
    }
}

// --- SIGTERM mid-sweep ----------------------------------------------------------------------

namespace {

// lnt-sim in a process group of its own, SIGINT and SIGTERM at their defaults (ctest may start
// tests with them ignored), as a shell starts a job.
class started_sweep {
  public:
    explicit started_sweep(const std::vector<std::string>& args) {
        std::vector<std::string> argv = {LNT_SIM_BINARY};
        argv.insert(argv.end(), args.begin(), args.end());
        std::vector<char*> cargv;
        for (std::string& a : argv) cargv.push_back(a.data());
        cargv.push_back(nullptr);
        const std::string out = io_ / "out", err = io_ / "err";
        pid_ = fork();
        if (pid_ == 0) {
            setpgid(0, 0);
            std::signal(SIGINT, SIG_DFL);
            std::signal(SIGTERM, SIG_DFL);
            if (!std::freopen("/dev/null", "r", stdin) || !std::freopen(out.c_str(), "w", stdout) ||
                !std::freopen(err.c_str(), "w", stderr))
                _exit(126);
            execv(cargv[0], cargv.data());
            _exit(127);
        }
        if (pid_ > 0) setpgid(pid_, pid_);
    }
    ~started_sweep() {
        if (pid_ > 0 && !reaped_) {
            kill(-pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    started_sweep(const started_sweep&) = delete;
    started_sweep& operator=(const started_sweep&) = delete;

    pid_t pid() const { return pid_; }

    // Waits (up to two minutes) until `ready` holds; false if it never did or lnt-sim ended.
    bool wait_until(const std::function<bool()>& ready) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
        while (std::chrono::steady_clock::now() < deadline) {
            if (ready()) return true;
            if (waitpid(pid_, &status_, WNOHANG) == pid_) {
                reaped_ = true;
                return false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return false;
    }

    result finish() {
        if (!reaped_) waitpid(pid_, &status_, 0);
        reaped_ = true;
        result r;
        r.code = WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
        r.out = read_file(io_ / "out");
        r.err = read_file(io_ / "err");
        return r;
    }

  private:
    temp_dir io_;
    pid_t pid_ = -1;
    bool reaped_ = false;
    int status_ = 0;
};

} // namespace

// SIGTERM after two points finished: the running point is killed and reaped (no process is
// left in the sweep's group), the finished ones stay in the cache, no results are written, and
// the same command then runs only the points that had not finished.
TEST(Sweep, AKilledSweepResumesWithTheUnfinishedPointsOnly) {
    const temp_dir dir;
    const std::string out = dir / "s";
    const std::vector<std::string> args = {
        "sweep",   "--variant", "v1",
        "--input", "synthetic", "--frames",
        "2",       "--grid",    "v1.cdma.burst_beats=8,16,32,64,128,256",
        "-j",      "1",         "--out",
        out};
    std::map<std::string, std::pair<std::string, fs::file_time_type>> kept;
    {
        started_sweep s(args);
        ASSERT_TRUE(s.wait_until([&] { return cache_files(out).size() >= 2; }))
            << describe(s.finish());
        ASSERT_EQ(kill(s.pid(), SIGTERM), 0);
        const result r = s.finish();
        EXPECT_EQ(r.code, 128 + SIGTERM) << describe(r);
        EXPECT_EQ(r.out, "");
        kept = cache_files(out);
        ASSERT_GE(kept.size(), 2u);
        ASSERT_LT(kept.size(), 6u) << "the sweep ended before the signal";
        EXPECT_EQ(r.err, "lnt-sim: interrupted (SIGTERM): " + std::to_string(kept.size()) +
                             " of 6 points done, kept in " + out +
                             "/cache; the same command resumes\n");
        errno = 0;
        EXPECT_EQ(kill(-s.pid(), 0), -1) << "a process of the sweep is still there";
        EXPECT_EQ(errno, ESRCH);
        EXPECT_FALSE(fs::exists(out + "/results.csv"));
        EXPECT_FALSE(fs::exists(out + "/work")) << "a killed point's files are left";
    }
    const result r = lnt_sim(args);
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_NE(r.out.find("6 points of v1: " + std::to_string(6 - kept.size()) + " run, " +
                         std::to_string(kept.size()) + " from the cache, 0 failed"),
              std::string::npos)
        << r.out;
    const auto after = cache_files(out);
    EXPECT_EQ(after.size(), 6u);
    for (const auto& [name, file] : kept) EXPECT_EQ(after.at(name), file) << name << " redone";
    const csv_table t = read_csv(out + "/results.csv");
    ASSERT_EQ(t.rows.size(), 6u);
    for (const auto& row : t.rows) EXPECT_EQ(row.at("status"), "ok");
}

// Ctrl-C on a terminal signals the whole process group: the points running get SIGINT too,
// and their exit 130 is the interruption, not their failure. Then SIGKILL, which the sweep
// cannot handle: its running point dies with it (PR_SET_PDEATHSIG) and the next sweep into
// DIR clears what was left and runs only the points not in the cache.
TEST(Sweep, CtrlCAndSigkillLoseOnlyTheRunningPoints) {
    const temp_dir dir;
    const std::string out = dir / "s";
    const std::vector<std::string> args = {
        "sweep",   "--variant", "v1",
        "--input", "synthetic", "--frames",
        "2",       "--grid",    "v1.ddr.read_latency_cycles=10,20,30,40,50",
        "-j",      "2",         "--out",
        out};
    {
        started_sweep s(args);
        ASSERT_TRUE(s.wait_until([&] { return !cache_files(out).empty(); }))
            << describe(s.finish());
        ASSERT_EQ(kill(-s.pid(), SIGINT), 0);
        const result r = s.finish();
        EXPECT_EQ(r.code, 128 + SIGINT) << describe(r);
        EXPECT_EQ(lines_of(r.err).size(), 1u) << describe(r);
        EXPECT_EQ(r.err.rfind("lnt-sim: interrupted (SIGINT): " +
                                  std::to_string(cache_files(out).size()) + " of 5 points done",
                              0),
                  0u)
            << describe(r);
        errno = 0;
        EXPECT_EQ(kill(-s.pid(), 0), -1) << "a process of the sweep is still there";
        EXPECT_EQ(errno, ESRCH);
    }
    const std::size_t after_ctrl_c = cache_files(out).size();
    ASSERT_LT(after_ctrl_c, 5u) << "the sweep ended before the signal";
    {
        started_sweep s(args);
        ASSERT_TRUE(s.wait_until([&] { return cache_files(out).size() > after_ctrl_c; }))
            << describe(s.finish());
        ASSERT_EQ(kill(s.pid(), SIGKILL), 0);
        EXPECT_EQ(s.finish().code, 128 + SIGKILL);
        // Its points die with it: nothing of the group is left once they have been reaped
        // (by init, their parent gone), which takes a moment.
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (kill(-s.pid(), 0) == 0 && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        errno = 0;
        EXPECT_EQ(kill(-s.pid(), 0), -1) << "a point outlived the killed sweep";
        EXPECT_EQ(errno, ESRCH);
    }
    const std::size_t kept = cache_files(out).size();
    const result r = lnt_sim(args);
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_NE(r.out.find("5 points of v1: " + std::to_string(5 - kept) + " run, " +
                         std::to_string(kept) + " from the cache, 0 failed"),
              std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(out + "/work"));
}
