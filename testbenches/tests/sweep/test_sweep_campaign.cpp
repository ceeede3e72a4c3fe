// Soft-error campaigns (lnt-sim sweep --campaign N --targets MEM,...): the options, the targets
// per variant, the seeded draws (in range, reproducible, a memory's share of upsets following
// its size), the Wilson intervals and the table, in-process; then the real binary: a small
// campaign whose table is its points' outcomes, bad input before any point, single upsets whose
// outcome follows from when their memory is used, and the campaign figure.
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"
#include "sweep/campaign.hpp"
#include "sweep/plan.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace fs = std::filesystem;
using namespace lnt::sweep;

namespace {

std::string usage_error_of(const std::vector<std::string>& args) {
    try {
        parse_options(args);
    } catch (const usage_error& e) {
        return e.what();
    }
    return "";
}

template <class F>
std::string usage_error_in(F&& f) {
    try {
        f();
    } catch (const usage_error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(CampaignPlan, OptionsDefaultToTwoFramesAndTakeASeed) {
    const sweep_options o = parse_options(
        {"--variant", "v1,v2", "--campaign", "40", "--targets", "m,v2.ddr", "--out", "d"});
    EXPECT_EQ(o.campaign, 40);
    EXPECT_EQ(o.targets, (std::vector<std::string>{"m", "v2.ddr"}));
    EXPECT_EQ(o.frames, campaign_default_frames);
    EXPECT_EQ(o.seed, 1u);
    const sweep_options s = parse_options({"--variant", "v1", "--campaign", "3", "--targets", "m",
                                           "--seed", "9", "--frames", "1", "--out", "d"});
    EXPECT_EQ(s.seed, 9u);
    EXPECT_EQ(s.frames, 1);
}

TEST(CampaignPlan, BadCountsAndTargetsAreUsageErrors) {
    const std::vector<std::string> base = {"--variant", "v1", "--out", "d"};
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--campaign", "0", "--targets", "m"},
         "--campaign '0': expected a number of upsets >= 1 (a variant)"},
        {{"--campaign", "ten", "--targets", "m"},
         "--campaign 'ten': expected a number of upsets >= 1 (a variant)"},
        {{"--campaign", "10"}, "--campaign N needs --targets MEM[,MEM...]"},
        {{"--targets", "m"}, "--targets names what --campaign N hits: give it"},
        {{"--campaign", "10", "--targets", "m,,ddr"}, "--targets: an empty memory name"},
        {{"--campaign", "10", "--targets", "m,m"}, "--targets: 'm' is named twice"},
        {{"--campaign", "10", "--targets", "m", "--grid", "v1.cdma.burst_beats=8,16"},
         "--campaign runs upsets, not parameter points: leave out --grid, --random and --pareto"},
        {{"--seed", "3", "--grid", "v1.cdma.burst_beats=8,16"},
         "--seed seeds --random or --campaign: give one"},
    };
    for (const auto& [more, want] : cases) {
        std::vector<std::string> args = base;
        args.insert(args.end(), more.begin(), more.end());
        EXPECT_EQ(usage_error_of(args), want);
    }
}

TEST(CampaignPlan, TargetsAreEachVariantsOwnCopies) {
    const std::vector<target_memory> v1 = {{"v1.ddr", 1000}, {"v1.m", 64}, {"v1.pu1.lmb", 32}};
    const std::vector<target_memory> v2 = {{"v2.ddr", 1000}, {"v2.m", 64}};
    const std::vector<std::string> both = {"v1", "v2"};
    auto names = [](const std::vector<target_memory>& t) {
        std::vector<std::string> n;
        for (const target_memory& m : t) n.push_back(m.name + ":" + std::to_string(m.bytes));
        return n;
    };
    EXPECT_EQ(names(resolve_targets({"m", "ddr"}, both, "v1", v1)),
              (std::vector<std::string>{"v1.m:64", "v1.ddr:1000"}));
    EXPECT_EQ(names(resolve_targets({"m", "ddr"}, both, "v2", v2)),
              (std::vector<std::string>{"v2.m:64", "v2.ddr:1000"}));
    // A prefixed name is its variant's only.
    EXPECT_EQ(names(resolve_targets({"v1.pu1.lmb", "m"}, both, "v1", v1)),
              (std::vector<std::string>{"v1.pu1.lmb:32", "v1.m:64"}));
    EXPECT_EQ(names(resolve_targets({"v1.pu1.lmb", "m"}, both, "v2", v2)),
              (std::vector<std::string>{"v2.m:64"}));
    EXPECT_EQ(usage_error_in([&] { resolve_targets({"pu1.lmb"}, both, "v2", v2); }),
              "--targets pu1.lmb: v2 has no memory 'v2.pu1.lmb' (its memories: v2.ddr, v2.m)");
    EXPECT_EQ(usage_error_in([&] { resolve_targets({"v1.m"}, both, "v2", v2); }),
              "--targets: none is v2's (its memories: v2.ddr, v2.m)");
    EXPECT_EQ(usage_error_in([&] {
                  resolve_targets({"m", "v1.m"}, both, "v1", v1);
              }),
              "--targets v1.m: v1.m is named twice");
}

TEST(CampaignPlan, ReadsTheMemoriesOfMapsListing) {
    const std::string map = "address map of v1 (region, base, size, crossbar slave port):\n"
                            "  ddr                0x80000000   536870912  s0\n"
                            "memories with their sizes, mailboxes and FSL links (...):\n"
                            "  v1.ddr  536870912 bytes\n"
                            "  v1.mb_pu0_pu1\n"
                            "  v1.pu1.lmb  65536 bytes\n";
    const std::vector<target_memory> m = read_memories(map);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].name, "v1.ddr");
    EXPECT_EQ(m[0].bytes, 536870912u);
    EXPECT_EQ(m[1].name, "v1.pu1.lmb");
    EXPECT_EQ(m[1].bytes, 65536u);
}

TEST(CampaignDraws, ReproducibleWithASeedAndWithinTheMemoriesAndTheRun) {
    const std::vector<target_memory> targets = {{"v1.a", 300}, {"v1.b", 7}, {"v1.c", 2000}};
    const uint64_t cycles = 123457;
    const std::vector<upset> a = draw_upsets(5, "v1", targets, cycles, 400);
    ASSERT_EQ(a.size(), 400u);
    auto specs = [](const std::vector<upset>& u) {
        std::vector<std::string> s;
        for (const upset& x : u) s.push_back(inject_spec(x));
        return s;
    };
    EXPECT_EQ(specs(draw_upsets(5, "v1", targets, cycles, 400)), specs(a));
    EXPECT_NE(specs(draw_upsets(6, "v1", targets, cycles, 400)), specs(a));
    // Another variant's draws are its own, not v1's again.
    EXPECT_NE(specs(draw_upsets(5, "v2", targets, cycles, 400)), specs(a));
    // The first draws of a longer campaign are the shorter one's.
    const std::vector<std::string> longer = specs(draw_upsets(5, "v1", targets, cycles, 800));
    EXPECT_EQ(std::vector<std::string>(longer.begin(), longer.begin() + 400), specs(a));
    std::map<std::string, uint64_t> size;
    for (const target_memory& t : targets) size[t.name] = t.bytes;
    for (const upset& u : a) {
        ASSERT_TRUE(size.count(u.memory)) << u.memory;
        EXPECT_LT(u.byte, size[u.memory]) << inject_spec(u);
        EXPECT_LT(u.bit, 8u);
        EXPECT_LT(u.cycle, cycles);
    }
    EXPECT_EQ(inject_spec({"v1.m", 17, 3, 99}), "flip:v1.m:17:3@99");
}

// Each draw lands in memory i with probability size_i / total, so its count over n draws is
// binomial: mean n p, standard deviation sqrt(n p (1 - p)). Five standard deviations is a
// bound a correct draw exceeds with probability under 6e-7 per count; a draw uniform over the
// memories instead of their bytes would give the small one 6,667 where 98 +- 49 are expected.
// Bits and the cycle's decile are checked the same way (p = 1/8, 1/10).
TEST(CampaignDraws, AMemorysShareOfUpsetsFollowsItsSize) {
    const std::vector<target_memory> targets = {
        {"v1.small", 49}, {"v1.mid", 1951}, {"v1.big", 8000}};
    const int n = 20000;
    const uint64_t cycles = 1000000;
    const std::vector<upset> u = draw_upsets(1, "v1", targets, cycles, n);
    auto within = [n](std::size_t count, double p, const std::string& what) {
        const double mean = n * p, sd = std::sqrt(n * p * (1 - p));
        EXPECT_LE(std::abs(double(count) - mean), 5 * sd)
            << what << ": " << count << " draws, expected " << mean << " +- " << 5 * sd;
    };
    std::map<std::string, std::size_t> per_memory;
    std::vector<std::size_t> per_bit(8), per_decile(10);
    for (const upset& x : u) {
        ++per_memory[x.memory];
        ++per_bit[x.bit];
        ++per_decile[x.cycle * 10 / cycles];
    }
    for (const target_memory& t : targets) within(per_memory[t.name], t.bytes / 10000.0, t.name);
    for (int b = 0; b < 8; ++b) within(per_bit[b], 1 / 8.0, "bit " + std::to_string(b));
    for (int d = 0; d < 10; ++d) within(per_decile[d], 1 / 10.0, "decile " + std::to_string(d));
    // Every byte is reachable: in 200,000 draws each of the small memory's 49 bytes is drawn
    // 20 times on average and missed with probability (1 - 1e-4)^200000, about e^-20.
    std::set<uint64_t> small_bytes;
    for (const upset& x : draw_upsets(1, "v1", targets, cycles, 200000))
        if (x.memory == "v1.small") small_bytes.insert(x.byte);
    EXPECT_EQ(small_bytes.size(), 49u);
}

// Wilson's interval: centre (p + z^2/2n) / (1 + z^2/n), half-width z / (1 + z^2/n) sqrt(p(1-p)/n
// + z^2/4n^2). For k = 0 that is [0, z^2 / (n + z^2)]; 5 of 10 gives [0.2366, 0.7634], the value
// tables of the interval give.
TEST(CampaignTable, WilsonIntervals) {
    const double z2 = 1.959963984540054 * 1.959963984540054;
    const interval none = wilson_interval(0, 10);
    EXPECT_NEAR(none.low, 0, 1e-12);
    EXPECT_NEAR(none.high, z2 / (10 + z2), 1e-12);
    const interval all = wilson_interval(10, 10);
    EXPECT_NEAR(all.low, 1 - z2 / (10 + z2), 1e-12);
    EXPECT_NEAR(all.high, 1, 1e-12);
    const interval half = wilson_interval(5, 10);
    EXPECT_NEAR(half.low, 0.2366, 5e-5);
    EXPECT_NEAR(half.high, 0.7634, 5e-5);
    const interval a = wilson_interval(3, 40), b = wilson_interval(37, 40);
    EXPECT_NEAR(a.low, 1 - b.high, 1e-12);
    EXPECT_NEAR(a.high, 1 - b.low, 1e-12);
    EXPECT_THROW(wilson_interval(0, 0), std::invalid_argument);
}

TEST(CampaignTable, RowsCountEachMemorysOutcomesAndAllOfThem) {
    const std::map<std::string, std::vector<target_memory>> targets = {
        {"v1", {{"v1.m", 64}, {"v1.ddr", 1000}}}, {"v2", {{"v2.m", 64}}}};
    const std::vector<upset_outcome> outcomes = {
        {"v1", "v1.m", "masked", true, 0},    {"v1", "v1.m", "sdc", true, 12},
        {"v1", "v1.m", "sdc", true, 0},       {"v1", "v1.ddr", "detected", true, 3},
        {"v1", "v1.ddr", "masked", false, 0}, {"v1", "v1.ddr", "failed", true, 0},
        {"v2", "v2.m", "sdc", true, 5}};
    const std::vector<campaign_row> rows = tabulate({"v1", "v2"}, targets, outcomes);
    ASSERT_EQ(rows.size(), 5u);
    auto text = [](const campaign_row& r) {
        return r.variant + " " + r.memory + " " + std::to_string(r.bytes) + ": " +
               std::to_string(r.upsets) + " = " + std::to_string(r.masked) + "m " +
               std::to_string(r.sdc) + "s " + std::to_string(r.detected) + "d " +
               std::to_string(r.failed) + "f, " + std::to_string(r.never_fired) + " unfired, " +
               std::to_string(r.sdc_wrong_mask) + " wrong masks, " +
               std::to_string(r.sdc_wrong_pixels_sum) + " px max " +
               std::to_string(r.sdc_wrong_pixels_max);
    };
    EXPECT_EQ(text(rows[0]), "v1 v1.m 64: 3 = 1m 2s 0d 0f, 0 unfired, 1 wrong masks, 12 px max 12");
    EXPECT_EQ(text(rows[1]),
              "v1 v1.ddr 1000: 3 = 1m 0s 1d 1f, 1 unfired, 0 wrong masks, 0 px max 0");
    EXPECT_EQ(text(rows[2]),
              "v1 all 1064: 6 = 2m 2s 1d 1f, 1 unfired, 1 wrong masks, 12 px max 12");
    EXPECT_EQ(text(rows[3]), "v2 v2.m 64: 1 = 0m 1s 0d 0f, 0 unfired, 1 wrong masks, 5 px max 5");
    EXPECT_EQ(text(rows[4]), "v2 all 64: 1 = 0m 1s 0d 0f, 0 unfired, 1 wrong masks, 5 px max 5");

    // The fractions are of the upsets that ran to an outcome (v1.ddr: 2, its failed one not).
    const std::string csv = campaign_csv(rows);
    std::istringstream in(csv);
    std::string header, m_row, ddr_row;
    std::getline(in, header);
    std::getline(in, m_row);
    std::getline(in, ddr_row);
    EXPECT_EQ(header, "variant,memory,bytes,upsets,masked,sdc,detected,failed,never_fired,"
                      "masked_fraction,masked_low,masked_high,sdc_fraction,sdc_low,sdc_high,"
                      "detected_fraction,detected_low,detected_high,sdc_wrong_mask,"
                      "sdc_wrong_pixels_mean,sdc_wrong_pixels_max");
    auto f4 = [](double v) {
        char b[16];
        std::snprintf(b, sizeof b, "%.4f", v);
        return std::string(b);
    };
    const interval third = wilson_interval(1, 3), two_thirds = wilson_interval(2, 3),
                   none = wilson_interval(0, 3);
    EXPECT_EQ(m_row, "v1,v1.m,64,3,1,2,0,0,0,0.3333," + f4(third.low) + "," + f4(third.high) +
                         ",0.6667," + f4(two_thirds.low) + "," + f4(two_thirds.high) + ",0.0000," +
                         f4(none.low) + "," + f4(none.high) + ",1,6.0,12");
    const interval half = wilson_interval(1, 2), zero = wilson_interval(0, 2);
    EXPECT_EQ(ddr_row, "v1,v1.ddr,1000,3,1,0,1,1,1,0.5000," + f4(half.low) + "," + f4(half.high) +
                           ",0.0000," + f4(zero.low) + "," + f4(zero.high) + ",0.5000," +
                           f4(half.low) + "," + f4(half.high) + ",0,,");
    const std::string md = campaign_md(rows, "Campaign.");
    EXPECT_EQ(md.rfind("Campaign.\n\n| variant | memory |", 0), 0u) << md;
    EXPECT_NE(md.find("| v1 | v1.m | 64 | 3 | 1 (33.3 %, "), std::string::npos) << md;
    EXPECT_NE(md.find("| v1 | **all** | 1064 | 6 | 2 (40.0 %, "), std::string::npos) << md;

    EXPECT_THROW(tabulate({"v1", "v2"}, targets, {{"v2", "v2.ddr", "masked", true, 0}}),
                 std::logic_error);
}

// --- the real binary ------------------------------------------------------------------------

namespace {

struct temp_dir : lnt::test::temp_dir {
    temp_dir() : lnt::test::temp_dir("lnt_campaign") {}
};

using lnt::test::describe;
using lnt::test::lines_of;
using lnt::test::read_file;
using lnt::test::shell_quote;
using result = lnt::test::command_result;

using lnt::test::run_command;

result lnt_sim(const std::vector<std::string>& args) {
    return run_command(LNT_SIM_BINARY, args);
}

// A campaign of 1-frame V1 points on the synthetic input, `more` its options.
result campaign(const std::string& out, const std::vector<std::string>& more) {
    std::vector<std::string> args = {"sweep",    "--variant", "v1",    "--input", "synthetic",
                                     "--frames", "1",         "--out", out};
    args.insert(args.end(), more.begin(), more.end());
    return lnt_sim(args);
}

// A CSV without quoted fields (campaign.csv; results.csv of a campaign whose points all ran,
// so that no error message is quoted) as rows of named fields.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
    std::vector<std::map<std::string, std::string>> rows;
    const std::vector<std::string> lines = lines_of(read_file(path));
    auto split = [](const std::string& line) {
        std::vector<std::string> f;
        std::istringstream in(line);
        for (std::string x; std::getline(in, x, ',');) f.push_back(x);
        if (!line.empty() && line.back() == ',') f.emplace_back();
        return f;
    };
    if (lines.empty()) return rows;
    const std::vector<std::string> header = split(lines[0]);
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const std::vector<std::string> f = split(lines[i]);
        EXPECT_EQ(f.size(), header.size()) << lines[i];
        std::map<std::string, std::string> row;
        for (std::size_t k = 0; k < header.size() && k < f.size(); ++k) row[header[k]] = f[k];
        rows.push_back(row);
    }
    return rows;
}

// `lnt-sim params --variant v1`'s value of KEY.
std::string param_value(const std::string& listing, const std::string& key) {
    for (const std::string& l : lines_of(listing))
        if (l.rfind(key + " = ", 0) == 0) {
            const std::string rest = l.substr(key.size() + 3);
            return rest.substr(0, rest.find("  ("));
        }
    return "";
}

} // namespace

// Ten upsets in three memories of V1: the points are the fault-free run then the upsets the
// seed draws (computed here from the run's length and the memories' sizes, which must be the
// parameters' sizes), each row's exit code is its outcome's, and campaign.csv counts exactly
// the rows' outcomes per memory, adding up to 10. A rerun takes every point from the cache and
// writes the same files.
TEST(Campaign, TableCountsThePointsOutcomes) {
    const temp_dir dir;
    const std::vector<std::string> plan = {"--campaign", "10", "--targets", "m,pu1.lmb,ba",
                                           "--seed",     "3",  "-j",        "2"};
    const result r = campaign(dir / "c", plan);
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(lines_of(r.out).at(0).rfind("lnt-sim sweep: campaign of 10 upsets a variant on v1: "
                                          "11 points (1 fault-free): 11 run, 0 from the cache, "
                                          "0 failed; ",
                                          0),
              0u)
        << r.out;

    // The memories' sizes are their parameters'.
    const result map = lnt_sim({"map", "--variant", "v1"});
    const result params = lnt_sim({"params", "--variant", "v1"});
    ASSERT_EQ(map.code, 0) << describe(map);
    ASSERT_EQ(params.code, 0) << describe(params);
    const std::vector<target_memory> targets =
        resolve_targets({"m", "pu1.lmb", "ba"}, {"v1"}, "v1", read_memories(map.out));
    ASSERT_EQ(targets.size(), 3u);
    for (const target_memory& t : targets)
        EXPECT_EQ(std::to_string(t.bytes), param_value(params.out, t.name + ".size_bytes"))
            << t.name;

    const std::vector<std::map<std::string, std::string>> rows = read_csv(dir / "c/results.csv");
    ASSERT_EQ(rows.size(), 11u);
    EXPECT_EQ(rows[0].at("inject"), "");
    EXPECT_EQ(rows[0].at("outcome"), "masked");
    EXPECT_EQ(rows[0].at("wrong_mask_pixels"), "0");
    const std::string first_jsonl = lines_of(read_file(dir / "c/results.jsonl")).at(0);
    const uint64_t cycles = nlohmann::json::parse(first_jsonl)["summary"]["end_cycle"];
    EXPECT_GT(cycles, 1000000u) << "a V1 frame is some 37 M cycles";
    const std::vector<upset> drawn = draw_upsets(3, "v1", targets, cycles, 10);

    struct counts {
        std::size_t upsets = 0, masked = 0, sdc = 0, detected = 0, wrong_mask = 0;
        uint64_t wrong_max = 0;
    };
    std::map<std::string, counts> per_memory;
    for (std::size_t i = 0; i < drawn.size(); ++i) {
        const auto& row = rows[i + 1];
        SCOPED_TRACE(row.at("inject"));
        EXPECT_EQ(row.at("inject"), inject_spec(drawn[i]));
        EXPECT_EQ(row.at("status"), "ok");
        EXPECT_EQ(row.at("fault_fired"), "true");
        const std::string& outcome = row.at("outcome");
        const std::map<std::string, std::string> exit_of = {
            {"masked", "0"}, {"sdc", "3"}, {"detected", "4"}};
        ASSERT_TRUE(exit_of.count(outcome)) << outcome;
        EXPECT_EQ(row.at("exit_code"), exit_of.at(outcome));
        const uint64_t wrong = std::stoull(row.at("wrong_mask_pixels"));
        if (outcome == "masked") {
            EXPECT_EQ(wrong, 0u);
        }
        for (const std::string& m : {drawn[i].memory, std::string("all")}) {
            counts& c = per_memory[m];
            ++c.upsets;
            c.masked += outcome == "masked";
            c.sdc += outcome == "sdc";
            c.detected += outcome == "detected";
            if (outcome == "sdc") {
                c.wrong_mask += wrong > 0;
                c.wrong_max = std::max(c.wrong_max, wrong);
            }
        }
    }
    const std::vector<std::map<std::string, std::string>> table = read_csv(dir / "c/campaign.csv");
    ASSERT_EQ(table.size(), 4u);
    const std::vector<std::string> order = {"v1.m", "v1.pu1.lmb", "v1.ba", "all"};
    std::size_t sum = 0;
    for (std::size_t i = 0; i < table.size(); ++i) {
        const auto& t = table[i];
        SCOPED_TRACE(t.at("memory"));
        EXPECT_EQ(t.at("variant"), "v1");
        EXPECT_EQ(t.at("memory"), order[i]);
        const counts& c = per_memory[order[i]];
        EXPECT_EQ(t.at("upsets"), std::to_string(c.upsets));
        EXPECT_EQ(t.at("masked"), std::to_string(c.masked));
        EXPECT_EQ(t.at("sdc"), std::to_string(c.sdc));
        EXPECT_EQ(t.at("detected"), std::to_string(c.detected));
        EXPECT_EQ(t.at("failed"), "0");
        EXPECT_EQ(t.at("never_fired"), "0");
        EXPECT_EQ(t.at("sdc_wrong_mask"), std::to_string(c.wrong_mask));
        EXPECT_EQ(t.at("sdc_wrong_pixels_max"), c.sdc ? std::to_string(c.wrong_max) : "");
        if (order[i] != "all") sum += std::stoul(t.at("upsets"));
    }
    EXPECT_EQ(sum, 10u);
    EXPECT_EQ(table[3].at("upsets"), "10");
    EXPECT_EQ(std::stoul(table[3].at("masked")) + std::stoul(table[3].at("sdc")) +
                  std::stoul(table[3].at("detected")),
              10u);
    EXPECT_NE(read_file(dir / "c/campaign.md").find("| v1 | **all** | 102400 | 10 | "),
              std::string::npos)
        << read_file(dir / "c/campaign.md");

    const std::string csv = read_file(dir / "c/campaign.csv"),
                      md = read_file(dir / "c/campaign.md"),
                      results = read_file(dir / "c/results.csv");
    const result again = campaign(dir / "c", plan);
    ASSERT_EQ(again.code, 0) << describe(again);
    EXPECT_NE(again.out.find("11 points (1 fault-free): 0 run, 11 from the cache, 0 failed"),
              std::string::npos)
        << again.out;
    EXPECT_EQ(read_file(dir / "c/campaign.csv"), csv);
    EXPECT_EQ(read_file(dir / "c/campaign.md"), md);
    EXPECT_EQ(read_file(dir / "c/results.csv"), results);
}

// A bad count or a memory a variant lacks is an error (exit 2, one line, then the usage) before
// any point runs: DIR is not even made.
TEST(Campaign, BadTargetsAndCountsFailBeforeAnyPointRuns) {
    const temp_dir dir;
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--variant", "v1", "--campaign", "0", "--targets", "m"},
         "lnt-sim: error: --campaign '0': expected a number of upsets >= 1 (a variant)"},
        {{"--variant", "v1", "--campaign", "5", "--targets", "m,no_such_memory"},
         "lnt-sim: error: --targets no_such_memory: v1 has no memory 'v1.no_such_memory' (its "
         "memories: v1.ddr, "},
        // V3 has processing elements where V1 has PU1: no pu1.lmb.
        {{"--variant", "v1,v3", "--campaign", "5", "--targets", "m,pu1.lmb"},
         "lnt-sim: error: --targets pu1.lmb: v3 has no memory 'v3.pu1.lmb' (its memories: "
         "v3.ddr, "},
        {{"--variant", "v1,v3", "--campaign", "5", "--targets", "v1.m"},
         "lnt-sim: error: --targets: none is v3's (its memories: v3.ddr, "},
        {{"--variant", "v1,v9", "--campaign", "5", "--targets", "m"},
         "lnt-sim: error: --variant v9: not a simulated variant of this build"},
    };
    for (const auto& [more, line] : cases) {
        SCOPED_TRACE(line);
        std::vector<std::string> args = {"sweep", "--frames", "1", "--out", dir / "c"};
        args.insert(args.end(), more.begin(), more.end());
        const result r = lnt_sim(args);
        EXPECT_EQ(r.code, 2) << describe(r);
        ASSERT_GE(lines_of(r.err).size(), 2u) << describe(r);
        EXPECT_EQ(lines_of(r.err)[0].rfind(line, 0), 0u) << describe(r);
        EXPECT_EQ(lines_of(r.err)[1], "usage:");
        EXPECT_FALSE(fs::exists(dir / "c")) << "bad input made DIR";
    }
}

// --- single upsets whose outcome follows from when their memory is used ----------------------

namespace {

// Frame buffer 0 of the camera's ring is at v1.camera.base_address, DDR's base (lnt-sim map):
// DDR offset 0, the frame's pixels row after row, three bytes (R, G, B) each. PU0 reads every
// pixel in S1 (decimation); pixel (200, 320) lies below the horizon, where S10 scores each
// pixel of the full frame, so its flipped red bit 7 reaches the scoring of its own mask pixel.
const std::string frame_byte = std::to_string((200 * 640 + 320) * 3);

struct reference_run {
    uint64_t written_cycle = 0; // the camera finished writing frame 0
    uint64_t end_cycle = 0;     // the simulation ended
};

// V1's fault-free run of one frame.
reference_run run_reference(const temp_dir& dir) {
    reference_run ref;
    const result r = lnt_sim({"run", "--variant", "v1", "--frames", "1", "--out", dir / "ref"});
    EXPECT_EQ(r.code, 0) << describe(r);
    const std::vector<std::string> frames = lines_of(read_file(dir / "ref/v1/frames.csv"));
    EXPECT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames.at(0).rfind("frame,written_cycle,", 0), 0u);
    ref.written_cycle = std::stoull(frames.at(1).substr(frames.at(1).find(',') + 1));
    ref.end_cycle =
        nlohmann::json::parse(read_file(dir / "ref/summary.json"))["variants"][0]["end_cycle"];
    return ref;
}

// V1's 1-frame run with one upset, its summary's variant object.
nlohmann::json run_upset(const temp_dir& dir, const std::string& name, const std::string& spec,
                         int expected_exit) {
    const result r =
        lnt_sim({"run", "--variant", "v1", "--frames", "1", "--inject", spec, "--out", dir / name});
    EXPECT_EQ(r.code, expected_exit) << spec << "\n" << describe(r);
    return nlohmann::json::parse(read_file(dir / (name + "/summary.json")))["variants"][0];
}

} // namespace

// Flipped once the camera has written the frame, before PU0 reads it for S1 (PU0 starts after
// the frame-ready interrupt): the run reads the wrong pixel, so the upset is not masked. Its
// wrong mask pixels are those where its mask PNG differs from golden's, counted here.
TEST(Campaign, AnUpsetReadAfterTheFlipIsNotMasked) {
    const temp_dir dir;
    const reference_run ref = run_reference(dir);
    ASSERT_GT(ref.written_cycle, 0u);
    const std::string spec =
        "flip:v1.ddr:" + frame_byte + ":7@" + std::to_string(ref.written_cycle);
    const result r = lnt_sim(
        {"run", "--variant", "v1", "--frames", "1", "--inject", spec, "--out", dir / "upset"});
    ASSERT_TRUE(r.code == 3 || r.code == 4) << describe(r);
    const nlohmann::json v =
        nlohmann::json::parse(read_file(dir / "upset/summary.json"))["variants"][0];
    EXPECT_EQ(v["outcome"], r.code == 3 ? "sdc" : "detected");
    EXPECT_EQ(v["faults"][0]["fired"], true);
    EXPECT_EQ(v["faults"][0]["cycle"], ref.written_cycle);
    if (r.code != 3) return; // a detected run wrote no mask to compare
    const result golden =
        lnt_sim({"run", "--variant", "golden", "--frames", "1", "--out", dir / "golden"});
    ASSERT_EQ(golden.code, 0) << describe(golden);
    const cv::Mat got = cv::imread(dir / "upset/v1/masks/0000.png", cv::IMREAD_UNCHANGED);
    const cv::Mat want = cv::imread(dir / "golden/golden/masks/0000.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(got.empty());
    ASSERT_EQ(got.size(), want.size());
    const uint64_t wrong = uint64_t(cv::countNonZero(got != want));
    EXPECT_EQ(v["wrong_mask_pixels"], wrong);
    EXPECT_GT(wrong, 0u) << "the flipped pixel is scored: its mask pixel should differ";
}

// The same byte flipped before the camera writes the frame (the write replaces it), when the
// run has ended (nothing reads it again), and later than the run lasts: each is masked. The
// last still fires: the simulation runs on to the flip's cycle, so an upset drawn past a run's
// end would be masked, not lost (a campaign draws within the run).
TEST(Campaign, AnUpsetBeforeItsMemorysUseOrAfterItsLastIsMasked) {
    const temp_dir dir;
    const reference_run ref = run_reference(dir);
    ASSERT_GT(ref.end_cycle, ref.written_cycle);
    const std::vector<std::pair<std::string, uint64_t>> cases = {
        {"before", 0}, {"end", ref.end_cycle}, {"beyond", 2 * ref.end_cycle}};
    for (const auto& [name, cycle] : cases) {
        SCOPED_TRACE(name);
        const nlohmann::json v =
            run_upset(dir, name, "flip:v1.ddr:" + frame_byte + ":7@" + std::to_string(cycle), 0);
        EXPECT_EQ(v["outcome"], "masked");
        EXPECT_EQ(v["wrong_mask_pixels"], 0);
        EXPECT_EQ(v["faults"][0]["fired"], true);
        EXPECT_EQ(v["faults"][0]["cycle"], cycle);
        EXPECT_EQ(v["end_cycle"], std::max(cycle, ref.end_cycle));
    }
}

// scripts/figures.py on a campaign directory draws the campaign figure (PNG and SVG) and not
// the Pareto plot a sweep gets; without a Python that has matplotlib there is nothing to run.
TEST(Campaign, FiguresDrawTheCampaign) {
    if (run_command("/usr/bin/python3", {"-c", "import matplotlib"}).code != 0)
        GTEST_SKIP() << "/usr/bin/python3 has no matplotlib (scripts/setup.sh installs it)";
    const temp_dir dir;
    const result r = campaign(dir / "c", {"--campaign", "3", "--targets", "m,ba", "-j", "2"});
    ASSERT_EQ(r.code, 0) << describe(r);
    const result fig = run_command(
        "/usr/bin/python3", {std::string(LNT_SOURCE_DIR) + "/scripts/figures.py", dir / "c"});
    ASSERT_EQ(fig.code, 0) << describe(fig);
    EXPECT_EQ(fig.out, "wrote " + dir / "c/figures/campaign.png" + ", " +
                           dir / "c/figures/campaign.svg" + "\n");
    EXPECT_GT(fs::file_size(dir / "c/figures/campaign.png"), 1000u);
}
