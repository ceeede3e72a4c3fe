// The MicroBlaze calibration table (models/microblaze/calibration/loop-costs.csv, written by
// scripts/microblaze-calibrate.py from QEMU's counts of the cross-compiled kernels).
//
// Without the toolchain: the script's attribution and fit recover made-up costs exactly; the
// committed table is complete and its model columns are loop_costs.cpp's (a changed mix needs a
// new calibration). With the toolchain (scripts/microblaze-toolchain.sh has built it,
// qemu-microblazeel is there): the calibration of the firmware's option set on two frames
// writes such a table (minutes on a loaded machine: QEMU logs every instruction).
#include "models/microblaze/instructions.hpp"
#include "models/microblaze/loop_costs.hpp"

#include "lnt/loops.hpp"
#include "support/run_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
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

// Every loop of loops.hpp in every option set, the rows well formed.
void check_complete(const table& t) {
    ASSERT_FALSE(t.rows.empty());
    for (const char* c : {"options", "kernel", "term", "stage", "calls", "trips", "status",
                          "measured_instructions", "model_instructions"})
        EXPECT_NE(std::find(t.header.begin(), t.header.end(), c), t.header.end()) << c;
    std::map<std::string, std::multiset<std::string>> covered; // option set -> loops
    for (const auto& row : t.rows) {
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
        EXPECT_TRUE((std::set<std::string>{"measured", "measured_with_call", "int128_as_int64",
                                           "not_identifiable", "not_exercised"})
                        .count(status))
            << status;
        if (status == "not_exercised") {
            EXPECT_EQ(number(row, "trips"), 0) << first;
        }
        if (status.rfind("measured", 0) == 0 || status == "int128_as_int64") {
            double sum = 0;
            for (const std::string& c : classes) sum += number(row, "measured_" + c);
            EXPECT_NEAR(number(row, "measured_instructions"), sum, 0.011 * classes.size()) << first;
            EXPECT_GT(number(row, "trips"), 0) << first;
        }
    }
    EXPECT_TRUE(covered.count("firmware")) << "the firmware's option set";
    // A loop is in one term, but hist_pixel (hist_found + hist_new trips) is in two.
    for (const auto& [options, loops] : covered)
        for (const auto& info : lnt::loop_infos)
            EXPECT_EQ(loops.count(info.name), std::string(info.name) == "hist_pixel" ? 2u : 1u)
                << options << ": " << info.name;
}

// The model columns are loop_costs.cpp's sequences as they are now.
void check_model_columns(const table& t) {
    ASSERT_FALSE(t.rows.empty());
    for (const auto& row : t.rows) {
        std::vector<double> expected(lnt::models::op_count, 0);
        for (const std::string& l : split(row.at("term"), '+'))
            for (std::size_t i = 0; i < lnt::loop_count; ++i)
                if (l == lnt::loop_infos[i].name)
                    for (const auto& in : lnt::models::loop_costs()[i].sequence)
                        expected[static_cast<std::size_t>(in.cls)] += in.count;
        double total = 0;
        for (std::size_t c = 0; c < lnt::models::op_count; ++c) {
            const std::string name = lnt::models::op_name(static_cast<lnt::models::op>(c));
            EXPECT_EQ(number(row, "model_" + name), expected[c])
                << row.at("term") << " " << name << ": loop_costs.cpp changed since the "
                << "calibration (rerun scripts/microblaze-calibrate.py)";
            total += expected[c];
        }
        EXPECT_EQ(number(row, "model_instructions"), total) << row.at("term");
    }
}

const std::string committed_table =
    std::string(LNT_SOURCE_DIR) + "/models/microblaze/calibration/loop-costs.csv";

TEST(calibration, committed_table_covers_every_loop) {
    check_complete(read_table(read_file(committed_table)));
}

TEST(calibration, committed_model_columns_are_the_loop_tables_sequences) {
    check_model_columns(read_table(read_file(committed_table)));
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
    const auto r = lnt::test::run_command("/usr/bin/python3",
                                          {repo + "/scripts/microblaze-calibrate.py", "--options",
                                           "firmware", "--frames", "2", "--out", out.str()});
    ASSERT_EQ(r.code, 0) << lnt::test::describe(r);
    const table fresh = read_table(read_file(out / "loop-costs.csv"));
    check_complete(fresh);
    check_model_columns(fresh);
}

} // namespace
