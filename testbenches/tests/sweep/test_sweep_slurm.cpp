// lnt-sim sweep --backend slurm on a real single-node Slurm (scripts/slurm-local.sh, started
// by this test's CTest fixture in LNT_SLURM_DIR): the same results.csv and results.jsonl bytes
// as the local backend, failing points included; a resume after a partial local sweep; a task
// that cannot write its log; SIGTERM cancelling the array. The usage errors need no Slurm.
// Where Slurm cannot run (not root, not installed), the fixture says why in
// LNT_SLURM_DIR/unavailable and the Slurm cases skip with that reason.
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
    temp_dir() : lnt::test::temp_dir("lnt_sweep_slurm") {}
};

const std::string slurm_dir = LNT_SLURM_DIR;

using lnt::test::describe;
using lnt::test::lines_of;
using lnt::test::read_file;
using lnt::test::shell_quote;
using result = lnt::test::command_result;

// lnt-sim with SLURM_CONF pointing at the fixture's cluster; `env` goes before the command.
result lnt_sim(const std::vector<std::string>& args, const std::string& env = "") {
    return lnt::test::run_command(
        LNT_SIM_BINARY, args, "SLURM_CONF=" + shell_quote(slurm_dir + "/slurm.conf") + " " + env);
}

// 2-frame V1 points on the synthetic input.
std::vector<std::string> sweep_args(const std::string& out, const std::vector<std::string>& more) {
    std::vector<std::string> args = {"sweep",    "--variant", "v1",    "--input", "synthetic",
                                     "--frames", "2",         "--out", out};
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

result sweep(const std::string& out, const std::vector<std::string>& more) {
    return lnt_sim(sweep_args(out, more));
}

// The cached results (name, then contents and modification time).
std::map<std::string, std::pair<std::string, fs::file_time_type>>
cache_files(const std::string& dir) {
    std::map<std::string, std::pair<std::string, fs::file_time_type>> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir + "/cache", ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("result-", 0) != 0 || e.path().extension() != ".json") continue;
        files[name] = {read_file(e.path().string()), fs::last_write_time(e.path(), ec)};
    }
    return files;
}

// A job name of the test's own (the cases run in parallel on one cluster), as --slurm-opt.
std::string job_name_option(const temp_dir& dir) {
    return "--job-name=" + dir.path().filename().string();
}

// The array tasks of the test's job the cluster still has pending or running.
std::string squeue(const temp_dir& dir) {
    const temp_dir io;
    const std::string cmd = "SLURM_CONF=" + shell_quote(slurm_dir + "/slurm.conf") +
                            " squeue -h -o %i -n " + dir.path().filename().string() + " >" +
                            shell_quote(io / "out") + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(io / "out");
    return read_file(io / "out");
}

// lnt-sim started in the background (SIGTERM at its default: ctest may start tests with it
// ignored), its stdout and stderr into files; its pid.
pid_t start_lnt_sim(const std::vector<std::string>& args, const std::string& stdout_path,
                    const std::string& stderr_path) {
    std::vector<std::string> argv = {LNT_SIM_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const std::string conf = slurm_dir + "/slurm.conf";
    const pid_t pid = fork();
    if (pid == 0) {
        std::signal(SIGTERM, SIG_DFL);
        setenv("SLURM_CONF", conf.c_str(), 1);
        if (!std::freopen("/dev/null", "r", stdin) ||
            !std::freopen(stdout_path.c_str(), "w", stdout) ||
            !std::freopen(stderr_path.c_str(), "w", stderr))
            _exit(126);
        execv(cargv[0], cargv.data());
        _exit(127);
    }
    return pid;
}

// Waits (up to two minutes) until `ready` holds; false if it never did.
template <class F>
bool wait_until(F ready) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
    for (;;) {
        if (ready()) return true;
        if (std::chrono::steady_clock::now() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

// Skips the test, saying why, where the fixture found that Slurm cannot run here.
#define SKIP_UNLESS_SLURM()                                                                        \
    do {                                                                                           \
        if (fs::exists(slurm_dir + "/unavailable"))                                                \
            GTEST_SKIP() << "Slurm cannot run here: " << read_file(slurm_dir + "/unavailable");    \
        ASSERT_TRUE(fs::exists(slurm_dir + "/slurm.conf"))                                         \
            << "no Slurm: run through ctest (its fixture starts one) or scripts/slurm-local.sh "   \
               "start "                                                                            \
            << slurm_dir;                                                                          \
    } while (0)

} // namespace

// Six points, three of which the model rejects (a frame too wide for its buffer): on Slurm, 3 tasks
// of 2 points, and locally on -j 2, the same bytes in both results files, errors included.
TEST(SweepSlurm, GivesTheLocalBackendsResultsByteForByte) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir;
    const std::vector<std::string> plan = {"--grid",   "lnt.width=960,640",
                                           "--grid",   "v1.cdma.burst_beats=16,64,128",
                                           "--pareto", "frame_latency.mean_us,max:achieved_fps"};
    std::vector<std::string> on_slurm = plan, local = plan;
    on_slurm.insert(on_slurm.end(), {"--backend", "slurm", "--points-per-task", "2", "--slurm-opt",
                                     job_name_option(dir)});
    local.insert(local.end(), {"-j", "2"});
    const result s = sweep(dir / "slurm", on_slurm);
    EXPECT_EQ(s.code, 1) << describe(s);
    EXPECT_NE(s.out.find("6 points of v1: 6 run, 0 from the cache, 3 failed"), std::string::npos)
        << describe(s);
    EXPECT_NE(s.out.find(", 3 tasks of up to 2 points)"), std::string::npos) << describe(s);
    const result l = sweep(dir / "local", local);
    EXPECT_EQ(l.code, 1) << describe(l);
    EXPECT_NE(l.out.find("6 points of v1: 6 run, 0 from the cache, 3 failed"), std::string::npos)
        << describe(l);

    const std::string csv = read_file(dir / "slurm/results.csv");
    EXPECT_EQ(csv, read_file(dir / "local/results.csv"));
    EXPECT_EQ(read_file(dir / "slurm/results.jsonl"), read_file(dir / "local/results.jsonl"));
    const std::vector<std::string> rows = lines_of(csv);
    ASSERT_EQ(rows.size(), 7u) << csv;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        // lnt.width=960, the first grid value: 960 x 480 x 3 bytes, over V1's 1 MB buffer.
        const bool rejected = i <= 3;
        EXPECT_EQ(rows[i].find(",failed,") != std::string::npos, rejected) << rows[i];
        if (rejected) {
            EXPECT_NE(rows[i].find("a frame does not fit its 1 MB buffer"), std::string::npos);
        }
    }
    EXPECT_FALSE(fs::exists(dir / "slurm/work")) << "the tasks' files are left";
    EXPECT_EQ(squeue(dir), "") << "a job of the sweep is still queued";
}

// A soft-error campaign and a sweep over inputs are points like a grid's: on Slurm they give
// the local backend's bytes (campaign.csv and campaign.md too), each point its own --inject or
// --input on the node.
TEST(SweepSlurm, CampaignsAndInputGridsGiveTheLocalBackendsResults) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir;
    const std::vector<std::string> campaign = {
        "sweep", "--variant", "v1", "--frames", "1", "--campaign", "4", "--targets", "m,ba"};
    std::vector<std::string> on_slurm = campaign, local = campaign;
    on_slurm.insert(on_slurm.end(), {"--backend", "slurm", "--slurm-opt", job_name_option(dir),
                                     "--out", dir / "c-slurm"});
    local.insert(local.end(), {"-j", "2", "--out", dir / "c-local"});
    const result s = lnt_sim(on_slurm);
    ASSERT_EQ(s.code, 0) << describe(s);
    EXPECT_NE(s.out.find("5 points (1 fault-free): 5 run, 0 from the cache, 0 failed"),
              std::string::npos)
        << describe(s);
    const result l = lnt_sim(local);
    ASSERT_EQ(l.code, 0) << describe(l);
    for (const std::string f : {"campaign.csv", "campaign.md", "results.csv", "results.jsonl"})
        EXPECT_EQ(read_file(dir / "c-slurm/" + f), read_file(dir / "c-local/" + f)) << f;
    const std::vector<std::string> rows = lines_of(read_file(dir / "c-slurm/results.csv"));
    ASSERT_EQ(rows.size(), 6u);
    for (std::size_t i = 2; i < rows.size(); ++i)
        EXPECT_NE(rows[i].find(",flip:v1."), std::string::npos) << "upset " << i - 2 << " ran "
                                                                << "without its fault";

    const std::vector<std::string> depths = {"--grid",
                                             "input=synthetic:1:depth=16,synthetic:1:depth=64"};
    std::vector<std::string> depth_slurm = {"sweep", "--variant", "v1", "--frames", "1"},
                             depth_local = depth_slurm;
    depth_slurm.insert(depth_slurm.end(), depths.begin(), depths.end());
    depth_local.insert(depth_local.end(), depths.begin(), depths.end());
    depth_slurm.insert(depth_slurm.end(), {"--backend", "slurm", "--slurm-opt",
                                           job_name_option(dir), "--out", dir / "d-slurm"});
    depth_local.insert(depth_local.end(), {"-j", "2", "--out", dir / "d-local"});
    const result ds = lnt_sim(depth_slurm);
    ASSERT_EQ(ds.code, 0) << describe(ds);
    const result dl = lnt_sim(depth_local);
    ASSERT_EQ(dl.code, 0) << describe(dl);
    const std::string csv = read_file(dir / "d-slurm/results.csv");
    EXPECT_EQ(csv, read_file(dir / "d-local/results.csv"));
    EXPECT_EQ(read_file(dir / "d-slurm/results.jsonl"), read_file(dir / "d-local/results.jsonl"));
    EXPECT_NE(csv.find("synthetic:1:depth=64"), std::string::npos) << csv;
    EXPECT_EQ(squeue(dir), "") << "a job of the sweep is still queued";
}

// A local sweep of half the grid, then the whole grid on Slurm: only the other half is
// submitted (one task a point here), the cached results are not touched, and every row is ok.
TEST(SweepSlurm, AfterAPartialLocalSweepRunsOnlyTheMissingPoints) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir;
    const std::string out = dir / "s";
    const result half = sweep(out, {"--grid", "v1.cdma.burst_beats=16", "--grid",
                                    "v1.ddr.read_latency_cycles=10,25,40", "-j", "2"});
    ASSERT_EQ(half.code, 0) << describe(half);
    const auto kept = cache_files(out);
    ASSERT_EQ(kept.size(), 3u);
    const result whole = sweep(out, {"--grid", "v1.cdma.burst_beats=16,64", "--grid",
                                     "v1.ddr.read_latency_cycles=10,25,40", "--backend", "slurm",
                                     "--points-per-task", "1"});
    ASSERT_EQ(whole.code, 0) << describe(whole);
    EXPECT_NE(whole.out.find("6 points of v1: 3 run, 3 from the cache, 0 failed"),
              std::string::npos)
        << describe(whole);
    EXPECT_NE(whole.out.find(", 3 tasks of up to 1 point)"), std::string::npos) << describe(whole);
    const auto after = cache_files(out);
    EXPECT_EQ(after.size(), 6u);
    for (const auto& [name, file] : kept) EXPECT_EQ(after.at(name), file) << name << " redone";
    const std::vector<std::string> rows = lines_of(read_file(out + "/results.csv"));
    ASSERT_EQ(rows.size(), 7u);
    for (std::size_t i = 1; i < rows.size(); ++i)
        EXPECT_NE(rows[i].find(",ok,0,"), std::string::npos) << rows[i];
}

// A task whose log cannot be written (as on a node that does not see DIR) never runs: its
// points fail saying so, and a rerun tries them again.
TEST(SweepSlurm, ATaskThatCannotStartFailsItsPointsWithTheReason) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir;
    const result r = sweep(dir / "s", {"--grid", "v1.cdma.burst_beats=16,64", "--backend", "slurm",
                                       "--slurm-opt", "--output=" + dir / "no-such-dir/task-%a.log",
                                       "--slurm-opt", job_name_option(dir)});
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_NE(r.out.find("2 points of v1: 2 run, 0 from the cache, 2 failed"), std::string::npos)
        << describe(r);
    const std::vector<std::string> rows = lines_of(read_file(dir / "s/results.csv"));
    ASSERT_EQ(rows.size(), 3u);
    for (std::size_t i = 1; i < rows.size(); ++i) {
        EXPECT_NE(rows[i].find(",failed,"), std::string::npos) << rows[i];
        EXPECT_NE(rows[i].find("left no log: are " + dir / "s and "), std::string::npos) << rows[i];
        EXPECT_NE(rows[i].find(" on a filesystem every node shares?"), std::string::npos)
            << rows[i];
    }
    EXPECT_EQ(squeue(dir), "");
}

// A task Slurm cancels (as it does at a time limit) while it runs: the points it had not
// finished fail with Slurm's line from its log, the others are results.
TEST(SweepSlurm, ATaskCancelledMidwayFailsItsUnfinishedPointsWithSlurmsReason) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir, io;
    const std::string name = dir.path().filename().string();
    // One task of three points of 30 frames (a second or more each), cancelled as soon as its
    // first point is done, so that the others are not. (Cancelling when squeue first showed
    // the task running was a race: a fresh-clone CI run saw the task finish all three points,
    // even of 90 frames, before the cancel took.)
    const std::vector<std::string> args = {
        "sweep",     "--variant",   "v1",
        "--input",   "synthetic",   "--frames",
        "30",        "--grid",      "v1.ddr.read_latency_cycles=10,20,30",
        "--backend", "slurm",       "--points-per-task",
        "3",         "--slurm-opt", job_name_option(dir),
        "--out",     dir / "s"};
    const pid_t pid = start_lnt_sim(args, io / "out", io / "err");
    ASSERT_GT(pid, 0);
    const std::string conf = "SLURM_CONF=" + shell_quote(slurm_dir + "/slurm.conf");
    EXPECT_TRUE(wait_until([&] { return !cache_files(dir / "s").empty(); }));
    EXPECT_EQ(std::system((conf + " scancel -n " + name).c_str()), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << read_file(io / "err");
    const std::vector<std::string> rows = lines_of(read_file(dir / "s/results.csv"));
    ASSERT_EQ(rows.size(), 4u);
    std::size_t failed = 0;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        if (rows[i].find(",ok,0,") != std::string::npos) continue;
        ++failed;
        EXPECT_NE(rows[i].find(",failed,"), std::string::npos) << rows[i];
        EXPECT_NE(rows[i].find(" ended before it ran this point: slurmstepd"), std::string::npos)
            << rows[i];
        EXPECT_NE(rows[i].find(" CANCELLED AT "), std::string::npos) << rows[i];
    }
    EXPECT_GE(failed, 1u) << "the task finished before it was cancelled";
    EXPECT_NE(
        read_file(io / "out")
            .find("3 points of v1: 3 run, 0 from the cache, " + std::to_string(failed) + " failed"),
        std::string::npos)
        << read_file(io / "out");
    EXPECT_EQ(squeue(dir), "");
}

// SIGTERM while the array runs: the job is cancelled (nothing of it left in the queue), the
// points finished stay cached, and the same command then runs only the others.
TEST(SweepSlurm, SigtermCancelsTheArrayAndTheSameCommandResumes) {
    SKIP_UNLESS_SLURM();
    const temp_dir dir, io;
    const std::string out = dir / "s";
    const std::vector<std::string> more = {"--grid",
                                           "v1.ddr.read_latency_cycles=10,20,30,40,50,60",
                                           "--backend",
                                           "slurm",
                                           "--points-per-task",
                                           "3",
                                           "--slurm-opt",
                                           job_name_option(dir)};
    const std::string err = io / "err";
    const pid_t pid = start_lnt_sim(sweep_args(out, more), "/dev/null", err);
    ASSERT_GT(pid, 0);
    wait_until([&] { return !cache_files(out).empty(); });
    ASSERT_EQ(kill(pid, SIGTERM), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM) << read_file(err);
    const auto kept = cache_files(out);
    ASSERT_GE(kept.size(), 1u);
    ASSERT_LT(kept.size(), 6u) << "the sweep ended before the signal";
    EXPECT_EQ(read_file(err), "lnt-sim: interrupted (SIGTERM): " + std::to_string(kept.size()) +
                                  " of 6 points done, kept in " + out +
                                  "/cache; the same command resumes\n");
    EXPECT_EQ(squeue(dir), "") << "the array was not cancelled";
    EXPECT_FALSE(fs::exists(out + "/results.csv"));

    const result again = sweep(out, more);
    ASSERT_EQ(again.code, 0) << describe(again);
    EXPECT_NE(again.out.find("6 points of v1: " + std::to_string(6 - kept.size()) + " run, " +
                             std::to_string(kept.size()) + " from the cache, 0 failed"),
              std::string::npos)
        << describe(again);
    const auto after = cache_files(out);
    for (const auto& [name, file] : kept) EXPECT_EQ(after.at(name), file) << name << " redone";
}

// Usage errors, before anything runs or DIR is made; no Slurm needed.
TEST(SweepSlurm, BadBackendOptionsAreUsageErrors) {
    const temp_dir dir;
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--backend", "pbs"}, "lnt-sim: error: --backend 'pbs': expected local or slurm"},
        {{"--backend", "slurm", "-j", "2"}, "lnt-sim: error: -j is the local backend's"},
        {{"--points-per-task", "4"},
         "lnt-sim: error: --points-per-task is the Slurm backend's: give --backend slurm"},
        {{"--slurm-opt", "--partition=debug"},
         "lnt-sim: error: --slurm-opt is the Slurm backend's: give --backend slurm"},
        {{"--backend", "slurm", "--points-per-task", "0"},
         "lnt-sim: error: --points-per-task '0': expected a number of points >= 1"},
    };
    for (const auto& [args, line] : cases) {
        SCOPED_TRACE(line);
        std::vector<std::string> more = {"--grid", "v1.cdma.burst_beats=8,16"};
        more.insert(more.end(), args.begin(), args.end());
        const result r = sweep(dir / "s", more);
        EXPECT_EQ(r.code, 2) << describe(r);
        EXPECT_EQ(lines_of(r.err).at(0).rfind(line, 0), 0u) << describe(r);
        EXPECT_EQ(lines_of(r.err).at(1), "usage:");
        EXPECT_FALSE(fs::exists(dir / "s")) << "bad input made DIR";
    }
    // No Slurm commands on PATH: an error naming the first, before DIR is made.
    const result r = lnt_sim(sweep_args(dir / "s", {"--backend", "slurm"}), "PATH=/nonexistent");
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_EQ(r.err, "lnt-sim: error: --backend slurm: sbatch is not on PATH (Slurm's client "
                     "commands are needed on the machine that runs the sweep; or use --backend "
                     "local)\n");
    EXPECT_FALSE(fs::exists(dir / "s"));
}
