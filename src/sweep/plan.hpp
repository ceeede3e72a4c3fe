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

// --grid KEY=A,B,C: the values as typed (each variant's registry checks them).
struct grid_axis {
    std::string key;
    std::vector<std::string> values;
};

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
    int campaign = 0;                 // --campaign N: upsets a variant (campaign.hpp)
    std::vector<std::string> targets; // --targets: the memories they hit
};

// A campaign's frames a point unless --frames says otherwise: an upset's run repeats the whole
// stream, and two frames let an upset in what a frame leaves for the next (the LUT) show.
constexpr int campaign_default_frames = 2;

sweep_options parse_options(const std::vector<std::string>& args);

// A parameter as `lnt-sim params` lists it for a variant.
struct param_decl {
    std::string type; // int, real, bool, string
};
// A variant's parameters by key.
using declared_params = std::map<std::string, param_decl>;

// One point: a variant and the swept parameters it sets (swept keys in the order given, grid
// keys then range keys; only the keys the variant declares).
struct point {
    std::string variant;
    std::vector<std::pair<std::string, std::string>> sets;
    std::string inject; // a campaign's upset: its --inject FAULT; empty for none
};

// The swept keys, grid first, in the order given: results.csv's columns.
std::vector<std::string> swept_keys(const sweep_options& o);

// Checks every swept key against the variants' parameters (a key must be some variant's, a
// range's parameter an int or a real) and lists the points: for each variant in order, the
// grid's cross product (the last key varying fastest) and within it the random draws, the same
// draws for every grid point and variant. A variant that does not declare a swept key leaves
// it unset; points that are then the same are listed once.
std::vector<point> expand(const sweep_options& o,
                          const std::map<std::string, declared_params>& by_variant);

// The text of a drawn real: six significant digits, the same on every machine.
std::string real_text(double v);

} // namespace lnt::sweep
