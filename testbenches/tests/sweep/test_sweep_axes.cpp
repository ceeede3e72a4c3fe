// Two kinds of sweep dimension beyond one parameter a grid: tied keys (--grid KEY1,KEY2=A,B sets
// every key to each value, as one dimension) and the input (--grid input=SRC,SRC: a point a
// source). The plan in-process, then one small sweep of the real binary: V1, 1 frame a point,
// two depths of the synthetic source x two tied PU clocks.
#include "support/temp_dir.hpp"
#include "sweep/cache.hpp"
#include "sweep/plan.hpp"
#include "sweep/results.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

using namespace lnt::sweep;
namespace fs = std::filesystem;

namespace {

// "a" declares both tied keys, "b" only the first.
std::map<std::string, declared_params> two_variants() {
    return {{"a", {{"x.n", {"int"}}, {"x.m", {"int"}}, {"x.f", {"real"}}}},
            {"b", {{"x.n", {"int"}}}}};
}

std::vector<std::string> described(const point& p) {
    std::vector<std::string> t = {p.variant};
    for (const auto& [k, v] : p.sets) t.push_back(k + "=" + v);
    if (!p.input.empty()) t.push_back("input=" + p.input);
    return t;
}

std::string usage_error_of(const std::vector<std::string>& args) {
    try {
        expand(parse_options(args), two_variants());
    } catch (const usage_error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(SweepAxes, ATieSetsEachDeclaredKeyToTheSameValue) {
    const sweep_options o =
        parse_options({"--variant", "a,b", "--grid", "x.n,x.m=1,2", "--out", "d"});
    EXPECT_EQ(swept_keys(o), (std::vector<std::string>{"x.n", "x.m"}));
    const std::vector<point> pts = expand(o, two_variants());
    const std::vector<std::vector<std::string>> want = {
        {"a", "x.n=1", "x.m=1"}, {"a", "x.n=2", "x.m=2"}, {"b", "x.n=1"}, {"b", "x.n=2"}};
    ASSERT_EQ(pts.size(), want.size());
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(described(pts[i]), want[i]) << i;
}

TEST(SweepAxes, TheInputIsADimensionOfTheGrid) {
    const sweep_options o =
        parse_options({"--variant", "a,b", "--grid", "input=synthetic:1:depth=16,synthetic:2",
                       "--grid", "x.f=0.5,2", "--out", "d"});
    EXPECT_EQ(swept_keys(o), (std::vector<std::string>{"input", "x.f"}));
    const std::vector<point> pts = expand(o, two_variants());
    // a: 2 inputs x 2 values; b does not declare x.f: one point an input.
    const std::vector<std::vector<std::string>> want = {
        {"a", "x.f=0.5", "input=synthetic:1:depth=16"},
        {"a", "x.f=2", "input=synthetic:1:depth=16"},
        {"a", "x.f=0.5", "input=synthetic:2"},
        {"a", "x.f=2", "input=synthetic:2"},
        {"b", "input=synthetic:1:depth=16"},
        {"b", "input=synthetic:2"}};
    ASSERT_EQ(pts.size(), want.size());
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(described(pts[i]), want[i]) << i;
    EXPECT_EQ(point_input(o, pts[2]), "synthetic:2");
    EXPECT_EQ(swept_value(pts[2], "input"), "synthetic:2");
    EXPECT_EQ(swept_value(pts[2], "x.f"), "0.5");
    EXPECT_EQ(swept_value(pts[4], "x.f"), "");
    // Without the grid a point reads --input.
    const sweep_options plain = parse_options(
        {"--variant", "a", "--input", "synthetic:3", "--grid", "x.n=1", "--out", "d"});
    EXPECT_EQ(point_input(plain, expand(plain, two_variants())[0]), "synthetic:3");

    point_result r;
    r.where = pts[1];
    r.ok = true;
    r.exit_code = 0;
    r.summary = {{"outcome", "masked"}};
    const std::string csv = results_csv(o, {r}, {});
    EXPECT_EQ(csv.rfind("variant,input,x.f,status,", 0), 0u) << csv;
    EXPECT_NE(csv.find("\na,synthetic:1:depth=16,2,ok,0,masked,"), std::string::npos) << csv;
    const nlohmann::json j = nlohmann::json::parse(results_jsonl({r}, {}));
    EXPECT_EQ(j["input"], "synthetic:1:depth=16");
    EXPECT_EQ(j["set"], (nlohmann::json{{"x.f", "2"}}));
}

TEST(SweepAxes, BadTiesAndInputsAreErrorsNamingThem) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
        {{"--grid", "x.n,,x.m=1"}, "--grid 'x.n,,x.m': an empty key in the tie"},
        {{"--grid", "x.n,x.n=1"}, "--grid 'x.n,x.n': 'x.n' is tied twice"},
        {{"--grid", "x.n,x.m=1", "--grid", "x.m=2"}, "--grid: 'x.m' is swept twice"},
        {{"--grid", "input,x.n=1"}, "input cannot be tied to parameters"},
        {{"--grid", "x.n,x.zz=1"}, "unknown parameter 'x.zz'"},
        {{"--input", "synthetic", "--grid", "input=synthetic:2"},
         "--input and --grid input=...: give the sources in one of them"},
        {{"--random", "2", "--range", "input=1:2"}, "--range input: the input is swept by"},
        {{"--grid", "input=synthetic:1,synthetic:1"}, "'synthetic:1' is given twice"}};
    for (const auto& [args, why] : bad) {
        std::vector<std::string> all = {"--variant", "a", "--out", "d"};
        all.insert(all.end(), args.begin(), args.end());
        const std::string e = usage_error_of(all);
        EXPECT_NE(e.find(why), std::string::npos) << args.back() << " -> '" << e << "'";
    }
    // The cache knows one spelling of a synthetic source, and refuses a malformed one.
    EXPECT_EQ(input_identity("synthetic:01:depth=016"), "synthetic:1:depth=16");
    EXPECT_EQ(input_identity("synthetic:depth=16"), "synthetic:1:depth=16");
    try {
        input_identity("synthetic:1:depth=0");
        ADD_FAILURE() << "depth=0 was taken";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("synthetic:1:depth=0: the depth must be"),
                  std::string::npos)
            << e.what();
    }
}

// ---- the real binary ------------------------------------------------------------------------

namespace {

struct temp_dir : lnt::test::temp_dir {
    temp_dir() : lnt::test::temp_dir("lnt_sweep_axes") {}
};

struct result {
    int code = -1;
    std::string out;
};

result lnt_sim(const std::string& args) {
    const std::string cmd = std::string(LNT_SIM_BINARY) + " " + args + " 2>&1";
    result r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    auto split = [](const std::string& l) {
        std::vector<std::string> f;
        std::stringstream ss(l);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        return f;
    };
    std::vector<std::map<std::string, std::string>> rows;
    if (lines.empty()) return rows;
    const std::vector<std::string> header = split(lines[0]);
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const std::vector<std::string> f = split(lines[i]);
        std::map<std::string, std::string> row;
        for (std::size_t k = 0; k < header.size() && k < f.size(); ++k) row[header[k]] = f[k];
        rows.push_back(row);
    }
    return rows;
}

} // namespace

TEST(SweepAxes, DepthsAndTiedClocksReachThePoints) {
    const temp_dir dir;
    // V1's processor clock: its PUs and every memory on their local buses, which they clock
    // (the model refuses them apart).
    std::vector<std::string> keys;
    for (const char* pu : {"pu0", "pu1", "pu2", "pu3"})
        keys.insert(keys.end(), {pu, std::string(pu) + ".lmb"});
    for (const char* memory : {"ba", "bb", "da", "db", "pa", "pb", "m", "pu2_ma", "pu2_mb", "pu2_k",
                               "pu3_ma", "pu3_mb", "pu3_k"})
        keys.push_back(memory);
    std::string clocks, sets;
    for (const std::string& k : keys) {
        clocks += (clocks.empty() ? "v1." : ",v1.") + k + ".clock_mhz";
        sets += " --set v1." + k + ".clock_mhz=50";
    }
    const result r = lnt_sim("sweep --variant v1 --frames 1 -j 2 --grid "
                             "input=synthetic:2:depth=16,synthetic:2:depth=512 --grid " +
                             clocks + "=100,50 --out " + (dir / "s"));
    ASSERT_EQ(r.code, 0) << r.out;
    const auto rows = read_csv(dir / "s/results.csv");
    ASSERT_EQ(rows.size(), 4u);
    const std::vector<std::pair<std::string, std::string>> want = {{"synthetic:2:depth=16", "100"},
                                                                   {"synthetic:2:depth=16", "50"},
                                                                   {"synthetic:2:depth=512", "100"},
                                                                   {"synthetic:2:depth=512", "50"}};
    std::ifstream jsonl(dir / "s/results.jsonl");
    for (std::size_t i = 0; i < rows.size(); ++i) {
        SCOPED_TRACE("point " + std::to_string(i));
        EXPECT_EQ(rows[i].at("status"), "ok");
        EXPECT_EQ(rows[i].at("input"), want[i].first);
        for (const std::string& k : keys)
            EXPECT_EQ(rows[i].at("v1." + k + ".clock_mhz"), want[i].second);
        std::string line;
        ASSERT_TRUE(std::getline(jsonl, line));
        const nlohmann::json j = nlohmann::json::parse(line);
        EXPECT_EQ(j["input"], want[i].first);
        EXPECT_EQ(j["summary"]["hist_depth"]["min"], i < 2 ? 16 : 512);
        EXPECT_EQ(j["summary"]["hist_depth"]["max"], i < 2 ? 16 : 512);
        EXPECT_EQ(j["summary"]["clock_mhz"], std::stod(want[i].second));
    }
    // A deeper histogram, a longer S2; a clock half as fast, the same cycles in twice the time.
    EXPECT_LT(std::stod(rows[0].at("S2.mean_cycles")), std::stod(rows[2].at("S2.mean_cycles")));
    EXPECT_EQ(rows[0].at("S2.mean_cycles"), rows[1].at("S2.mean_cycles"));
    EXPECT_DOUBLE_EQ(std::stod(rows[1].at("S2.mean_us")), 2 * std::stod(rows[0].at("S2.mean_us")));
    // The point is the run `lnt-sim run` makes with that input and those --set.
    const result own = lnt_sim("run --variant v1 --frames 1 --input synthetic:2:depth=512" + sets +
                               " --out " + (dir / "own"));
    ASSERT_EQ(own.code, 0) << own.out;
    std::ifstream summary(dir / "own/summary.json");
    const nlohmann::json v = nlohmann::json::parse(summary)["variants"][0];
    EXPECT_EQ(v["stages"]["S2"]["mean_cycles"].dump(), rows[3].at("S2.mean_cycles"));
    EXPECT_EQ(v["processing_latency"]["mean_cycles"].dump(),
              rows[3].at("processing_latency.mean_cycles"));
}
