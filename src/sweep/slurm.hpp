// `lnt-sim sweep --backend slurm` (README "Sweeps"): the points not in the cache run as one
// Slurm job array. DIR/work/slurm holds a file a task (its batch of points) and the batch
// script; each array task is `lnt-sim sweep --slurm-task DIR/work/slurm T` on a node, which
// runs its points as the local backend does and stores each result in DIR/cache the same way
// (runner.hpp). The sweep waits for the array, then reads every point's result from the cache.
// So DIR and the lnt-sim binary must be on a filesystem every node shares; a task checks that
// it sees the same binary and input as the sweep that submitted it.
#pragma once

#include "sweep/plan.hpp"
#include "sweep/runner.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace lnt::sweep {

// Throws naming the Slurm command (sbatch, squeue, scancel, sinfo) not on PATH.
void check_slurm_clients();

// --points-per-task's default: the points spread over 4 tasks a CPU of the partition (so that
// tasks finishing at different times leave few CPUs idle at the end), and at most 1000 tasks
// (Slurm's default MaxArraySize is 1001).
int default_points_per_task(std::size_t points, int partition_cpus);

struct slurm_run {
    std::vector<point_outcome> outcomes; // a point of `todo` each; unset (not ok, no error)
                                         // for a point an interruption left unfinished
    bool interrupted = false;
    std::string job_id;
    std::size_t tasks = 0;
    int points_per_task = 0;
};

// Called while the array runs with the points finished so far, those failed among them and
// the tasks running.
using slurm_progress =
    std::function<void(std::size_t finished, std::size_t failed, std::size_t tasks_running)>;

// Runs the points `todo` (indices into `points`) as a job array and collects their outcomes
// from `cache` (DIR/cache). On SIGINT or SIGTERM the array is cancelled (scancel) and waited
// for: the points finished stay in the cache. A point a task did not finish fails with the
// task's reason (its log's error line, or that it left no log).
slurm_run run_on_slurm(const sweep_options& o, const run_context& context,
                       const result_cache& cache, const std::vector<point>& points,
                       const std::vector<std::size_t>& todo, const slurm_progress& progress);

// `lnt-sim sweep --slurm-task DIR T`: array task T's side. Returns the exit code.
int slurm_task_command(const std::vector<std::string>& args);

} // namespace lnt::sweep
