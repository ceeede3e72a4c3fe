// The MicroBlaze calibration (models/microblaze/calibration/*.csv, written by
// scripts/microblaze-calibrate.py from QEMU's counts of the cross-compiled kernels).
//
// Without the toolchain: the script's attribution and fit recover made-up costs exactly; the
// committed loop table is complete; the instructions the model charges per stage on the
// calibration frames (loop_costs.cpp's sequences times the trips, its per-report instructions
// times the reports) are the measured ones of stage-counts.csv, for each option set a PU can
// select; each firmware loop's charged sequence is its measurement on hal.cpp. With the toolchain
// (scripts/microblaze-toolchain.sh has built it, qemu-microblazeel is there): the calibration of
// the firmware's option set on one frame writes such tables (minutes on a loaded machine: QEMU
// logs every instruction).
#include "models/microblaze/instructions.hpp"
#include "models/microblaze/loop_costs.hpp"

#include "lnt/loops.hpp"
#include "support/run_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using lnt::test::lines_of;
using lnt::test::read_file;

// The instruction classes of the table's columns: the model's own (instructions.hpp).
const std::vector<std::string> classes = [] {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < lnt::models::op_count; ++i)
        names.push_back(lnt::models::op_name(static_cast<lnt::models::op>(i)));
    return names;
}();

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::stringstream in(s);
    for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
    if (!s.empty() && s.back() == sep) parts.emplace_back();
    return parts;
}

struct table {
    std::vector<std::string> comments, header;
    std::vector<std::map<std::string, std::string>> rows;
};

table read_table(const std::string& text) {
    table t;
    for (const std::string& line : lines_of(text)) {
        if (line.rfind("#", 0) == 0) {
            t.comments.push_back(line);
        } else if (t.header.empty()) {
            t.header = split(line, ',');
        } else {
            const std::vector<std::string> fields = split(line, ',');
            EXPECT_EQ(fields.size(), t.header.size()) << line;
            std::map<std::string, std::string> row;
            for (std::size_t i = 0; i < fields.size() && i < t.header.size(); ++i)
                row[t.header[i]] = fields[i];
            t.rows.push_back(row);
        }
    }
    return t;
}

double number(const std::map<std::string, std::string>& row, const std::string& column) {
    const std::string& text = row.at(column);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    EXPECT_TRUE(!text.empty() && *end == '\0') << column << " = '" << text << "'";
    return v;
}

// The firmware's loops (loop_costs.hpp's firmware_loop entries, in their order).
std::vector<std::string> firmware_loops() {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < lnt::models::firmware_loop_count; ++i)
        names.push_back(lnt::models::cost_of(lnt::models::firmware_loop(i)).name);
    return names;
}

// A firmware loop's row: stage 0, measured under QEMU or counted in the linked ELF.
void check_firmware_row(const std::map<std::string, std::string>& row) {
    const std::string term = row.at("term");
    const std::vector<std::string> names = firmware_loops();
    EXPECT_TRUE(std::count(names.begin(), names.end(), term)) << "unknown firmware loop " << term;
    EXPECT_EQ(number(row, "stage"), 0) << term;
    EXPECT_TRUE((std::set<std::string>{"measured", "counted_from_elf", "measured_and_elf"})
                    .count(row.at("status")))
        << term << ": " << row.at("status");
    double sum = 0;
    for (const std::string& c : classes) sum += number(row, "measured_" + c);
    EXPECT_NEAR(number(row, "measured_instructions"), sum, 0.011 * classes.size()) << term;
    EXPECT_GT(sum, 0) << term;
}

// Every loop of loops.hpp and every firmware loop in every option set, the rows well formed.
void check_complete(const table& t) {
    ASSERT_FALSE(t.rows.empty());
    for (const char* c : {"options", "kernel", "term", "stage", "calls", "trips", "status",
                          "measured_instructions", "report_instructions"})
        EXPECT_NE(std::find(t.header.begin(), t.header.end(), c), t.header.end()) << c;
    std::map<std::string, std::multiset<std::string>> covered, firmware; // option set -> loops
    for (const auto& row : t.rows) {
        if (row.at("kernel") == "firmware") {
            check_firmware_row(row);
            firmware[row.at("options")].insert(row.at("term"));
            continue;
        }
        for (const std::string& l : split(row.at("term"), '+'))
            covered[row.at("options")].insert(l);
        const std::string first = split(row.at("term"), '+').front();
        bool known = false;
        for (const auto& info : lnt::loop_infos)
            if (first == info.name) {
                known = true;
                EXPECT_EQ(number(row, "stage"), info.stage) << first;
            }
        EXPECT_TRUE(known) << "unknown loop " << first;
        const std::string status = row.at("status");
        EXPECT_TRUE((std::set<std::string>{"measured", "measured_with_call", "not_identifiable",
                                           "not_exercised"})
                        .count(status))
            << status;
        if (status == "not_exercised") {
            EXPECT_EQ(number(row, "trips"), 0) << first;
        }
        if (status.rfind("measured", 0) == 0) {
            double sum = 0;
            for (const std::string& c : classes) sum += number(row, "measured_" + c);
            EXPECT_NEAR(number(row, "measured_instructions"), sum, 0.011 * classes.size()) << first;
            EXPECT_GT(number(row, "trips"), 0) << first;
        }
    }
    EXPECT_TRUE(covered.count("firmware")) << "the firmware's option set";
    // A loop is in one term, but hist_pixel (hist_found + hist_new trips) is in two.
    for (const auto& [options, loops] : covered) {
        for (const auto& info : lnt::loop_infos)
            EXPECT_EQ(loops.count(info.name), std::string(info.name) == "hist_pixel" ? 2u : 1u)
                << options << ": " << info.name;
        for (const std::string& l : firmware_loops())
            EXPECT_EQ(firmware[options].count(l), 1u) << options << ": " << l;
    }
}

const std::string committed_table =
    std::string(LNT_SOURCE_DIR) + "/models/microblaze/calibration/loop-costs.csv";

TEST(calibration, committed_table_covers_every_loop) {
    check_complete(read_table(read_file(committed_table)));
}

// Charged per stage and frame: loop_costs.cpp's per-trip sequence (view accesses included: the
// views charge them) times the trips, its per-report instructions times the reports.
double charged(const std::string& loops, const std::vector<lnt::models::loop_cost>& table) {
    double total = 0;
    for (const std::string& item : split(loops, ' ')) {
        const std::vector<std::string> f = split(item, ':'); // loop:trips:reports
        EXPECT_EQ(f.size(), 3u) << item;
        if (f.size() != 3) continue;
        bool known = false;
        for (std::size_t i = 0; i < lnt::loop_count; ++i) {
            if (f[0] != lnt::loop_infos[i].name) continue;
            known = true;
            const lnt::models::loop_cost& c = table[i];
            uint32_t per_trip = 0;
            for (const auto& in : c.sequence) per_trip += in.count;
            total += std::stod(f[1]) * per_trip + std::stod(f[2]) * c.per_report.instructions();
        }
        EXPECT_TRUE(known) << "unknown loop " << f[0];
    }
    return total;
}

const std::string committed_stages =
    std::string(LNT_SOURCE_DIR) + "/models/microblaze/calibration/stage-counts.csv";

// How close the charges must be to the measured counts, relative, per stage: for one frame and
// summed over all. Exact where every trip and every report takes one path through the compiled
// code (S1). Elsewhere a loop's mean per trip is charged, in whole instructions, and paths
// depend on the data:
//   S2  the histogram's per-pixel split between the fit's terms (14 instructions a frame)
//   S3  roi_var's trip is a byte of a 79-instruction pixel: 26 whole instructions, not 26.33
//   S4  initial_centroids' std::vector: newlib's malloc takes 748 to 1278 instructions a call
//       by the heap's state for the same three centroids (firmware set; the divider set's calls
//       are 451 fewer, the same spread): per frame within that spread, 530 instructions
//   S5  malloc and free of K-means' vectors, __divdi3's loop by the operands, the iterations
//   S6  the CMS vector's allocation; S7 the per-model cost's rounding (575.63 charged as 576);
//   S8  the searches' early exits, the replacements' vector
//   S9  the ground test's early exit by colour; S10 mul_overflow's paths by the operands
struct bound {
    double frame, total;
    double frame_instructions = 0; // instead of `frame`: an absolute bound per frame
};
const std::map<int, bound> bounds = {
    {1, {0, 0}},        {2, {1e-4, 1e-4}},   {3, {0.015, 0.015}}, {4, {0, 0.01, 530}},
    {5, {0.15, 0.01}},  {6, {0.05, 0.005}},  {7, {0.01, 0.005}},  {8, {0.1, 0.005}},
    {9, {0.02, 0.005}}, {10, {0.01, 0.001}},
};

// The option sets a PU selects (microblaze.cpp read_params): firmware by default, divider with
// use_div.
class stage_counts : public ::testing::TestWithParam<const char*> {};

TEST_P(stage_counts, charged_instructions_are_the_measured_ones) {
    const std::string options = GetParam();
    const auto& loop_table = lnt::models::loop_costs(options);
    const table t = read_table(read_file(committed_stages));
    ASSERT_FALSE(t.rows.empty());
    std::map<int, std::pair<double, double>> totals; // stage -> (charged, measured)
    std::set<std::string> sources;
    for (const auto& row : t.rows) {
        if (row.at("options") != options) continue;
        const int stage = int(number(row, "stage"));
        const double measured = number(row, "instructions"),
                     model = charged(row.at("loops"), loop_table);
        sources.insert(row.at("source"));
        totals[stage].first += model;
        totals[stage].second += measured;
        const std::string where =
            row.at("source") + " frame " + row.at("frame") + " S" + std::to_string(stage);
        ASSERT_TRUE(bounds.count(stage)) << where;
        if (bounds.at(stage).frame_instructions > 0)
            EXPECT_NEAR(model, measured, bounds.at(stage).frame_instructions) << where;
        else if (bounds.at(stage).frame == 0)
            EXPECT_EQ(model, measured) << where;
        else
            EXPECT_NEAR(model / measured, 1.0, bounds.at(stage).frame) << where;
    }
    EXPECT_EQ(totals.size(), 10u) << "every stage measured";
    for (const auto& [stage, ct] : totals) {
        std::cout << "S" << stage << ": charged " << ct.first << ", measured " << ct.second << " ("
                  << 100.0 * (ct.first / ct.second - 1.0) << " %)\n";
        EXPECT_NEAR(ct.first / ct.second, 1.0, bounds.at(stage).total)
            << "S" << stage << " over all frames";
    }
    EXPECT_TRUE(sources.count("synthetic")) << "the synthetic frames";
}
INSTANTIATE_TEST_SUITE_P(selected_sets, stage_counts, ::testing::Values("firmware", "divider"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                             return std::string(i.param);
                         });

// Each firmware loop's charged sequence (view and HAL accesses included: those charge them) is
// its measurement on hal.cpp, in whole instructions: the total is the measured one rounded, and
// each class is within one instruction of its measured mean (the rounding keeps the total; a
// class the fit makes negative, a branch that the last trip of an inner loop does not take, is
// charged as none).
TEST(firmware_loops, charged_sequences_are_the_measured_ones) {
    const table t = read_table(read_file(committed_table));
    for (const auto& set : lnt::models::option_sets()) {
        const auto& loop_table = lnt::models::loop_costs(set.name);
        for (std::size_t f = 0; f < lnt::models::firmware_loop_count; ++f) {
            const lnt::models::loop_cost& c = loop_table[lnt::loop_count + f];
            const std::string where = std::string(set.name) + " " + c.name;
            const std::map<std::string, std::string>* row = nullptr;
            for (const auto& r : t.rows)
                if (r.at("options") == set.name && r.at("kernel") == "firmware" &&
                    r.at("term") == c.name)
                    row = &r;
            ASSERT_NE(row, nullptr) << where << ": no row in loop-costs.csv";
            std::array<double, lnt::models::op_count> by_class{};
            for (const auto& i : c.sequence) by_class[std::size_t(i.cls)] += i.count;
            double total = 0;
            for (std::size_t k = 0; k < lnt::models::op_count; ++k) {
                total += by_class[k];
                EXPECT_NEAR(by_class[k], number(*row, "measured_" + classes[k]), 1.0)
                    << where << " " << classes[k];
            }
            EXPECT_EQ(total, std::round(number(*row, "measured_instructions"))) << where;
        }
    }
}

// The firmware loops whose trip is the compiled loop's (a clear's 16-byte block of memset and its
// word loop, a LUT slot, a source the dispatch passes over) measure whole instructions in every
// class: each is charged exactly, class by class. For the firmware set their totals are also
// read off the disassembly of hal.cpp's ELF: memset's block trip is 4 swi, addik, xor, bneid (7);
// its word trip addik, xor, bneid with the swi in the slot (4); the dispatch's trip over a source
// not pending lwi, and, beqi, addik, xor, bnei (6).
TEST(firmware_loops, whole_trips_are_charged_exactly) {
    const table t = read_table(read_file(committed_table));
    const std::map<std::string, double> from_disassembly = {
        {"clear_block", 7}, {"clear_word", 4}, {"irq_source_scan", 6}};
    for (const auto& set : lnt::models::option_sets()) {
        const auto& loop_table = lnt::models::loop_costs(set.name);
        for (const char* name :
             {"clear_block", "clear_word", "lut_store_slot", "lut_load_slot", "irq_source_scan"}) {
            const lnt::models::loop_cost* c = nullptr;
            for (std::size_t f = 0; f < lnt::models::firmware_loop_count; ++f)
                if (std::string(loop_table[lnt::loop_count + f].name) == name)
                    c = &loop_table[lnt::loop_count + f];
            const std::string where = std::string(set.name) + " " + name;
            ASSERT_NE(c, nullptr) << where << ": no table entry";
            const std::map<std::string, std::string>* row = nullptr;
            for (const auto& r : t.rows)
                if (r.at("options") == set.name && r.at("kernel") == "firmware" &&
                    r.at("term") == name)
                    row = &r;
            ASSERT_NE(row, nullptr) << where << ": no row in loop-costs.csv";
            std::array<double, lnt::models::op_count> by_class{};
            for (const auto& i : c->sequence) by_class[std::size_t(i.cls)] += i.count;
            for (std::size_t k = 0; k < lnt::models::op_count; ++k) {
                const double measured = number(*row, "measured_" + classes[k]);
                EXPECT_NEAR(measured, std::round(measured), 0.005) << where << " " << classes[k];
                EXPECT_EQ(by_class[k], std::round(measured)) << where << " " << classes[k];
            }
            // The words a trip clears, by which the firmware divides a clear.
            if (std::string(name) == "clear_block") {
                EXPECT_EQ(by_class[std::size_t(lnt::models::op::store)],
                          lnt::models::clear_block_words)
                    << where;
            }
            const auto expected = from_disassembly.find(name);
            if (std::string(set.name) == "firmware" && expected != from_disassembly.end()) {
                EXPECT_EQ(number(*row, "measured_instructions"), expected->second) << where;
            }
        }
    }
}

// The script's cutting of the log into loops and its fit, on counts made up from known costs
// (scripts/microblaze-calibrate.py --self-test): needs only the host compiler.
TEST(calibration, attribution_and_fit_give_back_known_costs) {
    const auto r = lnt::test::run_command(
        "/usr/bin/python3",
        {std::string(LNT_SOURCE_DIR) + "/scripts/microblaze-calibrate.py", "--self-test"});
    ASSERT_EQ(r.code, 0) << lnt::test::describe(r);
    EXPECT_NE(r.out.find("terms fitted back exactly"), std::string::npos) << r.out;
}

TEST(calibration, calibration_writes_a_complete_current_table) {
    const std::string repo = LNT_SOURCE_DIR;
    const auto found =
        lnt::test::run_command(repo + "/scripts/microblaze-toolchain.sh", {"--print-prefix"});
    if (found.code != 0)
        GTEST_SKIP() << "no MicroBlaze toolchain in " << found.out
                     << "(scripts/microblaze-toolchain.sh builds it; CI does not)";
    if (std::system("command -v qemu-microblazeel >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "qemu-microblazeel is not installed (Debian's qemu-user)";
    const lnt::test::temp_dir out("lnt_mb_calibration");
    const auto r = lnt::test::run_command(
        "/usr/bin/python3", {repo + "/scripts/microblaze-calibrate.py", "--options", "firmware",
                             "--frames", "1", "--shared-frames", "0", "--out", out.str()});
    ASSERT_EQ(r.code, 0) << lnt::test::describe(r);
    check_complete(read_table(read_file(out / "loop-costs.csv")));
    const table stages = read_table(read_file(out / "stage-counts.csv"));
    std::set<double> stage_numbers;
    for (const auto& row : stages.rows) stage_numbers.insert(number(row, "stage"));
    EXPECT_EQ(stage_numbers.size(), 10u) << "a row per stage";
}

} // namespace
