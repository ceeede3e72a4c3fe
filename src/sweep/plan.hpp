// `lnt-sim sweep`'s plan: the command line read into options, and the points they describe
// (variants x the grid's cross product x the random draws). Every check that needs no child
// process is made here, so that bad input is an error before any point runs.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lnt::sweep {

// Bad input on the command line: lnt-sim prints it with the usage and exits 2.
struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// --grid KEY=A,B,C: the values as typed (each variant's registry checks them). KEY may tie
// several keys, KEY1,KEY2,...: each point sets every one of them to its value; or be `input`,
// whose values are sources (--input SRC), one a point.
struct grid_axis {
    std::string key;
    std::vector<std::string> values;
};

// The dimension --grid input=SRC,SRC,... sweeps: the input, not a parameter.
inline const std::string input_axis = "input";

// The keys a grid sets: KEY, or each of a tie's KEY1,KEY2,...
std::vector<std::string> grid_keys(const grid_axis& g);

// --range KEY=LO:HI: drawn uniformly, whole numbers for an int parameter, reals for a real one.
struct random_range {
    std::string key;
    double lo = 0, hi = 0;
};

// --pareto OBJ: a results.csv column, minimised unless written max:COLUMN.
struct objective {
    std::string column;
    bool maximise = false;
};

struct sweep_options {
    bool help = false; // -h, --help: print the help, run nothing
    std::vector<std::string> variants;
    std::vector<grid_axis> grid;
    int random_points = 0; // --random N
    uint64_t seed = 1;
    std::vector<random_range> ranges;
    std::string input = "synthetic";
    int frames = 0; // 0: every frame of the input
    int jobs = 0;   // 0: the CPUs this process may run on
    std::string out;
    std::vector<objective> pareto;
    // --backend: where the points run (README "Sweeps"): this machine's processes, -j at a
    // time, or a Slurm job array (slurm.hpp).
    enum class backend_kind { local, slurm } backend = backend_kind::local;
    int points_per_task = 0;                 // --points-per-task; 0: slurm.hpp's default
    std::vector<std::string> sbatch_options; // --slurm-opt, each one argument of sbatch
    int campaign = 0;                        // --campaign N: upsets a variant (campaign.hpp)
    std::vector<std::string> targets;        // --targets: the memories they hit
};

// A campaign's frames a point unless --frames says otherwise: an upset's run repeats the whole
// stream, and two frames let an upset in what a frame leaves for the next (the LUT) show.
constexpr int campaign_default_frames = 2;

sweep_options parse_options(const std::vector<std::string>& args);

// A parameter as `lnt-sim params` lists it for a variant.
struct param_decl {
    std::string type;       // int, real, bool, string
    std::string range = {}; // as listed: "[LO, HI]", "a|b|c"; empty: any value (not checked)
};
// A variant's parameters by key.
using declared_params = std::map<std::string, param_decl>;

// One point: a variant and the swept parameters it sets (swept keys in the order given, grid
// keys then range keys; only the keys the variant declares).
struct point {
    std::string variant;
    std::vector<std::pair<std::string, std::string>> sets;
    std::string input = {};  // --grid input=...: this point's source; empty: the sweep's --input
    std::string inject = {}; // a campaign's upset: its --inject FAULT; empty for none
};

// The source a point reads.
const std::string& point_input(const sweep_options& o, const point& p);
// A swept key's value in a point (`input` included); empty when the point does not set it.
std::string swept_value(const point& p, const std::string& key);

// The swept keys, grid first (a tie's keys each), in the order given: results.csv's columns.
std::vector<std::string> swept_keys(const sweep_options& o);

// Checks every swept key against the variants' parameters (a key must be some variant's, a
// range's parameter an int or a real, each grid value and range bound one its parameter takes)
// and lists the points: for each variant in order, the
// grid's cross product (the last key varying fastest) and within it the random draws, the same
// draws for every grid point and variant. A variant that does not declare a swept key leaves
// it unset; points that are then the same are listed once.
std::vector<point> expand(const sweep_options& o,
                          const std::map<std::string, declared_params>& by_variant);

// The text of a drawn real: six significant digits, the same on every machine.
std::string real_text(double v);

} // namespace lnt::sweep
