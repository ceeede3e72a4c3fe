// A PU's options select the measured loop table (models/microblaze/loop_costs.hpp): V1's PU1
// runs S4 (initial_centroids: K initial centroids, one 32-bit division each) on the firmware
// option set's table by default and on the divider set's with v1.pu1.use_div = true. Each
// run's S4 is compared with the cycles derived here from the committed measurement
// (models/microblaze/calibration/loop-costs.csv, init_centroid's row of the set): per trip and
// per report the measured instructions by class in whole instructions (largest remainders, the
// calibration's rounding), at the 5-stage PU's default costs from timing-facts.md. The three
// loads of the shifted means from PU1's local memory come before S4's call, so not in its span
// (the harness's S4 call, like the firmware's, reads mu_s through its reference: measured).
//
// SystemC elaborates once per process: each TEST runs one simulation (in its own process).
#include "config/params.hpp"
#include "lnt/params.hpp"
#include "models/microblaze/instructions.hpp"
#include "support/run_process.hpp"
#include "testbench/testbench.hpp"
#include "variants/support/variant_tests.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

using namespace lnt;
using namespace lnt::test;

namespace {

// loop-costs.csv's classes, in its column order (the model's own, instructions.hpp), up to
// the FSL instructions, which PU1's S4 has none of.
const std::vector<std::string> classes = [] {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < static_cast<std::size_t>(models::op::fsl_put); ++i)
        names.push_back(models::op_name(static_cast<models::op>(i)));
    return names;
}();

// Cycles of one instruction of each class on the default 5-stage PU (timing-facts.md
// "MicroBlaze"): load 1 + load_use_stall 0.5, mul 1 + mul_use_stall 1, idiv 34 with the
// divider and the 100-cycle software routine without, a taken branch 2 with its delay slot
// filled and 3 without, not taken 1.
double class_cycles(const std::string& cls, bool divider) {
    const std::map<std::string, double> cycles = {{"alu", 1},
                                                  {"load", 1.5},
                                                  {"store", 1},
                                                  {"mul", 2},
                                                  {"bshift", 1},
                                                  {"div", divider ? 34.0 : 100.0},
                                                  {"branch_taken", 2},
                                                  {"branch_taken_unfilled", 3},
                                                  {"branch_not_taken", 1}};
    return cycles.at(cls);
}

// A row's values of `prefix`<class>, as whole instructions: the rounded total, shared by the
// largest remainders (a negative class dropped and the rest scaled to the total).
std::vector<double> whole_instructions(const std::map<std::string, std::string>& row,
                                       const std::string& prefix) {
    std::vector<double> raw, v;
    for (const std::string& c : classes) raw.push_back(std::stod(row.at(prefix + c)));
    const double total = std::accumulate(raw.begin(), raw.end(), 0.0);
    for (double x : raw) v.push_back(std::max(x, 0.0));
    const double positive = std::accumulate(v.begin(), v.end(), 0.0);
    if (positive > 0)
        for (double& x : v) x *= std::max(total, 0.0) / positive;
    std::vector<double> base;
    for (double x : v) base.push_back(std::floor(x + 1e-6));
    long short_by = std::lround(std::accumulate(v.begin(), v.end(), 0.0) -
                                std::accumulate(base.begin(), base.end(), 0.0));
    std::vector<std::size_t> order(v.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return v[a] - base[a] > v[b] - base[b]; });
    for (std::size_t i = 0; i < order.size() && short_by > 0; ++i, --short_by) base[order[i]] += 1;
    return base;
}

// init_centroid's row of `options` in loop-costs.csv.
std::map<std::string, std::string> init_centroid_row(const std::string& options) {
    const std::string path =
        std::string(LNT_SOURCE_DIR) + "/models/microblaze/calibration/loop-costs.csv";
    std::vector<std::string> header;
    for (const std::string& line : lnt::test::lines_of(lnt::test::read_file(path))) {
        if (line.rfind("#", 0) == 0) continue;
        std::vector<std::string> fields;
        std::stringstream in(line);
        for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
        if (header.empty()) {
            header = fields;
            continue;
        }
        fields.resize(header.size());
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = fields[i];
        if (row["options"] == options && row["term"] == "init_centroid") return row;
    }
    ADD_FAILURE() << path << ": no init_centroid row of option set " << options;
    return {};
}

// S4's cycles per frame on a PU charging option set `options`' measurement for K centroids.
double predicted_s4(const std::string& options, int k, bool divider) {
    const auto row = init_centroid_row(options);
    if (row.empty()) return 0;
    const std::vector<double> trip = whole_instructions(row, "measured_"),
                              report = whole_instructions(row, "report_");
    double cycles = 0;
    for (std::size_t c = 0; c < classes.size(); ++c)
        cycles += (k * trip[c] + report[c]) * class_cycles(classes[c], divider);
    return cycles;
}

// Runs two default synthetic frames through V1 with `sets`; checks PU1's S4 of each frame
// against `predicted` (within a cycle: the charges' fractions carry across the span's ends).
void check_s4(const std::vector<std::string>& sets, double predicted) {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    const auto frames = read_stream("synthetic", p, 2);
    const variant_run run = run_variant("v1", reg, p, frames);
    int seen = 0;
    for (const stage_record& s : run.stages) {
        if (s.stage != "S4" || s.unit != "pu1") continue;
        ++seen;
        EXPECT_NEAR(double(s.end_cycle - s.start_cycle), predicted, 1.0) << "frame " << s.frame;
    }
    EXPECT_EQ(seen, 2) << "S4 on PU1 in each frame";
    std::cout << "S4 predicted " << predicted << " cycles a frame\n";
}

TEST(pu_option_sets, default_pu1_charges_the_firmware_sets_s4) {
    check_s4({}, predicted_s4("firmware", lnt_params{}.k, false));
}

TEST(pu_option_sets, use_div_makes_pu1_charge_the_divider_sets_s4) {
    const double firmware = predicted_s4("firmware", lnt_params{}.k, false),
                 divider = predicted_s4("divider", lnt_params{}.k, true);
    // The measured change (__divsi3 becomes idiv) is far beyond the comparison's cycle: the
    // two tables cannot pass for each other.
    EXPECT_GT(firmware - divider, 100.0);
    std::cout << "S4: firmware set " << firmware << ", divider set " << divider << " cycles ("
              << 100.0 * (divider / firmware - 1.0) << " %)\n";
    check_s4({"v1.pu1.use_div=true"}, divider);
}

} // namespace
