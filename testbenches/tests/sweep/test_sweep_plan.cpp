// The sweep's plan, cache keys, Pareto front and results files, without running a point: the
// grid's cross product, the seeded draws, the checks made before any point runs.
#include "support/temp_dir.hpp"
#include "sweep/cache.hpp"
#include "sweep/pareto.hpp"
#include "sweep/plan.hpp"
#include "sweep/results.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

using namespace lnt::sweep;

namespace {

// Two made-up variants: "a" declares both swept keys, "b" only the first.
std::map<std::string, declared_params> two_variants() {
    return {{"a", {{"x.n", {"int"}}, {"x.f", {"real"}}, {"x.s", {"string"}}}},
            {"b", {{"x.n", {"int"}}}}};
}

std::vector<std::string> sets_text(const point& p) {
    std::vector<std::string> t;
    for (const auto& [k, v] : p.sets) t.push_back(k + "=" + v);
    return t;
}

std::string usage_error_of(const std::vector<std::string>& args) {
    try {
        parse_options(args);
    } catch (const usage_error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(SweepPlan, GridIsTheCrossProductLastKeyFastest) {
    const sweep_options o = parse_options(
        {"--variant", "a", "--grid", "x.n=1,2,3", "--grid", "x.f=0.5,2", "--out", "d"});
    const std::vector<point> pts = expand(o, two_variants());
    ASSERT_EQ(pts.size(), 6u);
    const std::vector<std::vector<std::string>> want = {{"x.n=1", "x.f=0.5"}, {"x.n=1", "x.f=2"},
                                                        {"x.n=2", "x.f=0.5"}, {"x.n=2", "x.f=2"},
                                                        {"x.n=3", "x.f=0.5"}, {"x.n=3", "x.f=2"}};
    for (std::size_t i = 0; i < pts.size(); ++i) {
        EXPECT_EQ(pts[i].variant, "a");
        EXPECT_EQ(sets_text(pts[i]), want[i]) << i;
    }
}

TEST(SweepPlan, AVariantTakesOnlyTheKeysItDeclares) {
    const sweep_options o = parse_options(
        {"--variant", "a,b", "--grid", "x.n=1,2", "--grid", "x.f=0.5,2", "--out", "d"});
    const std::vector<point> pts = expand(o, two_variants());
    // a: 2 x 2; b: x.f is not b's, so its two x.f values are one point each x.n.
    ASSERT_EQ(pts.size(), 6u);
    EXPECT_EQ(pts[4].variant, "b");
    EXPECT_EQ(sets_text(pts[4]), std::vector<std::string>{"x.n=1"});
    EXPECT_EQ(sets_text(pts[5]), std::vector<std::string>{"x.n=2"});
}

TEST(SweepPlan, RandomDrawsAreReproducibleAndInRange) {
    auto draw = [](const std::string& seed) {
        const sweep_options o =
            parse_options({"--variant", "a", "--random", "50", "--seed", seed, "--range", "x.n=3:9",
                           "--range", "x.f=-1:2.5", "--out", "d"});
        return expand(o, two_variants());
    };
    const std::vector<point> one = draw("7"), again = draw("7"), other = draw("8");
    ASSERT_EQ(one.size(), 50u); // no two of 50 draws of a real coincide
    std::set<std::string> ints;
    for (std::size_t i = 0; i < one.size(); ++i) {
        EXPECT_EQ(sets_text(one[i]), sets_text(again[i])) << i;
        ASSERT_EQ(one[i].sets.size(), 2u);
        const long n = std::stol(one[i].sets[0].second);
        EXPECT_EQ(std::to_string(n), one[i].sets[0].second); // a whole number, for an int
        EXPECT_GE(n, 3);
        EXPECT_LE(n, 9);
        ints.insert(one[i].sets[0].second);
        const double f = std::stod(one[i].sets[1].second);
        EXPECT_GE(f, -1.0);
        EXPECT_LT(f, 2.5);
    }
    EXPECT_EQ(ints.size(), 7u) << "50 draws of 3..9 reach every value";
    std::size_t same = 0;
    for (std::size_t i = 0; i < one.size(); ++i) same += sets_text(one[i]) == sets_text(other[i]);
    EXPECT_LT(same, 5u) << "another seed draws other points";
}

TEST(SweepPlan, GridAndDrawsCombine) {
    const sweep_options o = parse_options({"--variant", "a", "--grid", "x.n=1,2", "--random", "3",
                                           "--range", "x.f=0:1", "--out", "d"});
    const std::vector<point> pts = expand(o, two_variants());
    ASSERT_EQ(pts.size(), 6u);
    // The same three draws under each grid value.
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(pts[i].sets[0].second, "1");
        EXPECT_EQ(pts[i + 3].sets[0].second, "2");
        EXPECT_EQ(pts[i].sets[1].second, pts[i + 3].sets[1].second);
    }
}

TEST(SweepPlan, BadInputIsAnErrorNamingIt) {
    EXPECT_NE(usage_error_of({"--grid", "x.n=1", "--out", "d"}).find("--variant"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--grid", "x.n=1"}).find("--out"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--grid", "x.n", "--out", "d"}).find("KEY=A,B,C"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--grid", "x.n=1,,2", "--out", "d"})
                  .find("x.n: an empty value"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--grid", "x.n=1,1", "--out", "d"})
                  .find("'1' is given twice"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--grid", "x.n=1", "--grid", "x.n=2", "--out", "d"})
                  .find("'x.n' is swept twice"),
              std::string::npos);
    EXPECT_NE(
        usage_error_of({"--variant", "a", "--random", "2", "--range", "x.n=5:2", "--out", "d"})
            .find("--range x.n: LO 5 > HI 2"),
        std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--random", "2", "--out", "d"}).find("--range"),
              std::string::npos);
    EXPECT_NE(
        usage_error_of({"--variant", "a", "--range", "x.n=1:2", "--out", "d"}).find("--random"),
        std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "golden", "--out", "d"}).find("simulated"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--pareto", "S1.mean_us,speed", "--out", "d"})
                  .find("'speed' is not a results.csv metric"),
              std::string::npos);
    EXPECT_NE(usage_error_of({"--variant", "a", "--bogus", "--out", "d"}).find("'--bogus'"),
              std::string::npos);

    auto expand_error = [](const std::vector<std::string>& args) -> std::string {
        try {
            expand(parse_options(args), two_variants());
        } catch (const usage_error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(expand_error({"--variant", "a,b", "--grid", "x.nope=1", "--out", "d"})
                  .find("unknown parameter 'x.nope': not a parameter of a, b"),
              std::string::npos);
    EXPECT_NE(expand_error({"--variant", "a", "--random", "1", "--range", "x.s=1:2", "--out", "d"})
                  .find("a string parameter cannot be drawn"),
              std::string::npos);
    EXPECT_NE(
        expand_error({"--variant", "a", "--random", "1", "--range", "x.n=1:2.5", "--out", "d"})
            .find("whole bounds"),
        std::string::npos);
}

// A hand-checked front on (latency, fps), fps maximised:
//   p0 (10, 5)  front: nothing has latency <= 10 and fps >= 5 but itself
//   p1 (12, 5)  dominated by p0
//   p2 (20, 9)  front: the best fps
//   p3 (8, 2)   front: the best latency
//   p4 (20, 9)  front: equal to p2, so neither dominates the other
//   p5 (15, 8)  front: p2 has more fps but more latency
//   p6 (16, 7)  dominated by p5
//   p7 failed   no mark
TEST(SweepPareto, MarksExactlyTheNonDominatedPoints) {
    const std::vector<std::pair<double, double>> values = {{10, 5}, {12, 5}, {20, 9}, {8, 2},
                                                           {20, 9}, {15, 8}, {16, 7}};
    std::vector<point_result> results;
    for (const auto& [latency, fps] : values) {
        point_result r;
        r.ok = true;
        r.summary = {{"frame_latency", {{"mean_us", latency}}}, {"achieved_fps", fps}};
        results.push_back(r);
    }
    results.emplace_back(); // failed
    const std::vector<std::optional<bool>> marks =
        pareto_marks(results, {{"frame_latency.mean_us", false}, {"achieved_fps", true}});
    const std::vector<std::optional<bool>> want = {true, false, true,  true,
                                                   true, true,  false, std::nullopt};
    EXPECT_EQ(marks, want);

    // Both minimised, the same numbers: p3 (8, 2) is the lowest of both, so it dominates every
    // other point.
    const std::vector<std::optional<bool>> both_min =
        pareto_marks(results, {{"frame_latency.mean_us", false}, {"achieved_fps", false}});
    EXPECT_EQ(both_min, (std::vector<std::optional<bool>>{false, false, false, true, false, false,
                                                          false, std::nullopt}));
}

TEST(SweepPareto, APointWithoutTheObjectiveIsNotCompared) {
    point_result has, lacks;
    has.ok = lacks.ok = true;
    has.summary = {{"stages", {{"S1", {{"mean_us", 5.0}}}}}, {"achieved_fps", 1.0}};
    lacks.summary = {{"stages", {{"P1", {{"mean_us", 1.0}}}}}, {"achieved_fps", 9.0}};
    const auto marks = pareto_marks({has, lacks}, {{"S1.mean_us", false}, {"achieved_fps", true}});
    EXPECT_EQ(marks, (std::vector<std::optional<bool>>{true, std::nullopt}));
}

TEST(SweepResults, CsvHasARowAPointWithTheSummaryValues) {
    const sweep_options o = parse_options({"--variant", "a", "--grid", "x.n=1,2", "--out", "d"});
    point_result ok, failed;
    ok.where = {"a", {{"x.n", "1"}}};
    ok.ok = true;
    ok.exit_code = 0;
    ok.summary = {{"outcome", "masked"},
                  {"achieved_fps", 1.25},
                  {"steady_state_fps", 1.5},
                  {"deadline_misses", 2},
                  {"dropped_frames", {3, 4}},
                  {"stages", {{"S10", {{"mean_cycles", 7}}}, {"S2", {{"mean_cycles", 9}}}}}};
    failed.where = {"a", {{"x.n", "2"}}};
    failed.error = "lnt-sim run: exit 1: bad, \"quoted\"";
    const std::string csv = results_csv(o, {ok, failed}, {});
    const std::string header = csv.substr(0, csv.find('\n'));
    EXPECT_EQ(header.rfind("variant,x.n,status,exit_code,outcome,achieved_fps,steady_state_fps,"
                           "deadline_misses,dropped_frames,processing_latency.mean_cycles",
                           0),
              0u)
        << header;
    // S2 before S10, then the error last.
    EXPECT_LT(header.find("S2.mean_cycles"), header.find("S10.mean_cycles"));
    EXPECT_EQ(header.substr(header.size() - 6), ",error");
    const std::string row1 =
        csv.substr(header.size() + 1, csv.find('\n', header.size() + 1) - header.size() - 1);
    EXPECT_EQ(row1.rfind("a,1,ok,0,masked,1.25,1.5,2,2,", 0), 0u) << row1;
    EXPECT_NE(csv.find("\na,2,failed,,,"), std::string::npos) << csv;
    EXPECT_NE(csv.find(",\"lnt-sim run: exit 1: bad, \"\"quoted\"\"\"\n"), std::string::npos)
        << csv;
}

TEST(SweepCache, KeysAreStableAndCheckedOnRead) {
    // FNV-1a's published test values.
    EXPECT_EQ(hex(stable_hash("")), "cbf29ce484222325");
    EXPECT_EQ(hex(stable_hash("a")), "af63dc4c8601ec8c");
    EXPECT_EQ(hex(stable_hash("foobar")), "85944171f73967e8");
    // The canonical description does not depend on the order keys were given in.
    const nlohmann::json a = {{"variant", "v1"}, {"parameters", {{"b", "2"}, {"a", "1"}}}};
    nlohmann::json b = nlohmann::json::object();
    b["parameters"]["a"] = "1";
    b["parameters"]["b"] = "2";
    b["variant"] = "v1";
    EXPECT_EQ(canonical(a), canonical(b));

    const lnt::test::temp_dir dir("lnt_sweep");
    const result_cache cache(dir / "cache");
    EXPECT_FALSE(cache.find("result", "k1"));
    cache.store("result", "k1", {{"x", 1}});
    ASSERT_TRUE(cache.find("result", "k1"));
    EXPECT_EQ((*cache.find("result", "k1"))["x"], 1);
    // Another description in the file k1's hash names (a collision, made by hand) is not k1's.
    {
        std::ofstream f(cache.path("result", "k1"));
        f << nlohmann::json{{"key", "k2"}, {"value", {{"x", 2}}}}.dump();
    }
    EXPECT_FALSE(cache.find("result", "k1"));
    {
        std::ofstream f(cache.path("result", "k1"));
        f << "{\"key\": \"k1\", \"val"; // cut short
    }
    EXPECT_FALSE(cache.find("result", "k1"));
}

TEST(SweepCache, InputIdentityFollowsTheContents) {
    EXPECT_EQ(input_identity("synthetic"), "synthetic:1");
    EXPECT_EQ(input_identity("synthetic:5"), "synthetic:5");
    const lnt::test::temp_dir dir("lnt_sweep");
    std::ofstream(dir / "a.png") << "one";
    const std::string before = input_identity(dir.str());
    std::ofstream(dir / "a.png") << "two";
    EXPECT_NE(input_identity(dir.str()), before);
    EXPECT_THROW(input_identity(dir / "missing"), std::runtime_error);
}
