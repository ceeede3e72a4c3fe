// The lnt-sim command line, run as users run it: the real binary, its exit code, stdout and
// stderr, and the files it leaves behind. Errors must be one line on stderr starting with
// "lnt-sim:", naming the input; usage errors exit 2 and print the usage after that line.
#include "report/summary.hpp"
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Each test's files in a fresh directory named after the suite.
struct temp_dir : lnt::test::temp_dir {
    temp_dir() : lnt::test::temp_dir("lnt_cli") {}
};

using lnt::test::describe;
using lnt::test::lines_of;
using lnt::test::read_file;
using lnt::test::shell_quote;
using result = lnt::test::command_result;

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

// Runs lnt-sim with `args` in `cwd` (the test's own directory when empty).
result lnt_sim(const std::vector<std::string>& args, const std::string& cwd = "") {
    return lnt::test::run_command(LNT_SIM_BINARY, args, "", cwd);
}

::testing::AssertionResult mentions_all(const std::string& text,
                                        const std::vector<std::string>& needles) {
    for (const std::string& n : needles)
        if (text.find(n) == std::string::npos)
            return ::testing::AssertionFailure() << "'" << n << "' missing from: " << text;
    return ::testing::AssertionSuccess();
}

// A runtime error: exit 1, nothing on stdout, exactly one stderr line naming every needle.
void expect_error(const result& r, const std::vector<std::string>& needles) {
    EXPECT_EQ(r.code, 1) << describe(r);
    EXPECT_EQ(r.out, "") << describe(r);
    const auto lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 1u) << describe(r);
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_EQ(lines[0].rfind("lnt-sim: error: ", 0), 0u) << lines[0];
    EXPECT_TRUE(mentions_all(lines[0], needles));
}

// The usage text (src/cli/main.cpp) with the variant registry's list; Help checks `help` prints
// exactly this.
const std::string& usage_text() {
    static const std::string text = R"(usage:
  lnt-sim run   [--variant golden|VARIANT|all] [--input SRC] [--frames N] [--resize]
                [--overlay] [--trace] [--trace-level LEVEL]
                [--truth DIR [--truth-name PATTERN] [--truth-invert]] [--roi-valid FILE]
                [--inject FAULT]... [--config FILE] [--set KEY=VALUE]... [-j N] --out DIR
  lnt-sim bench [--variant golden|VARIANT] [--input SRC] [--frames N] [--resize]
                [--roi-valid FILE] [--config FILE] [--set KEY=VALUE]...
  lnt-sim compare OLD NEW [--tolerance PERCENT]
  lnt-sim params [--variant golden|VARIANT|all] [--config FILE] [--set KEY=VALUE]...
  lnt-sim map --variant VARIANT [--config FILE] [--set KEY=VALUE]...
  lnt-sim sweep --variant VARIANT[,VARIANT...] [--grid KEY=A,B,...]...
                [--random N [--seed S] --range KEY=LO:HI...] [--input SRC] [--frames N]
                [-j N | --backend slurm [--points-per-task N] [--slurm-opt OPT]...]
                [--pareto [max:]COLUMN,[max:]COLUMN...] --out DIR
  lnt-sim sweep --variant VARIANT[,VARIANT...] --campaign N --targets MEMORY[,MEMORY...]
                [--seed S] [--input SRC] [--frames N]
                [-j N | --backend slurm [--points-per-task N] [--slurm-opt OPT]...] --out DIR
  lnt-sim help [COMMAND]        (or lnt-sim COMMAND --help: every option described)
  lnt-sim --version

Options take their value as --opt VALUE or --opt=VALUE.
VARIANT: a simulated variant (lnt-sim help lists them).
SRC: a directory of images (sorted by name), a video file, an image, or synthetic[:SEED]
(the default: procedural terrain with ground truth, 30 frames unless --frames says;
synthetic:SEED:depth=N paints the ROI with exactly N histogram keys, 1..4096).
FAULT: flip:MEMORY:BYTE:BIT@CYCLE, cdma-drop@N, cdma-flip:BIT@N, mailbox:NAME@N or
fsl:LINK[:BIT]@N (lnt-sim map names the memories, mailboxes and FSL links). Exit codes of
run: 0 every output identical to golden, 3 an output differs, 4 a unit detected an error or
the run hung.
--variant all: golden runs in this process, each simulated variant in a process of its own,
N at a time (-j N; default: the number of CPUs); the exit code is the worst variant's (4 over
3 over 0); any variant's error fails the run, naming it, and leaves no output.
--out DIR: a new or empty directory, or a previous lnt-sim output (its summary.json says so),
whose outputs are replaced whole (other files in DIR are left alone); another non-empty
directory is refused.
PATTERN: [IMAGE=]MASK, a mask's name from its image's (without extensions), each side with
one * for the part they share (img_*=mask_*: img_332 -> mask_332; mask_*: a -> mask_a); a
mask named like its image is taken too. --truth-invert: the masks mark obstacles.
LEVEL (--trace-level, which implies --trace): what DIR/V/trace.json holds: stages (each
unit's stages and jobs, the camera's frames), transfers (the default; also co-processor
calls, V3 module rows, CDMA copies and mailbox words) or all (also every bus transaction).
FILE (--config): TOML, key = value lines or [tables] (lnt-sim params lists the keys).
OLD, NEW: run directories (their summary.json) or summary.json files.
Variants:
  v1: MicroBlaze PUs, AXI crossbar, CDMA and mailboxes; every stage in software
  v2: V1 plus FSL co-processors built from DSP48E1 slices (S1-S3, S5, S6, S9, S10)
  v3: custom processing elements on BRAM ports (CPE1: S2-S8; CPE2, CPE3: S9, S10), PU0 with V2's RGBfil
)";
    return text;
}

// A usage error: exit 2, one line naming every needle, then the usage text.
void expect_usage_error(const result& r, const std::vector<std::string>& needles) {
    const std::string& usage = usage_text();
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_EQ(r.out, "") << describe(r);
    const auto nl = r.err.find('\n');
    ASSERT_NE(nl, std::string::npos) << describe(r);
    const std::string first = r.err.substr(0, nl);
    EXPECT_EQ(first.rfind("lnt-sim: error: ", 0), 0u) << first; // as every other error line
    EXPECT_TRUE(mentions_all(first, needles));
    EXPECT_EQ(r.err.substr(nl + 1), usage);
}

std::vector<std::string> entries(const std::string& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

// After a failed run: no DIR/golden, no staging or backup directory, no file at all.
void expect_no_output(const std::string& out_dir) {
    EXPECT_FALSE(fs::exists(fs::path(out_dir) / "golden")) << out_dir;
    for (const std::string& name : entries(out_dir))
        ADD_FAILURE() << out_dir << " holds '" << name << "' after a failed run";
}

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
    std::vector<nlohmann::json> records;
    for (const std::string& l : lines_of(read_file(path)))
        records.push_back(nlohmann::json::parse(l));
    return records;
}

cv::Mat solid(int width, int height, int r, int g, int b) {
    return cv::Mat(height, width, CV_8UC3, cv::Scalar(b, g, r));
}

// A directory of `count` 640x480 ground-like frames with a little texture.
void write_frames(const std::string& dir, int count) {
    fs::create_directories(dir);
    for (int i = 0; i < count; ++i) {
        cv::Mat img = solid(640, 480, 150, 120, 90);
        img.rowRange(0, 150).setTo(cv::Scalar(230, 180, 120)); // sky
        cv::Mat noise(480, 640, CV_8UC3);
        cv::randu(noise, 0, 20);
        img += noise;
        ASSERT_TRUE(cv::imwrite(dir + "/" + std::to_string(i) + ".png", img));
    }
}

// --- run ---------------------------------------------------------------------------------

TEST(Run, WritesMasksAndFrameRecords) {
    temp_dir d;
    const result r = lnt_sim({"run", "--frames", "3", "--out", d.str()});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "") << "stderr is not a terminal: no progress output";
    EXPECT_TRUE(mentions_all(r.out, {"3 frames of synthetic:1", d / "golden"}));
    EXPECT_EQ(entries(d.str()), (std::vector<std::string>{"golden", "summary.json", "summary.md"}));
    // A golden-only run's summary times nothing but says what was run.
    const nlohmann::json summary = nlohmann::json::parse(read_file(d / "summary.json"));
    EXPECT_TRUE(summary["variants"].empty());
    EXPECT_EQ(summary["run"]["input"], "synthetic:1");
    EXPECT_EQ(summary["run"]["frames"], 3);
    EXPECT_EQ(entries(d / "golden"), (std::vector<std::string>{"frames.jsonl", "masks"}));
    EXPECT_EQ(entries(d / "golden/masks"),
              (std::vector<std::string>{"0000.png", "0001.png", "0002.png"}));

    const auto records = read_jsonl(d / "golden/frames.jsonl");
    ASSERT_EQ(records.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        const nlohmann::json& j = records[i];
        SCOPED_TRACE("frame " + std::to_string(i));
        for (const char* key : {"frame", "source", "horizon", "roi_mean", "roi_var", "hist_depth",
                                "kmeans_iters", "navigable", "lut"})
            EXPECT_TRUE(j.contains(key)) << key;
        EXPECT_EQ(j["frame"], i);
        EXPECT_EQ(j["source"], "synthetic:1#" + std::to_string(i));
        EXPECT_EQ(j["roi_mean"].size(), 3u);
        EXPECT_EQ(j["roi_var"].size(), 3u);
        EXPECT_GE(j["kmeans_iters"].get<int>(), 1);
        EXPECT_GT(j["horizon"].get<int>(), 0);
        EXPECT_LT(j["horizon"].get<int>(), 240) << "horizon is a decimated row";
        ASSERT_TRUE(j["lut"].is_array());
        ASSERT_EQ(j["lut"].size(), 6u) << "lnt.n = 6 slots";
        int used = 0;
        for (const nlohmann::json& slot : j["lut"]) {
            if (slot.is_null()) continue;
            ++used;
            ASSERT_TRUE(slot.is_object()) << slot;
            EXPECT_EQ(slot["mu"].size(), 3u) << slot;
            EXPECT_TRUE(slot["w"].is_number_integer()) << slot;
            EXPECT_EQ(slot["cms"].size(), 6u) << slot;
            ASSERT_TRUE(slot["dcms"].is_string()) << slot;
            EXPECT_FALSE(slot["dcms"].get<std::string>().empty());
        }
        EXPECT_GE(used, 1) << "the first frame adds a model";

        // The mask: 8-bit, 640x480, only 0 and 255, and as many 255s as `navigable` says.
        char name[32];
        std::snprintf(name, sizeof name, "golden/masks/%04d.png", i);
        const cv::Mat m = cv::imread(d / name, cv::IMREAD_UNCHANGED);
        ASSERT_FALSE(m.empty()) << name;
        EXPECT_EQ(m.type(), CV_8UC1);
        EXPECT_EQ(m.cols, 640);
        EXPECT_EQ(m.rows, 480);
        const int on = cv::countNonZero(m == 255), off = cv::countNonZero(m == 0);
        EXPECT_EQ(on + off, 640 * 480) << "values other than 0/255";
        EXPECT_GT(on, 0);
        EXPECT_GT(off, 0);
        EXPECT_EQ(on, j["navigable"].get<int>());
    }
}

TEST(Run, OverlayRoiValidityAndRerun) {
    temp_dir d;
    write_file(d / "roi.txt", "1\ninvalid\n");
    const result r = lnt_sim(
        {"run", "--frames", "2", "--overlay", "--roi-valid", d / "roi.txt", "--out", d / "out"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_TRUE(mentions_all(r.out, {"overlay/"}));
    EXPECT_EQ(entries(d / "out/golden/overlay"),
              (std::vector<std::string>{"0000.png", "0001.png"}));
    const auto records = read_jsonl(d / "out/golden/frames.jsonl");
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[0]["roi_valid"], true);
    EXPECT_EQ(records[1]["roi_valid"], false) << "the second verdict is 'invalid'";
    const cv::Mat o = cv::imread(d / "out/golden/overlay/0001.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(o.empty());
    EXPECT_EQ(o.type(), CV_8UC3);
    EXPECT_EQ(o.cols, 640);
    EXPECT_EQ(o.rows, 480);
    // The horizon (a decimated row) is drawn in red at twice its row.
    const int y = 2 * records[1]["horizon"].get<int>();
    for (int x = 0; x < 640; x += 7) EXPECT_EQ(o.at<cv::Vec3b>(y, x), cv::Vec3b(0, 0, 255)) << x;

    // A rerun replaces the output whole: no stale masks or overlay, no backup left over.
    const result again = lnt_sim({"run", "--frames", "1", "--out", d / "out"});
    ASSERT_EQ(again.code, 0) << describe(again);
    EXPECT_EQ(entries(d / "out"),
              (std::vector<std::string>{"golden", "summary.json", "summary.md"}));
    EXPECT_EQ(entries(d / "out/golden/masks"), std::vector<std::string>{"0000.png"});
    EXPECT_FALSE(fs::exists(d / "out/golden/overlay"));
    EXPECT_EQ(read_jsonl(d / "out/golden/frames.jsonl").size(), 1u);
}

TEST(Run, GroundTruthBesideInputIsScored) {
    temp_dir d;
    write_frames(d / "data/input", 2);
    fs::create_directories(d / "data/truth");
    for (const char* n : {"0.png", "1.png"}) {
        cv::Mat t(480, 640, CV_8UC1, cv::Scalar(0));
        t.rowRange(150, 480).setTo(255);
        ASSERT_TRUE(cv::imwrite(d / ("data/truth/" + std::string(n)), t));
    }
    const result r = lnt_sim({"run", "--input", d / "data/input", "--out", d / "out"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_TRUE(mentions_all(r.out, {"2 frames of directory", "IoU vs ground truth (2 frames)"}));
    const auto records = read_jsonl(d / "out/golden/frames.jsonl");
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[0]["source"], "0.png");
    EXPECT_TRUE(records[1]["quality"].contains("iou")) << records[1]["quality"];
}

TEST(Run, GroundTruthByNamePatternAndInverted) {
    // The same ground truth twice: named like the images and marking navigable ground, and
    // named mask_<image> marking obstacles (as the marsdata_rocks masks do). Both score alike.
    temp_dir d;
    write_frames(d / "data/input", 2);
    fs::create_directories(d / "ground");
    fs::create_directories(d / "obstacles");
    for (const char* n : {"0", "1"}) {
        cv::Mat t(480, 640, CV_8UC1, cv::Scalar(0));
        t.rowRange(150, 480).setTo(255);
        ASSERT_TRUE(cv::imwrite(d / ("ground/" + std::string(n) + ".png"), t));
        ASSERT_TRUE(cv::imwrite(d / ("obstacles/mask_" + std::string(n) + ".png"), 255 - t));
    }
    const result a =
        lnt_sim({"run", "--input", d / "data/input", "--truth", d / "ground", "--out", d / "a"});
    ASSERT_EQ(a.code, 0) << describe(a);
    const result b = lnt_sim({"run", "--input", d / "data/input", "--truth", d / "obstacles",
                              "--truth-name", "mask_*", "--truth-invert", "--out", d / "b"});
    ASSERT_EQ(b.code, 0) << describe(b);
    const auto iou = [](const std::string& out) {
        const auto at = out.find("IoU vs ground truth");
        return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
    };
    EXPECT_FALSE(iou(a.out).empty()) << a.out;
    EXPECT_EQ(iou(a.out), iou(b.out));
    // Without the pattern, the obstacle masks are not found: the error names what it looked for.
    const result c =
        lnt_sim({"run", "--input", d / "data/input", "--truth", d / "obstacles", "--out", d / "c"});
    EXPECT_EQ(c.code, 1) << describe(c);
    EXPECT_TRUE(mentions_all(c.err, {"obstacles", "no ground-truth mask named 0", "0.png"}))
        << c.err;
    EXPECT_FALSE(fs::exists(d / "c"));
    // A pattern without {name}, and the options where there is no ground truth to read.
    const result e = lnt_sim({"run", "--input", d / "data/input", "--truth", d / "obstacles",
                              "--truth-name", "mask", "--out", d / "e"});
    EXPECT_EQ(e.code, 1) << describe(e);
    EXPECT_TRUE(mentions_all(e.err, {"--truth-name 'mask'", "one *"})) << e.err;
    // On synthetic, the error names the option given (not --truth, which was not).
    const result f = lnt_sim({"run", "--truth-invert", "--out", d / "f"});
    expect_error(f, {"error: --truth-invert: the synthetic stream brings its own ground truth"});
    expect_error(lnt_sim({"run", "--truth-name", "m_*", "--out", d / "f"}),
                 {"error: --truth-name: the synthetic stream brings its own ground truth"});
    EXPECT_FALSE(fs::exists(d / "f"));
}

TEST(Run, RealImagesWithResize) {
    const std::string data = std::string(LNT_SHARED_DIR) + "/data/orfd_seq";
    if (!fs::is_directory(data)) GTEST_SKIP() << data << " is not there";
    temp_dir d;
    const result r =
        lnt_sim({"run", "--input", data, "--resize", "--frames", "2", "--out", d.str()});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(entries(d / "golden/masks"), (std::vector<std::string>{"0000.png", "0001.png"}));
    const auto records = read_jsonl(d / "golden/frames.jsonl");
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[0]["source"], "1623721491895.png") << "sorted by name";
    const cv::Mat m = cv::imread(d / "golden/masks/0001.png", cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.cols, 640);
    EXPECT_EQ(m.rows, 480);

    // Without --resize the 1280x720 frames are refused, naming the file and the fix.
    const result no = lnt_sim({"run", "--input", data, "--frames", "1", "--out", d / "no"});
    expect_error(no, {"1623721491895.png", "1280x720", "640x480", "--resize"});
    // The size is checked on the first frame, after the output directory was made: it stays,
    // empty.
    expect_no_output(d / "no");
}

// --- bench, params, help ----------------------------------------------------------------

TEST(Bench, PrintsOneJsonLineAndWritesNothing) {
    temp_dir d;
    const result r = lnt_sim({"bench", "--frames", "2"}, d.str());
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "");
    const auto lines = lines_of(r.out);
    ASSERT_EQ(lines.size(), 1u) << r.out;
    const nlohmann::json j = nlohmann::json::parse(lines[0]);
    EXPECT_EQ(j["variant"], "golden");
    EXPECT_EQ(j["frames"], 2);
    EXPECT_EQ(j["dropped"], 0);
    // The whole run includes generating the input; the model alone does not.
    EXPECT_GT(j["total_s"].get<double>(), 0.0);
    EXPECT_GT(j["model_s"].get<double>(), 0.0);
    EXPECT_GT(j["input_s"].get<double>(), 0.0);
    EXPECT_LE(j["model_s"].get<double>() + j["input_s"].get<double>(), j["total_s"].get<double>());
    // fps is printed to 0.005 and seconds to 0.5 us, which moves 2 / s by 2 / s^2 * 0.5e-6.
    const auto fps_tolerance = [](double s) { return 0.005 + 2 / (s * s) * 0.5e-6 * 1.01; };
    const double total_s = j["total_s"].get<double>(), model_s = j["model_s"].get<double>();
    EXPECT_NEAR(j["total_fps"].get<double>(), 2 / total_s, fps_tolerance(total_s));
    EXPECT_NEAR(j["model_fps"].get<double>(), 2 / model_s, fps_tolerance(model_s));
    EXPECT_GT(j["peak_rss_mb"].get<double>(), 1.0);
    EXPECT_TRUE(entries(d.str()).empty()) << "bench wrote into its working directory";
}

TEST(Params, ListsEveryParameterWithItsOrigin) {
    temp_dir d;
    write_file(d / "lnt.cfg", "# tuning\nlnt.shift = 2\n");
    const result r = lnt_sim({"params", "--config", d / "lnt.cfg", "--set", "lnt.k=4"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "");
    const std::string out = "\n" + r.out;
    for (const char* key : {"lnt.width", "lnt.height", "lnt.roi.row", "lnt.roi.col", "lnt.n",
                            "lnt.th_match", "lnt.th_score", "lnt.w_cap", "lnt.kmeans_max_iters"})
        EXPECT_NE(out.find(std::string("\n") + key + " = "), std::string::npos) << key;
    EXPECT_NE(out.find("\nlnt.k = 4  (int [2, 16], default 3, from --set)"), std::string::npos)
        << r.out;
    EXPECT_NE(out.find("\nlnt.shift = 2  (int [0, 7], default 3, from " + (d / "lnt.cfg") + ":2)"),
              std::string::npos)
        << r.out;
    // Stream options are refused: params reads no stream.
    expect_usage_error(lnt_sim({"params", "--frames", "3"}), {"'--frames'", "'params'"});
}

TEST(Help, PrintsTheUsageThatErrorsPrint) {
    const result r = lnt_sim({"help"});
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, usage_text());
    expect_usage_error(lnt_sim({"frobnicate"}), {"unknown command 'frobnicate'"});
    expect_usage_error(lnt_sim({}), {"no command"});
}

// --- parameter errors --------------------------------------------------------------------

TEST(ParamErrors, EachBadParameterIsNamed) {
    temp_dir d;
    // N > K: both named, with their values.
    expect_error(lnt_sim({"bench", "--frames", "1", "--set", "lnt.k=9"}),
                 {"lnt.n (6)", "lnt.k (9)", "exceed"});
    expect_error(lnt_sim({"params", "--set", "lnt.shift=8"}), {"lnt.shift", "8", "out of range"});
    // An unknown key fails the run before any output exists.
    expect_error(lnt_sim({"run", "--frames", "1", "--set", "lnt.nope=1", "--out", d / "out"}),
                 {"'lnt.nope'", "--set"});
    EXPECT_FALSE(fs::exists(d / "out"));
    // The ROI (64 decimated rows) at row 200 runs past the 240-row decimated frame.
    expect_error(lnt_sim({"run", "--frames", "1", "--set", "lnt.roi.row=200", "--out", d / "roi"}),
                 {"ROI", "(200, 96)", "outside"});
    EXPECT_FALSE(fs::exists(d / "roi"));
}

// Values as the README's Parameters section says they are read.
TEST(ParamErrors, NumbersAndBooleansAsDocumented) {
    expect_error(lnt_sim({"params", "--set", "lnt.k=99999999999999999999"}),
                 {"'lnt.k' = '99999999999999999999'", "out of range [2, 16]"});
    expect_error(lnt_sim({"params", "--set", "lnt.k=3.5"}),
                 {"'lnt.k' = '3.5'", "not an integer (decimal, or hexadecimal after 0x)"});
    result r = lnt_sim({"params", "--set", "lnt.k=0x4", "--set", "lnt.shift=02"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_TRUE(mentions_all(r.out, {"\nlnt.k = 4  (", "\nlnt.shift = 2  ("}));
    r = lnt_sim({"params", "--variant", "v1", "--set", "v1.pu0.use_div=yes", "--set",
                 "v1.pu1.use_div=1", "--set", "v1.pu2.use_div=on"});
    ASSERT_EQ(r.code, 0) << describe(r);
    for (const char* pu : {"pu0", "pu1", "pu2"})
        EXPECT_TRUE(mentions_all(r.out, {std::string("\nv1.") + pu + ".use_div = true  ("}));
    expect_error(lnt_sim({"params", "--variant", "v1", "--set", "v1.pu0.use_div=maybe"}),
                 {"'v1.pu0.use_div' = 'maybe'", "true|false, 1|0, on|off or yes|no"});
}

TEST(ParamErrors, ConfigFileErrorsNameFileAndLine) {
    temp_dir d;
    write_file(d / "bad.cfg", "lnt.k = 3\n# fine\nthis line has no equals sign\n");
    expect_error(lnt_sim({"params", "--config", d / "bad.cfg"}),
                 {d / "bad.cfg" + ":3", "this line has no equals sign"});
    write_file(d / "range.cfg", "\nlnt.shift = 9\n");
    expect_error(lnt_sim({"params", "--config", d / "range.cfg"}),
                 {"lnt.shift", d / "range.cfg" + ":2"});
    expect_error(lnt_sim({"params", "--config", d / "none.cfg"}),
                 {d / "none.cfg", "(No such file or directory)"});
}

// --- usage errors ------------------------------------------------------------------------

TEST(UsageErrors, ExitTwoNamingTheArgument) {
    temp_dir d;
    expect_usage_error(lnt_sim({"run", "--variant", "v9", "--out", d / "out"}),
                       {"unknown variant 'v9'"});
    EXPECT_FALSE(fs::exists(d / "out"));
    expect_usage_error(lnt_sim({"run", "--bogus", "--out", d / "out"}),
                       {"unknown option '--bogus' for 'run'"});
    expect_usage_error(lnt_sim({"run", "--frames", "1"}), {"run needs --out"});
    expect_usage_error(lnt_sim({"bench", "--frames", "0"}), {"--frames '0'", "[1, 10000000]"});
    EXPECT_TRUE(entries(d.str()).empty());
}

// A --set that is no KEY=VALUE is bad usage, as a bad --frames is: exit 2, not 1.
TEST(UsageErrors, AMalformedSetExitsTwo) {
    temp_dir d;
    expect_usage_error(lnt_sim({"run", "--set", "lnt.width", "--out", d / "o"}),
                       {"--set 'lnt.width': expected KEY=VALUE"});
    expect_usage_error(lnt_sim({"params", "--set", "lnt.k="}), {"'lnt.k'", "empty value"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

// --frames says its range, and its upper end is taken (the last --frames then wins).
TEST(UsageErrors, FramesSaysItsRange) {
    temp_dir d;
    expect_usage_error(lnt_sim({"run", "--frames", "10000001", "--out", d / "o"}),
                       {"--frames '10000001': expected a whole number in [1, 10000000]"});
    const result r = lnt_sim({"run", "--frames", "10000000", "--frames", "1", "--out", d / "o"});
    EXPECT_EQ(r.code, 0) << describe(r);
}

// A bad bit of a fault is a usage error in the shape of every error line.
TEST(UsageErrors, ABadFaultBitIsAnErrorLine) {
    temp_dir d;
    expect_usage_error(lnt_sim({"run", "--variant", "v2", "--inject",
                                "fsl:v2.pu0_rgbfil_g.fsl_in:40@5", "--out", d / "o"}),
                       {"--inject fsl:v2.pu0_rgbfil_g.fsl_in:40@5", "'40'", "[0, 31]"});
}

// Options that would change nothing are refused, not ignored.
TEST(UsageErrors, ResizeOnSyntheticAndJobsWithOneVariantAreRefused) {
    temp_dir d;
    expect_usage_error(lnt_sim({"run", "--resize", "--out", d / "o"}),
                       {"--resize", "synthetic stream", "leave --resize out"});
    expect_usage_error(lnt_sim({"bench", "--input", "synthetic:3", "--resize"}),
                       {"--resize", "synthetic stream"});
    for (const char* variant : {"golden", "v1"})
        expect_usage_error(lnt_sim({"run", "--variant", variant, "-j", "2", "--out", d / "o"}),
                           {"-j runs --variant all's processes",
                            std::string("--variant ") + variant, "leave -j out"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

// A directory given where a file is expected is said to be one.
TEST(IoErrors, ADirectoryForAFileIsSaidToBeOne) {
    temp_dir d;
    fs::create_directory(d / "confdir");
    expect_error(lnt_sim({"params", "--config", d / "confdir"}),
                 {"--config '" + d / "confdir" + "': a directory, not a file"});
    expect_error(lnt_sim({"run", "--roi-valid", d / "confdir", "--out", d / "o"}),
                 {"--roi-valid '" + d / "confdir" + "': a directory, not a file"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

// --resize enlarging a small or thin image warns once, naming the first such file and the
// scale. The scales: a 3x3 image's 4:3 centre crop is 3 x (3*480/640 = 2) pixels, 640/3 =
// 213.3x; a 4000x10 image's is (10*640/480 = 13) x 10, 640/13 = 49.2x (not said: once).
TEST(Run, ResizeWarnsOnceWhenItEnlarges) {
    temp_dir d;
    fs::create_directory(d / "in");
    cv::imwrite(d / "in/a.png", cv::Mat(3, 3, CV_8UC3, cv::Scalar(40, 90, 140)));
    cv::imwrite(d / "in/b.png", cv::Mat(10, 4000, CV_8UC3, cv::Scalar(40, 90, 140)));
    const result r = lnt_sim({"run", "--input", d / "in", "--resize", "--out", d / "o"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "lnt-sim: warning: " + d / "in/a.png" +
                         ": --resize enlarges it 213.3x (3x3, centre crop 3x2, to 640x480) (said "
                         "for the first such frame only)\n");
    // Shrinking is what --resize is for: no warning.
    cv::imwrite(d / "in/a.png", cv::Mat(960, 1280, CV_8UC3, cv::Scalar(40, 90, 140)));
    fs::remove(d / "in/b.png");
    const result big = lnt_sim({"run", "--input", d / "in", "--resize", "--out", d / "big"});
    ASSERT_EQ(big.code, 0) << describe(big);
    EXPECT_EQ(big.err, "");
}

// A frame too large for the memory map's frame buffers names the parameters and the sizes:
// 960 x 720 x 3 = 2073600 bytes, over the 1 MB (1048576-byte) buffer.
TEST(ParamErrors, AFrameTooLargeForItsBufferNamesTheParameters) {
    temp_dir d;
    expect_error(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--set", "lnt.width=960",
                          "--set", "lnt.height=720", "--out", d / "o"}),
                 {"v1: a frame does not fit its 1 MB buffer",
                  "lnt.width x lnt.height = 960 x 720 x 3 bytes = 2073600 > 1048576"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

// --- options as CLI11 reads them: help, --opt=value, suggestions, --version ------------------

namespace {
// The options of `command`'s synopsis in the pinned usage text: -j and every --name.
std::set<std::string> synopsis_options(const std::string& command) {
    std::set<std::string> names;
    bool in = false;
    for (const std::string& l : lines_of(usage_text())) {
        if (l.rfind("  lnt-sim ", 0) == 0)
            in = l.rfind("  lnt-sim " + command + " ", 0) == 0;
        else if (l.rfind("                ", 0) != 0)
            in = false; // not a continuation line
        if (!in) continue;
        std::istringstream words(l);
        for (std::string w; words >> w;) {
            w.erase(0, w.find_first_not_of('['));
            w = w.substr(0, w.find_first_of("]. "));
            if (w == "-j" || (w.rfind("--", 0) == 0 && w.size() > 2)) names.insert(w);
        }
    }
    return names;
}
} // namespace

// `COMMAND --help` (and `help COMMAND`) lists exactly the options of the command's synopsis,
// each with a description.
TEST(Help, EachCommandsHelpDescribesEveryOptionOfItsSynopsis) {
    for (const char* command : {"run", "bench", "compare", "params", "map", "sweep"}) {
        SCOPED_TRACE(command);
        const result h = lnt_sim({command, "--help"});
        ASSERT_EQ(h.code, 0) << describe(h);
        EXPECT_EQ(h.err, "");
        EXPECT_EQ(lnt_sim({"help", command}).out, h.out);
        EXPECT_EQ(lnt_sim({command, "-h"}).out, h.out);
        const std::set<std::string> expected = synopsis_options(command);
        ASSERT_FALSE(expected.empty());
        std::set<std::string> listed;
        for (const std::string& l : lines_of(h.out)) {
            if (l.rfind("  -", 0) != 0) continue;
            std::istringstream words(l);
            std::string name;
            words >> name;
            if (name == "-h,--help") continue;
            listed.insert(name);
            // The value's name (if any), then a description of a few words.
            int count = 0;
            for (std::string w; words >> w;) ++count;
            EXPECT_GE(count, 3) << "no description: " << l;
        }
        EXPECT_EQ(listed, expected) << h.out;
    }
    const result run = lnt_sim({"run", "--help"});
    EXPECT_TRUE(mentions_all(run.out, {"Usage: lnt-sim run", "FAULT: flip:MEMORY", "Variants:"}));
    EXPECT_EQ(run.out.find("child-of-all"), std::string::npos) << "internal: not listed";
    expect_usage_error(lnt_sim({"help", "rnu"}),
                       {"help takes no arguments, or a command", "not 'rnu'; did you mean 'run'?"});
    const result sweep = lnt_sim({"sweep", "--help"});
    EXPECT_TRUE(mentions_all(sweep.out, {"Usage: lnt-sim sweep", "Exit codes:"}));
    expect_usage_error(lnt_sim({"help", "swep"}), {"not 'swep'; did you mean 'sweep'?"});
}

TEST(Help, VersionIsOneLine) {
    const result r = lnt_sim({"--version"});
    EXPECT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "");
    EXPECT_TRUE(std::regex_match(r.out, std::regex("lnt-sim [0-9]+\\.[0-9]+(\\.[0-9]+)*\n")))
        << r.out;
    expect_usage_error(lnt_sim({"--version", "run"}), {"--version takes no arguments"});
}

TEST(Options, ValueAfterEqualsOrSpaceAndTheLastOfARepeatedOneWins) {
    temp_dir d;
    const result r = lnt_sim({"run", "--frames=2", "--out=" + (d / "o")});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(entries(d / "o/golden/masks"), (std::vector<std::string>{"0000.png", "0001.png"}));
    const result p = lnt_sim(
        {"params", "--set=lnt.k=4", "--set", "lnt.shift=2", "--variant", "v1", "--variant=golden"});
    ASSERT_EQ(p.code, 0) << describe(p);
    EXPECT_TRUE(mentions_all(
        "\n" + p.out, {"\nlnt.k = 4  (int [2, 16], default 3, from --set)", "\nlnt.shift = 2  ("}));
    EXPECT_EQ(p.out.find("\nv1."), std::string::npos) << "--variant=golden came last";
    expect_usage_error(lnt_sim({"bench", "--frames=0"}), {"--frames '0'", "[1, 10000000]"});
    expect_usage_error(lnt_sim({"run", "--out"}), {"--out needs a value"});
    expect_usage_error(lnt_sim({"run", "-j2", "--tolerance", "1", "--out", d / "x"}),
                       {"unknown option '--tolerance' for 'run' (an option of compare)"});
    expect_usage_error(lnt_sim({"run", "stray", "--out", d / "x"}),
                       {"unexpected argument 'stray' for 'run'"});
    expect_usage_error(lnt_sim({"run", "--out", d / "x", "--", "--frames", "1"}),
                       {"unexpected argument '--' for 'run'"});
    expect_usage_error(lnt_sim({"run", "--resize=maybe", "--out", d / "x"}),
                       {"--resize 'maybe': a switch takes no value (or true or false)"});
    const result off = lnt_sim({"run", "--frames", "1", "--overlay=false", "--out", d / "off"});
    ASSERT_EQ(off.code, 0) << describe(off);
    EXPECT_FALSE(fs::exists(d / "off/golden/overlay")) << "--overlay=false";
    EXPECT_FALSE(fs::exists(d / "x"));
}

TEST(UsageErrors, AMistypedOptionCommandOrVariantNamesTheOneMeant) {
    temp_dir d;
    for (const std::vector<std::string>& frames :
         std::vector<std::vector<std::string>>{{"--fraems", "3"}, {"--fraems=3"}}) {
        std::vector<std::string> args = {"run"};
        args.insert(args.end(), frames.begin(), frames.end());
        args.insert(args.end(), {"--out", d / "o"});
        expect_usage_error(lnt_sim(args),
                           {"unknown option '--fraems' for 'run'; did you mean '--frames'?"});
    }
    expect_usage_error(lnt_sim({"bench", "--varaint", "v1"}),
                       {"unknown option '--varaint' for 'bench'; did you mean '--variant'?"});
    expect_usage_error(lnt_sim({"rnu", "--frames", "1"}),
                       {"unknown command 'rnu'; did you mean 'run'?"});
    expect_usage_error(lnt_sim({"params", "--frames", "3"}),
                       {"unknown option '--frames' for 'params' (an option of run and bench)"});
    expect_usage_error(lnt_sim({"run", "--variant", "v11", "--out", d / "o"}),
                       {"unknown variant 'v11'", "; did you mean 'v1'?"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

TEST(ParamErrors, AMistypedKeyNamesTheKeyMeant) {
    expect_error(lnt_sim({"params", "--variant", "v1", "--set", "v1.pu0.clok_mhz=1"}),
                 {"'v1.pu0.clok_mhz' (from --set; did you mean 'v1.pu0.clock_mhz'?)"});
    const result p = lnt_sim({"params", "--set", "lnt.shfit=2"});
    expect_error(p, {"'lnt.shfit' (from --set; did you mean 'lnt.shift'?)"});
}

// A key of a variant the run does not simulate is not a typo: the error says whose it is.
TEST(ParamErrors, AnotherVariantsKeyIsSaidToBeItsOwn) {
    temp_dir d;
    const std::vector<std::string> hint = {"parameter 'v1.x' is v1's",
                                           "a golden run simulates no variant",
                                           "use --variant v1 (or all)"};
    expect_error(lnt_sim({"params", "--set", "v1.x=1"}), hint);
    expect_error(lnt_sim({"run", "--variant", "golden", "--frames", "1", "--set", "v1.x=1", "--out",
                          d / "o"}),
                 hint);
    write_file(d / "v1.toml", "[v1.pu0]\npipeline = 3\n");
    expect_error(lnt_sim({"bench", "--config", d / "v1.toml"}),
                 {"parameter 'v1.pu0.pipeline' is v1's", "a golden run"});
    EXPECT_EQ(entries(d.str()), std::vector<std::string>{"v1.toml"});
}

// --- input and output errors -------------------------------------------------------------

TEST(IoErrors, BadInputOrOutputIsNamed) {
    temp_dir d;
    // Input errors found on opening the stream come before any output is created.
    expect_error(lnt_sim({"run", "--input", d / "nowhere.png", "--out", d / "out"}),
                 {d / "nowhere.png", "no such file"});
    EXPECT_FALSE(fs::exists(d / "out"));
    // An output directory under a regular file cannot be created.
    write_file(d / "file.txt", "x");
    expect_error(lnt_sim({"run", "--frames", "1", "--out", d / "file.txt/out"}),
                 {d / "file.txt/out", "cannot create", "(Not a directory)"});
    expect_error(lnt_sim({"run", "--frames", "1", "--out", d / "file.txt"}),
                 {d / "file.txt", "cannot create", "(it exists and is not a directory)"});
    EXPECT_EQ(read_file(d / "file.txt"), "x");
    // An empty file or directory name is the option's error, named.
    expect_usage_error(lnt_sim({"run", "--input", "", "--out", d / "out"}),
                       {"--input ''", "expected a directory of images, a video"});
    for (const char* option : {"--config", "--roi-valid", "--truth", "--out"})
        expect_usage_error(lnt_sim({"run", option, "", "--out", d / "out"}),
                           {std::string(option) + " '': expected a"});
    expect_usage_error(lnt_sim({"bench", "--input", ""}), {"--input ''"});
    EXPECT_FALSE(fs::exists(d / "out"));
}

// OpenCV's videoio logs its backends' failures (GStreamer, CAP_IMAGES: about ten lines) unless
// lnt-sim silences its logging: the user sees lnt-sim's one line only.
TEST(IoErrors, UnopenableVideoErrorIsOneLine) {
    temp_dir d;
    write_file(d / "bogus.avi", "not a video");
    expect_error(lnt_sim({"bench", "--input", d / "bogus.avi"}),
                 {d / "bogus.avi", "cannot be opened as a video"});
    // FFmpeg's own log ("moov atom not found") is off too.
    write_file(d / "fake.mp4", "not a video");
    expect_error(lnt_sim({"bench", "--input", d / "fake.mp4"}),
                 {d / "fake.mp4", "cannot be opened as a video"});
}

// Frames 0 and 1 are good, frame 2 is `bad`; the run must fail naming it and leave nothing.
void expect_mid_stream_failure_leaves_nothing(const std::string& bad) {
    temp_dir d;
    write_frames(d / "in", 3);
    write_file(d / "in/2.png", bad);
    const result r = lnt_sim({"run", "--input", d / "in", "--overlay", "--out", d / "out"});
    // One line, lnt-sim's: libpng's own "libpng error: ..." is in it, not before it.
    expect_error(r, {d / "in/2.png", "not an image"});
    // Whatever the run created is gone (staging directory included); the directory itself
    // may remain, empty.
    expect_no_output(d / "out");
}

TEST(IoErrors, CorruptThirdImageLeavesNoOutput) {
    {
        SCOPED_TRACE("text named .png");
        expect_mid_stream_failure_leaves_nothing("this is not a PNG");
    }
    {
        SCOPED_TRACE("PNG cut in half");
        cv::Mat noise(480, 640, CV_8UC3);
        cv::randu(noise, 0, 256);
        std::vector<uchar> png;
        ASSERT_TRUE(cv::imencode(".png", noise, png));
        expect_mid_stream_failure_leaves_nothing(
            std::string(png.begin(), png.begin() + png.size() / 2));
    }
}

// RGBA frames are taken as RGB, their alpha ignored, and a decoder's warning on a frame it
// decoded is lnt-sim's line: each said once a run, naming the first frame it concerns.
TEST(IoErrors, AlphaAndDecoderWarningsAreSaidOnce) {
    temp_dir d;
    write_frames(d / "rgb", 4);
    fs::copy(d / "rgb", d / "in");
    for (int i : {1, 2}) {
        cv::Mat bgr = cv::imread(d / ("in/" + std::to_string(i) + ".png")), bgra;
        cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
        ASSERT_TRUE(cv::imwrite(d / ("in/" + std::to_string(i) + ".png"), bgra));
    }
    const result r = lnt_sim({"run", "--input", d / "in", "--out", d / "out"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "lnt-sim: warning: " + d / "in/1.png" +
                         ": RGBA image: its alpha channel is ignored (said for the first such "
                         "frame only)\n");
    // The alpha is dropped, nothing else: the masks are the RGB frames'.
    ASSERT_EQ(lnt_sim({"run", "--input", d / "rgb", "--out", d / "rgb-out"}).code, 0);
    EXPECT_EQ(read_file(d / "out/golden/frames.jsonl"),
              read_file(d / "rgb-out/golden/frames.jsonl"));
    for (const char* m : {"0000.png", "0001.png", "0002.png", "0003.png"})
        EXPECT_EQ(read_file(d / (std::string("out/golden/masks/") + m)),
                  read_file(d / (std::string("rgb-out/golden/masks/") + m)))
            << m;
    // A JPEG libjpeg decodes with a warning ("Corrupt JPEG data: 1 extraneous bytes before
    // marker 0xd9": a stray byte after its last block), twice.
    fs::create_directories(d / "jpeg");
    std::vector<uchar> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", solid(640, 480, 150, 120, 90), jpeg));
    jpeg.insert(jpeg.end() - 2, {0x00, 0x00});
    for (const char* name : {"a.jpg", "b.jpg"})
        write_file(d / (std::string("jpeg/") + name), std::string(jpeg.begin(), jpeg.end()));
    const result j = lnt_sim({"bench", "--input", d / "jpeg"});
    ASSERT_EQ(j.code, 0) << describe(j);
    EXPECT_EQ(lines_of(j.out).size(), 1u) << j.out;
    ASSERT_EQ(lines_of(j.err).size(), 1u) << j.err;
    EXPECT_TRUE(mentions_all(
        j.err, {"lnt-sim: warning: " + d / "jpeg/a.jpg" + ": the decoder warns: Corrupt JPEG data",
                "(said for the first such frame only)"}));
    // --variant all: the children read the same frames and say nothing; the run says it once.
    const result all = lnt_sim(
        {"run", "--variant", "all", "--input", d / "in", "--frames", "2", "--out", d / "all"});
    ASSERT_EQ(all.code, 0) << describe(all);
    EXPECT_EQ(lines_of(all.err).size(), 1u) << all.err;
    EXPECT_TRUE(mentions_all(all.err, {d / "in/1.png", "alpha channel is ignored"}));
}

TEST(IoErrors, FailedRunKeepsThePreviousOutput) {
    temp_dir d;
    ASSERT_EQ(lnt_sim({"run", "--frames", "2", "--out", d.str()}).code, 0);
    const std::string before = read_file(d / "golden/frames.jsonl");
    write_file(d / "roi.txt", "1\n1\n");
    // Three frames, two verdicts: the third frame fails after two were written.
    expect_error(lnt_sim({"run", "--frames", "3", "--roi-valid", d / "roi.txt", "--out", d.str()}),
                 {d / "roi.txt", "frame 2"});
    EXPECT_EQ(entries(d.str()),
              (std::vector<std::string>{"golden", "roi.txt", "summary.json", "summary.md"}));
    EXPECT_EQ(read_file(d / "golden/frames.jsonl"), before);
    EXPECT_EQ(entries(d / "golden/masks"), (std::vector<std::string>{"0000.png", "0001.png"}));
}

namespace {
// The simulated variants this build has, as `lnt-sim help` lists them.
std::vector<std::string> registered_variants() {
    const result r = lnt_sim({"help"});
    std::vector<std::string> names;
    bool listed = false;
    for (const std::string& l : lines_of(r.out)) {
        if (l == "Variants:")
            listed = true;
        else if (listed && l.rfind("  ", 0) == 0)
            names.push_back(l.substr(2, l.find(':') - 2));
    }
    return names;
}
} // namespace

// The variants a message offers are the registry's (as `lnt-sim help` lists them), and each
// command's list is what that command takes.
TEST(UsageErrors, VariantListsAreTheRegistrysAndWhatTheCommandTakes) {
    temp_dir d;
    const std::vector<std::string> sims = registered_variants();
    ASSERT_GE(sims.size(), 2u);
    const auto either = [](std::vector<std::string> names) { // "a, b or c"
        std::string text = names.back();
        names.pop_back();
        if (names.empty()) return text;
        std::string head = names[0];
        for (std::size_t i = 1; i < names.size(); ++i) head += ", " + names[i];
        return head + " or " + text;
    };
    std::vector<std::string> with_all = sims, with_golden = {"golden"};
    with_all.push_back("all");
    with_golden.insert(with_golden.end(), sims.begin(), sims.end());
    expect_usage_error(
        lnt_sim({"run", "--trace", "--out", d / "o"}),
        {"--trace records a simulated variant's schedule: use --variant " + either(with_all)});
    expect_usage_error(lnt_sim({"map", "--variant", "all"}),
                       {"unknown variant 'all' (map takes " + either(sims) + ")"});
    expect_usage_error(lnt_sim({"map", "--variant", "golden"}), {"use --variant " + either(sims)});
    expect_usage_error(lnt_sim({"bench", "--variant", "all"}),
                       {"unknown variant 'all' (bench takes " + either(with_golden) + ")"});
    std::vector<std::string> run_takes = with_golden;
    run_takes.push_back("all");
    expect_usage_error(lnt_sim({"run", "--variant", "v0", "--out", d / "o"}),
                       {"(run takes " + either(run_takes) + ")"});
    EXPECT_FALSE(fs::exists(d / "o"));
}

// --- the output directory ----------------------------------------------------------------

// A directory that holds anything but a previous lnt-sim output is the user's: refused, and
// left exactly as it was (the golden/ here is the user's own, not an output to replace).
TEST(OutputDir, ANonEmptyDirectoryThatIsNoOutputIsRefusedAndUntouched) {
    temp_dir d;
    fs::create_directories(d / "mine/golden");
    write_file(d / "mine/golden/keep.txt", "keep");
    write_file(d / "mine/notes.txt", "notes");
    const auto untouched = [&] {
        EXPECT_EQ(entries(d / "mine"), (std::vector<std::string>{"golden", "notes.txt"}));
        EXPECT_EQ(entries(d / "mine/golden"), std::vector<std::string>{"keep.txt"});
        EXPECT_EQ(read_file(d / "mine/golden/keep.txt"), "keep");
        EXPECT_EQ(read_file(d / "mine/notes.txt"), "notes");
    };
    expect_error(lnt_sim({"run", "--frames", "1", "--out", d / "mine"}),
                 {d / "mine" + ": not empty and not an lnt-sim output", "'golden', 'notes.txt'"});
    untouched();
    expect_error(lnt_sim({"run", "--variant", "all", "--frames", "1", "--out", d / "mine"}),
                 {d / "mine", "not an lnt-sim output"});
    untouched();
    // A summary.json that is not lnt-sim's does not make the directory an output.
    write_file(d / "mine/summary.json", "{\"mine\": true}\n");
    expect_error(lnt_sim({"run", "--frames", "1", "--out", d / "mine"}),
                 {"not an lnt-sim output", "'summary.json'"});
    EXPECT_EQ(read_file(d / "mine/summary.json"), "{\"mine\": true}\n");
}

// A previous output is replaced whole: after an `all` run, a v1 run leaves no golden/ (nor
// v2/, ...) beside its summary, and a golden run then no v1/. A file of the user's beside the
// outputs stays.
TEST(OutputDir, APreviousOutputIsReplacedWholeLeavingNoStaleVariant) {
    temp_dir d;
    const result all = lnt_sim({"run", "--variant", "all", "--frames", "1", "--out", d / "o"});
    ASSERT_EQ(all.code, 0) << describe(all);
    std::vector<std::string> expected = {"golden", "summary.json", "summary.md"};
    for (const std::string& v : registered_variants()) expected.push_back(v);
    std::sort(expected.begin(), expected.end());
    ASSERT_EQ(entries(d / "o"), expected);
    write_file(d / "o/notes.txt", "mine");

    const result v1 = lnt_sim({"run", "--variant", "v1", "--frames", "1", "--out", d / "o"});
    ASSERT_EQ(v1.code, 0) << describe(v1);
    EXPECT_EQ(entries(d / "o"),
              (std::vector<std::string>{"notes.txt", "summary.json", "summary.md", "v1"}));
    EXPECT_EQ(nlohmann::json::parse(read_file(d / "o/summary.json"))["run"]["variants"],
              nlohmann::json::array({"v1"}));

    const result golden = lnt_sim({"run", "--frames", "1", "--out", d / "o"});
    ASSERT_EQ(golden.code, 0) << describe(golden);
    EXPECT_EQ(entries(d / "o"),
              (std::vector<std::string>{"golden", "notes.txt", "summary.json", "summary.md"}));
    EXPECT_EQ(read_file(d / "o/notes.txt"), "mine");
}

// The config file is TOML: tables name parameters as dotted keys do, and a syntax error names
// the file and line.
TEST(Params, ConfigFileIsTomlWithTables) {
    temp_dir d;
    write_file(d / "v1.toml", "lnt.shift = 4\n"
                              "[v1.pu0]\n"
                              "pipeline = 3\n"
                              "[v1.camera]\n"
                              "policy = drop  # a bare word, as before TOML\n");
    const result r = lnt_sim({"params", "--variant", "v1", "--config", d / "v1.toml"});
    ASSERT_EQ(r.code, 0) << describe(r);
    const std::string out = "\n" + r.out;
    for (const auto& [line, key_value] : std::vector<std::pair<int, std::string>>{
             {1, "lnt.shift = 4"}, {3, "v1.pu0.pipeline = 3"}, {5, "v1.camera.policy = drop"}}) {
        const auto at = out.find("\n" + key_value + "  (");
        ASSERT_NE(at, std::string::npos) << key_value << " in " << r.out;
        const std::string l = out.substr(at + 1, out.find('\n', at + 1) - at - 1);
        EXPECT_NE(l.find("from " + (d / "v1.toml") + ":" + std::to_string(line) + ")"),
                  std::string::npos)
            << l;
    }
    write_file(d / "bad.toml", "lnt.shift = 4\n[v1.pu0\npipeline = 3\n");
    expect_error(lnt_sim({"params", "--variant", "v1", "--config", d / "bad.toml"}),
                 {d / "bad.toml" + ":2:", "not TOML", "in '[v1.pu0'"});
}

TEST(Variants, RunV1WritesItsReportsAndCompareJudgesThem) {
    temp_dir d;
    const result r =
        lnt_sim({"run", "--variant", "all", "--frames", "2", "--trace", "--out", d / "a"});
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_TRUE(mentions_all(r.out, {"identical to golden on every frame", "S10", "frame latency"}))
        << r.out;
    std::vector<std::string> want{"golden", "summary.json", "summary.md"};
    for (const std::string& v : registered_variants()) want.push_back(v);
    std::sort(want.begin(), want.end());
    EXPECT_EQ(entries(d / "a"), want);
    EXPECT_EQ(entries(d / "a/v1"),
              (std::vector<std::string>{"components.csv", "frames.csv", "frames.jsonl", "masks",
                                        "stages.csv", "trace.json"}));
    // The variant's masks are the golden ones, byte for byte.
    for (const char* m : {"masks/0000.png", "masks/0001.png"})
        EXPECT_EQ(read_file(d / (std::string("a/v1/") + m)),
                  read_file(d / (std::string("a/golden/") + m)))
            << m;
    const std::string stages = read_file(d / "a/v1/stages.csv");
    EXPECT_EQ(stages.substr(0, stages.find('\n')), "frame,stage,unit,start_cycle,end_cycle,cycles");
    for (const char* row : {"\n0,S1,pu0,", "\n0,S9,all,", "\n1,S10,all,", "\n1,S5,pu1,"})
        EXPECT_NE(stages.find(row), std::string::npos) << row;
    const nlohmann::json trace = nlohmann::json::parse(read_file(d / "a/v1/trace.json"));
    std::set<std::string> tracks;
    for (const auto& e : trace["traceEvents"])
        if (e["ph"] == "M" && e["name"] == "thread_name")
            tracks.insert(e["args"]["name"].get<std::string>());
    for (const char* t :
         {"v1.pu0", "v1.pu1", "v1.pu2", "v1.cdma", "v1.mb_pu0_pu1.pu0", "v1.mb_pu0_pu1.pu1"})
        EXPECT_EQ(tracks.count(t), 1u) << t;
    for (const char* t : {"v1.cdma.m_axi.read", "v1.cdma.m_axi.write", "v1.pu0.M_AXI_DP"})
        EXPECT_EQ(tracks.count(t), 0u) << t << ": bus transactions are --trace-level all's only";

    // The same run again compares equal and writes the same trace, byte for byte; a slower PU0
    // is flagged, and passes a loose tolerance.
    ASSERT_EQ(
        lnt_sim({"run", "--variant", "all", "--frames", "2", "--trace", "--out", d / "b"}).code, 0);
    for (const std::string& v : registered_variants())
        EXPECT_EQ(read_file(d / ("b/" + v + "/trace.json")),
                  read_file(d / ("a/" + v + "/trace.json")))
            << v;
    ASSERT_EQ(lnt_sim({"run", "--variant", "all", "--frames", "2", "--set", "v1.pu0.pipeline=3",
                       "--out", d / "c"})
                  .code,
              0);
    result c = lnt_sim({"compare", d / "a", d / "b"});
    EXPECT_EQ(c.code, 0) << describe(c);
    c = lnt_sim({"compare", d / "a", d / "c"});
    EXPECT_EQ(c.code, 1) << describe(c);
    EXPECT_TRUE(mentions_all(c.out, {"S1 ", "beyond tolerance"})) << c.out;
    EXPECT_EQ(lnt_sim({"compare", d / "a/summary.json", d / "c", "--tolerance", "1000"}).code, 0);
    expect_error(lnt_sim({"compare", d / "a", d / "nowhere"}), {d / "nowhere"});
    expect_usage_error(lnt_sim({"compare", d / "a"}), {"compare needs two runs"});
}

// compare notes a parameter one run set and the other did not with the value in force in
// each (summary.json's run.parameter_values), not "its default": 64 is V1's own burst length.
TEST(Variants, CompareNotesTheEffectiveValueOfAParameter) {
    temp_dir d;
    const auto run = [&](const std::string& dir, const std::vector<std::string>& extra) {
        std::vector<std::string> args = {"run", "--variant", "v1", "--frames", "1"};
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.end(), {"--out", d / dir});
        const result r = lnt_sim(args);
        ASSERT_EQ(r.code, 0) << describe(r);
    };
    run("plain", {});
    run("b16", {"--set", "v1.cdma.burst_beats=16"});
    run("b64", {"--set", "v1.cdma.burst_beats=64"});
    const nlohmann::json values =
        nlohmann::json::parse(read_file(d / "plain/summary.json"))["run"]["parameter_values"];
    EXPECT_EQ(values["v1.cdma.burst_beats"], "64");
    EXPECT_EQ(values["lnt.k"], "3");
    EXPECT_GT(values.size(), 200u) << "every parameter, defaults included";
    result c = lnt_sim({"compare", d / "b16", d / "plain"});
    EXPECT_TRUE(mentions_all(c.out, {"note: parameter v1.cdma.burst_beats = 16 vs 64 (not set)\n"}))
        << c.out;
    c = lnt_sim({"compare", d / "plain", d / "b64"});
    EXPECT_EQ(c.code, 0) << describe(c);
    EXPECT_TRUE(mentions_all(
        c.out, {"note: parameter v1.cdma.burst_beats = 64 (not set) vs 64: the same value\n"}))
        << c.out;
    // An all run's values are its children's: V1's from V1's process.
    ASSERT_EQ(lnt_sim({"run", "--variant", "all", "--frames", "1", "--out", d / "all"}).code, 0);
    const nlohmann::json all = nlohmann::json::parse(read_file(d / "all/summary.json"));
    EXPECT_EQ(all["run"]["parameter_values"]["v1.cdma.burst_beats"], "64");
    c = lnt_sim({"compare", d / "b16", d / "all"});
    EXPECT_TRUE(mentions_all(c.out, {"note: parameter v1.cdma.burst_beats = 16 vs 64 (not set)\n"}))
        << c.out;
    // Summaries from before parameter_values: the note can only say "its default".
    for (const char* dir : {"b16", "plain"}) {
        nlohmann::json old =
            nlohmann::json::parse(read_file(d / (std::string(dir) + "/summary.json")));
        old["run"].erase("parameter_values");
        write_file(d / (std::string(dir) + "-old.json"), old.dump());
    }
    c = lnt_sim({"compare", d / "b16-old.json", d / "plain-old.json"});
    EXPECT_TRUE(mentions_all(c.out, {"note: parameter v1.cdma.burst_beats = 16 vs its default\n"}))
        << c.out;
}

TEST(Variants, DropPolicyWritesOnlyTheProcessedFrames) {
    // V1 takes about 0.75 s a frame, the camera 15 fps into 3 buffers: it drops most frames.
    // Which ones is derived in v1_camera_ring; here, that every output agrees on them. V1 runs
    // in its own process under --variant all; golden, in this one, processes the whole stream.
    temp_dir d;
    const result r = lnt_sim({"run", "--variant", "all", "--frames", "12", "--set",
                              "v1.camera.policy=drop", "--out", d.str()});
    ASSERT_EQ(r.code, 0) << describe(r);
    const nlohmann::json summary = nlohmann::json::parse(read_file(d / "summary.json"));
    EXPECT_EQ(summary["run"]["frames"], 12) << "the stream's frames";
    const nlohmann::json& v1 = summary["variants"]["v1"];
    const std::vector<int> dropped = v1["dropped_frames"].get<std::vector<int>>();
    ASSERT_FALSE(dropped.empty()) << describe(r);
    const std::set<int> drop(dropped.begin(), dropped.end());
    EXPECT_EQ(drop.size(), dropped.size()) << "a frame dropped twice";
    for (int n = 0; n < 3; ++n) EXPECT_EQ(drop.count(n), 0u) << "an empty ring takes frame " << n;
    std::vector<int> processed, all_frames;
    std::vector<std::string> masks, all_masks;
    for (int n = 0; n < 12; ++n) {
        char name[16];
        std::snprintf(name, sizeof name, "%04d.png", n);
        all_frames.push_back(n);
        all_masks.push_back(name);
        if (drop.count(n)) continue;
        processed.push_back(n);
        masks.push_back(name);
    }
    EXPECT_EQ(v1["frames"], processed.size());
    EXPECT_TRUE(mentions_all(r.out, {"12 frames of synthetic:1, " + std::to_string(drop.size()) +
                                     " dropped by v1's camera"}))
        << r.out;
    // V1's outputs hold the frames it processed, golden's every frame. LNT learns from frame
    // to frame, so the masks are the same up to V1's first drop; V1's process checked every
    // frame it processed against golden on exactly those frames.
    EXPECT_EQ(entries(d / "v1/masks"), masks);
    EXPECT_EQ(entries(d / "golden/masks"), all_masks);
    for (int n = 0; n < *drop.begin(); ++n)
        EXPECT_EQ(read_file(d / ("v1/masks/" + masks[std::size_t(n)])),
                  read_file(d / ("golden/masks/" + masks[std::size_t(n)])))
            << n;
    EXPECT_TRUE(mentions_all(
        r.out, {"v1: everything the units moved and produced is identical to golden on every "
                "frame"}));
    for (const auto& [dir, expected] :
         {std::pair<std::string, std::vector<int>>{"v1", processed}, {"golden", all_frames}}) {
        std::vector<int> frames;
        for (const nlohmann::json& j : read_jsonl(d / (dir + "/frames.jsonl")))
            frames.push_back(j["frame"].get<int>());
        EXPECT_EQ(frames, expected) << dir << "/frames.jsonl";
    }
    // frames.csv: a row per stream frame, the dropped ones saying so.
    const std::vector<std::string> csv = lines_of(read_file(d / "v1/frames.csv"));
    ASSERT_EQ(csv.size(), 13u);
    for (int n = 0; n < 12; ++n) {
        const std::string& row = csv[std::size_t(n) + 1];
        EXPECT_EQ(row.substr(0, row.find(',')), std::to_string(n)) << row;
        const std::string status = row.substr(row.rfind(',') + 1);
        EXPECT_EQ(status, drop.count(n) ? "dropped" : "processed") << row;
    }
}

TEST(Variants, BadVariantConfigurationFailsBeforeSimulating) {
    temp_dir d;
    expect_error(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--set",
                          "v1.ba.size_bytes=2048", "--out", d / "o"}),
                 {"v1.ba.size_bytes", "3840"});
    expect_error(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--set", "v1.pu1.pipelin=3",
                          "--out", d / "o"}),
                 {"v1.pu1.pipelin"});
    // The v1 key is unknown to a golden-only run.
    expect_error(lnt_sim({"run", "--frames", "1", "--set", "v1.pu1.pipeline=3", "--out", d / "o"}),
                 {"v1.pu1.pipeline"});
    EXPECT_FALSE(fs::exists(d / "o")) << "a failed run leaves no output directory";
    const result b = lnt_sim({"bench", "--variant", "v1", "--frames", "2"});
    ASSERT_EQ(b.code, 0) << describe(b);
    const nlohmann::json j = nlohmann::json::parse(b.out);
    EXPECT_EQ(j["variant"], "v1");
    EXPECT_EQ(j["frames"], 2);
    EXPECT_GT(j["model_fps"].get<double>(), 0);
    EXPECT_GT(j["check_s"].get<double>(), 0); // golden ran on the frames the variant processed
    const result p = lnt_sim({"params", "--variant", "v1"});
    EXPECT_TRUE(mentions_all(
        p.out, {"\nv1.pu0.pipeline = 5", "v1.cdma.burst_beats = 64", "sim.quantum_ns"}))
        << p.out;
    expect_usage_error(lnt_sim({"help", "extra"}), {"help takes no arguments"});
}

TEST(Variants, StagingLeftByAKilledRunIsReclaimed) {
    temp_dir d;
    fs::create_directories(d / "o/.golden.partial-999999999/masks"); // no such process
    ASSERT_EQ(lnt_sim({"run", "--frames", "1", "--out", d / "o"}).code, 0);
    EXPECT_EQ(entries(d / "o"), (std::vector<std::string>{"golden", "summary.json", "summary.md"}));
}

TEST(Variants, PuSideMemoryLatencyIsCharged) {
    // S3 reads each of the ROI's 8192 pixels' 3 channels once from M (a byte load each): one
    // more cycle of port latency must cost exactly 8192 * 3 cycles more.
    temp_dir d;
    ASSERT_EQ(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--out", d / "a"}).code, 0);
    ASSERT_EQ(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--set",
                       "v1.m.a.latency_cycles=2", "--out", d / "b"})
                  .code,
              0);
    auto s3_cycles = [&](const std::string& dir) -> long {
        std::istringstream csv(read_file(dir + "/v1/stages.csv"));
        for (std::string line; std::getline(csv, line);)
            if (line.rfind("0,S3,pu1,", 0) == 0) return std::stol(line.substr(line.rfind(',') + 1));
        return -1;
    };
    ASSERT_GT(s3_cycles(d / "a"), 0);
    EXPECT_EQ(s3_cycles(d / "b") - s3_cycles(d / "a"), 8192L * 3);
}

} // namespace

// --inject: the outcome in the terminal and summary.json, and the exit code (0 masked, 3 sdc,
// 4 detected); malformed faults are usage errors; map names what faults can target.
// --- the trace: its levels and its errors -----------------------------------------------

namespace {
// The kinds of span (an event's cat) README documents for each --trace-level, and those each
// variant's units have: V1 no co-processor and no module; V2 co-processors; V3 co-processors
// (PU0's RGBfil) and HD and scoring modules.
const std::map<std::string, std::set<std::string>> level_kinds = {
    {"stages", {"stage", "frame"}},
    {"transfers", {"stage", "frame", "call", "module", "copy", "mailbox"}},
    {"all", {"stage", "frame", "call", "module", "copy", "mailbox", "bus"}}};
const std::map<std::string, std::set<std::string>> variant_kinds = {
    {"v1", {"stage", "frame", "copy", "mailbox", "bus"}},
    {"v2", {"stage", "frame", "call", "copy", "mailbox", "bus"}},
    {"v3", {"stage", "frame", "call", "module", "copy", "mailbox", "bus"}}};

// A span as a viewer shows it: its track's name, name, kind, start and duration.
using shown_span = std::vector<std::string>;

// The spans of a trace file, which must be complete JSON; `kinds` gets their kinds.
std::multiset<shown_span> trace_spans(const std::string& path, std::set<std::string>& kinds) {
    const std::string text = read_file(path);
    EXPECT_GE(text.size(), 4u) << path;
    EXPECT_EQ(text.substr(text.size() - std::min<std::size_t>(text.size(), 4)), "\n]}\n") << path;
    const nlohmann::json trace = nlohmann::json::parse(text);
    std::map<int, std::string> track;
    for (const nlohmann::json& e : trace["traceEvents"])
        if (e["ph"] == "M" && e["name"] == "thread_name")
            track[e["tid"].get<int>()] = e["args"]["name"].get<std::string>();
    std::multiset<shown_span> spans;
    for (const nlohmann::json& e : trace["traceEvents"]) {
        if (e["ph"] != "X") continue;
        const std::string kind = e["cat"].get<std::string>();
        kinds.insert(kind);
        EXPECT_EQ(track.count(e["tid"].get<int>()), 1u) << "an unnamed track in " << path;
        spans.insert({track[e["tid"].get<int>()], e["name"].get<std::string>(), kind,
                      e["ts"].dump(), e["dur"].dump()});
    }
    return spans;
}

std::multiset<shown_span> of_kinds(const std::multiset<shown_span>& spans,
                                   const std::set<std::string>& kinds) {
    std::multiset<shown_span> kept;
    for (const shown_span& s : spans)
        if (kinds.count(s[2])) kept.insert(s);
    return kept;
}
} // namespace

// Each level's trace.json (--trace-level alone: it implies --trace) is complete JSON holding
// exactly the documented kinds the variant has, and is the next level's trace without the
// kinds it leaves out: nothing else is dropped. On 320 x 240 frames (a quarter of the default's
// pixels, which every variant's partitions take, with the ROI moved inside): every kind still
// occurs, in a third of the trace, whose parsing here was most of the test's time under ASan.
TEST(Trace, EachLevelHoldsTheKindsDocumentedAndNoOthers) {
    temp_dir d;
    std::map<std::string, std::map<std::string, std::multiset<shown_span>>> spans;
    for (const auto& [level, kinds] : level_kinds) {
        SCOPED_TRACE(level);
        const result r =
            lnt_sim({"run", "--variant", "all", "--frames", "1", "--trace-level", level, "--set",
                     "lnt.width=320", "--set", "lnt.height=240", "--set", "lnt.roi.row=40", "--set",
                     "lnt.roi.col=16", "--set", "lnt.roi.rows_log2=5", "--out", d / level});
        ASSERT_EQ(r.code, 0) << describe(r);
        for (const auto& [variant, has] : variant_kinds) {
            std::set<std::string> seen, expected;
            spans[level][variant] = trace_spans(d / (level + "/" + variant + "/trace.json"), seen);
            std::set_intersection(kinds.begin(), kinds.end(), has.begin(), has.end(),
                                  std::inserter(expected, expected.end()));
            EXPECT_EQ(seen, expected) << variant;
        }
    }
    for (const auto& [variant, has] : variant_kinds) {
        EXPECT_EQ(of_kinds(spans["all"][variant], level_kinds.at("transfers")),
                  spans["transfers"][variant])
            << variant;
        EXPECT_EQ(of_kinds(spans["transfers"][variant], level_kinds.at("stages")),
                  spans["stages"][variant])
            << variant;
    }
}

TEST(Trace, ABadLevelOrAGoldenRunIsAUsageErrorWritingNothing) {
    temp_dir d;
    expect_usage_error(
        lnt_sim({"run", "--variant", "v1", "--trace-level", "bus", "--out", d / "o"}),
        {"--trace-level 'bus'", "expected stages, transfers or all"});
    expect_usage_error(lnt_sim({"run", "--variant", "v1", "--trace-level", "", "--out", d / "o"}),
                       {"--trace-level ''", "expected stages, transfers or all"});
    expect_usage_error(lnt_sim({"run", "--trace-level", "all", "--out", d / "o"}),
                       {"--trace-level records a simulated variant's schedule", "--variant"});
    expect_usage_error(lnt_sim({"run", "--trace", "--out", d / "o"}),
                       {"--trace records a simulated variant's schedule", "--variant"});
    expect_usage_error(lnt_sim({"bench", "--variant", "v1", "--trace-level", "all"}),
                       {"unknown option '--trace-level' for 'bench' (an option of run)"});
    EXPECT_TRUE(entries(d.str()).empty());
}

TEST(Faults, InjectClassifiesTheOutcomeAndExitsByIt) {
    temp_dir d;
    const result sdc = lnt_sim(
        {"run", "--variant", "v1", "--frames", "1", "--inject", "cdma-drop@7", "--out", d / "sdc"});
    EXPECT_EQ(sdc.code, 3) << describe(sdc);
    EXPECT_TRUE(mentions_all(sdc.out, {"fault cdma-drop@7: transfer 7 dropped its last burst",
                                       "v1: sdc:", "S1: decimated frame"}))
        << sdc.out;
    const nlohmann::json s = nlohmann::json::parse(read_file(d / "sdc/summary.json"));
    EXPECT_EQ(s["variants"][0]["outcome"], "sdc");
    EXPECT_TRUE(mentions_all(s["variants"][0]["first_difference"].get<std::string>(),
                             {"frame 0", "v1.ddr"}));
    EXPECT_EQ(s["variants"][0]["faults"][0]["fired"], true);

    const result hung = lnt_sim({"run", "--variant", "v1", "--frames", "2", "--inject",
                                 "mailbox:v1.mb_pu0_pu1@0", "--out", d / "hung"});
    EXPECT_EQ(hung.code, 4) << describe(hung);
    EXPECT_TRUE(mentions_all(hung.out, {"v1: detected:", "pu0 waits for"})) << hung.out;
    const nlohmann::json h = nlohmann::json::parse(read_file(d / "hung/summary.json"));
    EXPECT_EQ(h["variants"][0]["outcome"], "detected");

    const result masked = lnt_sim({"run", "--variant", "v1", "--frames", "1", "--inject",
                                   "cdma-drop@99999999", "--out", d / "masked"});
    EXPECT_EQ(masked.code, 0) << describe(masked);
    EXPECT_TRUE(mentions_all(masked.out, {"never fired", "v1: masked:"})) << masked.out;

    expect_usage_error(
        lnt_sim({"run", "--variant", "v1", "--inject", "cdma-drop", "--out", d / "x"}),
        {"--inject cdma-drop"});
    expect_usage_error(lnt_sim({"run", "--inject", "cdma-drop@1", "--out", d / "x"}),
                       {"--inject", "--variant"});
    const result m = lnt_sim({"map", "--variant", "v1"});
    EXPECT_EQ(m.code, 0) << describe(m);
    EXPECT_TRUE(mentions_all(m.out, {"ddr                0x80000000", "mb_pu0_pu1.s0", "pu0_intc",
                                     "\n  v1.pu1.lmb  65536 bytes\n", "\n  v1.mb_pu0_pu1\n"}))
        << m.out;
}

// --- run --variant all -------------------------------------------------------------------
// Golden runs in lnt-sim's process, each simulated variant in a process of its own; the
// outputs are merged. These tests take the variants from `lnt-sim help`, so they cover every
// variant the build registers.

namespace {

nlohmann::json read_json(const std::string& path) {
    return nlohmann::json::parse(read_file(path));
}

std::string printed(const char* format, double v) {
    char b[64];
    std::snprintf(b, sizeof b, format, v);
    return b;
}

// The line of `text` that starts with `start`, or "".
std::string line_starting(const std::string& text, const std::string& start) {
    for (const std::string& l : lines_of(text))
        if (l.rfind(start, 0) == 0) return l;
    return "";
}

// A variant's summary object without what differs between two identical runs.
nlohmann::json timing_of(nlohmann::json v) {
    v.erase("simulation_wall_s");
    v.erase("speedup_vs_v1");
    return v;
}

const std::vector<std::string> stage_names = {"S1", "S2", "S3", "S4", "S5",
                                              "S6", "S7", "S8", "S9", "S10"};

} // namespace

TEST(VariantAll, EachVariantRunsInItsOwnProcessAndTheSummaryMergesThem) {
    temp_dir d;
    const std::vector<std::string> sims = registered_variants();
    ASSERT_FALSE(sims.empty());
    ASSERT_EQ(sims.front(), "v1");
    // lnt.k is read here and in every child, v1.pu0.pipeline (its default) by V1's alone.
    const std::vector<std::string> sets = {"--set", "lnt.k=4", "--set", "v1.pu0.pipeline=5"};
    std::vector<std::string> args = {"run", "--variant", "all", "--frames", "2"};
    args.insert(args.end(), sets.begin(), sets.end());
    args.insert(args.end(), {"--out", d / "all"});
    const result r = lnt_sim(args);
    ASSERT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "") << "stderr is not a terminal: no progress output";
    std::vector<std::string> expected = {"golden", "summary.json", "summary.md"};
    expected.insert(expected.end(), sims.begin(), sims.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(entries(d / "all"), expected) << "no staging left behind";

    // Golden is a golden-only run's; each variant's directory is what its single run writes.
    ASSERT_EQ(lnt_sim({"run", "--frames", "2", "--set", "lnt.k=4", "--out", d / "golden"}).code, 0);
    EXPECT_EQ(read_file(d / "all/golden/frames.jsonl"),
              read_file(d / "golden/golden/frames.jsonl"));
    EXPECT_EQ(entries(d / "all/golden/masks"), entries(d / "golden/golden/masks"));
    const nlohmann::json s = read_json(d / "all/summary.json");
    ASSERT_TRUE(s["variants"].is_object()) << s;
    EXPECT_EQ(s["variants"].size(), sims.size());
    for (const std::string& v : sims) {
        SCOPED_TRACE(v);
        std::vector<std::string> one = {"run", "--variant", v, "--frames", "2", "--set", "lnt.k=4"};
        if (v == "v1") one.insert(one.end(), {"--set", "v1.pu0.pipeline=5"});
        one.insert(one.end(), {"--out", d / ("one-" + v)});
        const result single = lnt_sim(one);
        ASSERT_EQ(single.code, 0) << describe(single);
        const std::string a = d / ("all/" + v), b = d / ("one-" + v + "/" + v);
        EXPECT_EQ(entries(a), entries(b));
        for (const char* f : {"frames.jsonl", "stages.csv", "frames.csv"})
            EXPECT_EQ(read_file(a + "/" + f), read_file(b + "/" + f)) << f;
        EXPECT_EQ(entries(a + "/masks"), entries(b + "/masks"));
        for (const std::string& m : entries(a + "/masks"))
            EXPECT_EQ(read_file(a + "/masks/" + m), read_file(b + "/masks/" + m)) << m;
        const nlohmann::json one_summary = read_json(d / ("one-" + v + "/summary.json"));
        ASSERT_TRUE(one_summary["variants"].is_array()) << "a single run's summary keeps its list";
        EXPECT_EQ(timing_of(s["variants"][v]), timing_of(one_summary["variants"][0]));
        EXPECT_TRUE(mentions_all(r.out, {v + ": everything the units moved and produced is "
                                             "identical to golden on every frame",
                                         d / ("all/" + v) + " (masks/, frames.jsonl"}))
            << r.out;
    }

    // What was run.
    const nlohmann::json& run = s["run"];
    EXPECT_EQ(run["variant"], "all");
    std::vector<std::string> ran = {"golden"};
    ran.insert(ran.end(), sims.begin(), sims.end());
    EXPECT_EQ(run["variants"].get<std::vector<std::string>>(), ran);
    EXPECT_EQ(run["input"], "synthetic:1");
    EXPECT_EQ(run["frames"], 2);
    EXPECT_EQ(run["parameters"], (nlohmann::json{{"lnt.k", "4"}, {"v1.pu0.pipeline", "5"}}));
    EXPECT_TRUE(mentions_all(run["command"].get<std::string>(),
                             {"run --variant all --frames 2 --set lnt.k=4", d / "all"}));
    EXPECT_EQ(s["golden"]["frames"], 2);
    const std::string md = read_file(d / "all/summary.md");
    std::string variant_list = "golden";
    for (const std::string& v : sims) variant_list += ", " + v;
    EXPECT_TRUE(
        mentions_all(md, {"## What was run", "- command: `", "--variant all",
                          "- variants: " + variant_list, "- input: synthetic:1, 2 frames",
                          "`lnt.k = 4`", "`v1.pu0.pipeline = 5`", "## Checks against golden"}))
        << md;

    // Side by side: per variant mean µs and cycles (min–max) in summary.md, mean cycles and µs
    // in the terminal, and a speed-up against V1 for every other variant: V1's mean µs over
    // the variant's, from the summary's own per-variant means.
    const nlohmann::json& v1 = s["variants"]["v1"];
    EXPECT_FALSE(v1.contains("speedup_vs_v1"));
    std::string md_header = "| stage |", table_header = "stage";
    for (const std::string& v : sims)
        md_header += " " + v + " µs | " + v + " cycles |" + (v == "v1" ? "" : " " + v + " vs v1 |");
    EXPECT_NE(md.find(md_header + "\n"), std::string::npos) << md;
    for (const std::string& v : sims)
        EXPECT_TRUE(mentions_all(r.out, {v + " cycles", v + " us: mean (min-max)"})) << r.out;
    for (const std::string& stage : stage_names) {
        SCOPED_TRACE(stage);
        const std::string md_row = line_starting(md, "| " + stage + " |");
        const std::string table_row = line_starting(r.out, stage + " ");
        for (const std::string& v : sims) {
            const nlohmann::json& st = s["variants"][v]["stages"][stage];
            ASSERT_TRUE(st.is_object()) << v;
            EXPECT_TRUE(
                mentions_all(md_row, {printed("%.1f", st["mean_us"].get<double>()) + " (" +
                                          printed("%.1f", st["min_us"].get<double>()) + "–",
                                      printed("%.1f", st["mean_cycles"].get<double>()) + " (" +
                                          std::to_string(st["min_cycles"].get<uint64_t>()) + "–" +
                                          std::to_string(st["max_cycles"].get<uint64_t>()) + ")"}));
            EXPECT_TRUE(mentions_all(table_row, {printed("%.1f", st["mean_cycles"].get<double>()),
                                                 printed("%.1f", st["mean_us"].get<double>())}));
            if (v == "v1") continue;
            const double speedup =
                v1["stages"][stage]["mean_us"].get<double>() / st["mean_us"].get<double>();
            EXPECT_NEAR(s["variants"][v]["speedup_vs_v1"][stage].get<double>(), speedup,
                        1e-9 * speedup);
            EXPECT_TRUE(mentions_all(md_row, {printed("%.2f", speedup) + "×"}));
            EXPECT_TRUE(mentions_all(table_row, {printed("%.2f", speedup) + "×"}));
        }
    }
    EXPECT_TRUE(
        mentions_all(md, {"| processing (S1 start to mask in DDR) |",
                          "| frame latency (written to mask in DDR) |", "| achieved fps |"}));
    EXPECT_TRUE(mentions_all(r.out, {"\nprocessing ", "\nframe latency ", "\nfps "}));

    // compare reads either form: an `all` run against itself, and against V1 alone (the
    // other variants are then in one run only).
    const result same = lnt_sim({"compare", d / "all", d / "all/summary.json"});
    EXPECT_EQ(same.code, 0) << describe(same);
    for (const std::string& v : sims) EXPECT_TRUE(mentions_all(same.out, {"\n" + v + " "}));
    const result against_v1 = lnt_sim({"compare", d / "one-v1", d / "all"});
    EXPECT_EQ(against_v1.code, sims.size() == 1 ? 0 : 1) << describe(against_v1);
}

// The speed-up columns with a second variant, whatever the build registers: V1's summary
// object from a real run and a variant made from it with each stage faster by another factor,
// merged as --variant all merges them.
TEST(VariantAll, SpeedUpIsV1MeanOverTheVariantsMean) {
    temp_dir d;
    ASSERT_EQ(lnt_sim({"run", "--variant", "v1", "--frames", "1", "--out", d.str()}).code, 0);
    const nlohmann::json v1 = read_json(d / "summary.json")["variants"][0];
    nlohmann::json vx = v1;
    vx["variant"] = "vx";
    double factor = 1.5;
    for (auto& [stage, st] : vx["stages"].items())
        for (const char* k : {"mean_us", "min_us", "max_us", "mean_cycles"})
            st[k] = st[k].get<double>() / (factor += 0.25);
    vx["processing_latency"]["mean_us"] = v1["processing_latency"]["mean_us"].get<double>() / 3;
    const nlohmann::json summary = {
        {"variants", lnt::report::merge_variants({v1, vx})},
        {"run", {{"variant", "all"}, {"variants", {"golden", "v1", "vx"}}}}};
    const nlohmann::json& merged_v1 = summary["variants"]["v1"];
    const nlohmann::json& merged_vx = summary["variants"]["vx"];
    EXPECT_FALSE(merged_v1.contains("speedup_vs_v1"));
    const std::string table = lnt::report::summary_table(summary);
    const std::string md = lnt::report::summary_markdown(summary);
    EXPECT_TRUE(mentions_all(table, {"vx vs v1"})) << table;
    EXPECT_TRUE(mentions_all(md, {"| v1 µs | v1 cycles | vx µs | vx cycles | vx vs v1 |"})) << md;
    std::vector<std::string> keys = stage_names;
    keys.push_back("processing_latency");
    for (const std::string& k : keys) {
        SCOPED_TRACE(k);
        const bool stage = k[0] == 'S';
        const nlohmann::json& a = stage ? merged_v1["stages"][k] : merged_v1[k];
        const nlohmann::json& b = stage ? merged_vx["stages"][k] : merged_vx[k];
        const double speedup = a["mean_us"].get<double>() / b["mean_us"].get<double>();
        EXPECT_GT(speedup, 1.4);
        EXPECT_NEAR(merged_vx["speedup_vs_v1"][k].get<double>(), speedup, 1e-9 * speedup);
        const std::string row = stage ? k : "processing";
        EXPECT_TRUE(mentions_all(line_starting(table, row + " "), {printed("%.2f", speedup) + "×"}))
            << table;
        EXPECT_TRUE(
            mentions_all(line_starting(md, "| " + row + " "), {printed("%.2f", speedup) + "×"}))
            << md;
    }
}

TEST(VariantAll, AFailingVariantFailsTheRunNamingItAndLeavesNothing) {
    temp_dir d;
    // v1.* keys are read by V1's process alone: this one is its error, before it simulates.
    const std::vector<std::string> bad = {
        "run", "--variant", "all", "--set", "v1.ba.size_bytes=2048", "--frames", "2"};
    std::vector<std::string> args = bad;
    args.insert(args.end(), {"--out", d / "o"});
    expect_error(lnt_sim(args),
                 {"v1 failed in its process (exit 1)", "v1.ba.size_bytes = 2048", "3840"});
    EXPECT_FALSE(fs::exists(d / "o")) << "a failed run leaves no output directory";

    // A previous output stays whole, one child at a time as with several.
    ASSERT_EQ(lnt_sim({"run", "--frames", "1", "--out", d / "prev"}).code, 0);
    const std::string before = read_file(d / "prev/summary.json");
    args = bad;
    args.insert(args.end(), {"-j", "1", "--out", d / "prev"});
    expect_error(lnt_sim(args), {"v1 failed in its process (exit 1)"});
    EXPECT_EQ(entries(d / "prev"),
              (std::vector<std::string>{"golden", "summary.json", "summary.md"}));
    EXPECT_EQ(read_file(d / "prev/summary.json"), before);

    // Mid-stream: frame 2 has no ROI verdict. Golden here or a variant's process meets it
    // first; either way the error names it, the children are stopped and nothing is left.
    write_file(d / "roi.txt", "1\n1\n");
    expect_error(lnt_sim({"run", "--variant", "all", "--frames", "3", "--roi-valid", d / "roi.txt",
                          "--out", d / "mid"}),
                 {d / "roi.txt", "frame 2"});
    EXPECT_FALSE(fs::exists(d / "mid"));
    expect_usage_error(lnt_sim({"run", "--variant", "all", "-j", "0", "--out", d / "x"}),
                       {"-j '0'"});
    EXPECT_FALSE(fs::exists(d / "x"));
}

// Exit codes merge as the worst variant's outcome: 4 (detected) over 3 (differs) over 0.
TEST(VariantAll, ExitCodeIsTheWorstVariantsOutcome) {
    temp_dir d;
    const std::vector<std::string> sims = registered_variants();
    // A word through V1's mailbox hangs V1; the fault names V1's mailbox, so it is planted in
    // V1 alone and every other variant runs clean.
    const result hung = lnt_sim({"run", "--variant", "all", "--frames", "2", "--inject",
                                 "mailbox:v1.mb_pu0_pu1@0", "--out", d / "hung"});
    EXPECT_EQ(hung.code, 4) << describe(hung);
    EXPECT_TRUE(mentions_all(hung.out, {"v1: detected:", "pu0 waits for"})) << hung.out;
    const nlohmann::json h = read_json(d / "hung/summary.json");
    EXPECT_EQ(h["variants"]["v1"]["outcome"], "detected");
    for (const std::string& v : sims)
        if (v != "v1") {
            EXPECT_TRUE(h["variants"][v]["faults"].empty()) << v;
            EXPECT_EQ(h["variants"][v]["outcome"], "masked") << v;
        }
    // A CDMA fault names no variant: every variant has one and gets it.
    const result sdc = lnt_sim({"run", "--variant", "all", "--frames", "1", "--inject",
                                "cdma-drop@7", "--out", d / "sdc"});
    const nlohmann::json s = read_json(d / "sdc/summary.json");
    int worst = 0;
    for (const auto& [name, v] : s["variants"].items()) {
        EXPECT_EQ(v["faults"].size(), 1u) << name;
        const std::string outcome = v["outcome"];
        worst = std::max(worst, outcome == "detected" ? 4 : outcome == "sdc" ? 3 : 0);
    }
    EXPECT_EQ(s["variants"]["v1"]["outcome"], "sdc");
    EXPECT_EQ(sdc.code, worst) << describe(sdc);
    EXPECT_TRUE(mentions_all(sdc.err, {"lnt-sim: v1 differs from golden at frame 0"})) << sdc.err;
    EXPECT_TRUE(mentions_all(read_file(d / "sdc/summary.md"), {"- v1: sdc: 1 frame differ"}));
}

// params --variant all elaborates each variant in its own process and lists each parameter
// once: every line each variant's own listing has.
TEST(VariantAll, ParamsListsEveryVariantsParametersOnce) {
    const result all = lnt_sim({"params", "--variant", "all", "--set", "v1.pu0.pipeline=3"});
    ASSERT_EQ(all.code, 0) << describe(all);
    const std::vector<std::string> listed = lines_of(all.out);
    std::set<std::string> keys;
    for (const std::string& l : listed)
        EXPECT_TRUE(keys.insert(l.substr(0, l.find(" = "))).second) << "listed twice: " << l;
    std::set<std::string> expected;
    for (const std::string& v : registered_variants()) {
        std::vector<std::string> args = {"params", "--variant", v};
        if (v == "v1") args.insert(args.end(), {"--set", "v1.pu0.pipeline=3"});
        const result one = lnt_sim(args);
        ASSERT_EQ(one.code, 0) << describe(one);
        for (const std::string& l : lines_of(one.out)) expected.insert(l);
    }
    EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), expected);
    EXPECT_TRUE(mentions_all(all.out, {"\nv1.pu0.pipeline = 3  (", "from --set", "\nlnt.k = 3"}));
}

// --- signals -----------------------------------------------------------------------------
// SIGINT and SIGTERM mid-run: exit 128 + the signal, one line, no staging directory left, a
// previous output untouched, every child process killed and reaped.

namespace {

// lnt-sim started as a shell starts a foreground job: a process group of its own (which a
// terminal's Ctrl-C signals whole), SIGINT and SIGTERM at their defaults (a background job of
// a non-interactive shell, ctest's included, may inherit them ignored).
class started_run {
  public:
    explicit started_run(const std::vector<std::string>& args) {
        std::vector<std::string> argv = {LNT_SIM_BINARY};
        argv.insert(argv.end(), args.begin(), args.end());
        std::vector<char*> cargv;
        for (std::string& a : argv) cargv.push_back(a.data());
        cargv.push_back(nullptr);
        const std::string out = io_ / "out", err = io_ / "err";
        pid_ = fork();
        if (pid_ == 0) {
            setpgid(0, 0);
            std::signal(SIGINT, SIG_DFL);
            std::signal(SIGTERM, SIG_DFL);
            sigset_t none;
            sigemptyset(&none);
            sigprocmask(SIG_SETMASK, &none, nullptr);
            if (!std::freopen("/dev/null", "r", stdin) || !std::freopen(out.c_str(), "w", stdout) ||
                !std::freopen(err.c_str(), "w", stderr))
                _exit(126);
            execv(cargv[0], cargv.data());
            _exit(127);
        }
        if (pid_ > 0) setpgid(pid_, pid_); // either side may set it first
    }
    ~started_run() {
        if (pid_ > 0 && !reaped_) {
            kill(-pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    started_run(const started_run&) = delete;
    started_run& operator=(const started_run&) = delete;

    pid_t pid() const { return pid_; }

    // Waits (up to a minute) until `ready` holds; false if it never did or lnt-sim ended first.
    bool wait_until(const std::function<bool()>& ready) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(1);
        while (std::chrono::steady_clock::now() < deadline) {
            if (ready()) return true;
            int status = 0;
            if (waitpid(pid_, &status, WNOHANG) == pid_) {
                reaped_ = true;
                ended_early_ = status;
                return false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return false;
    }

    result finish() {
        int status = ended_early_;
        if (!reaped_) waitpid(pid_, &status, 0);
        reaped_ = true;
        result r;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        r.out = read_file(io_ / "out");
        r.err = read_file(io_ / "err");
        return r;
    }

  private:
    temp_dir io_;
    pid_t pid_ = -1;
    bool reaped_ = false;
    int ended_early_ = 0;
};

// Every `.NAME.partial-PID` staging directory under `dir` (at any depth): their PIDs by path.
std::map<std::string, long> staging_dirs(const std::string& dir) {
    std::map<std::string, long> found;
    std::error_code ec;
    // The run creates and removes directories meanwhile: skip what vanished.
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const auto at = name.find(".partial-");
        if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
        found[it->path().string()] = std::strtol(name.c_str() + at + 9, nullptr, 10);
    }
    return found;
}

// A staging directory of `name` (golden, v1, ...) under `dir` with its first mask written:
// that process is simulating (or running golden) frame 1 or later.
bool first_mask_staged(const std::string& dir, const std::string& name) {
    std::error_code ec;
    for (const auto& [path, pid] : staging_dirs(dir))
        if (fs::path(path).filename().string().rfind("." + name + ".partial-", 0) == 0 &&
            fs::exists(fs::path(path) / "masks/0000.png", ec))
            return true;
    return false;
}

// Every file under `dir` with its contents, for "left as it was".
std::map<std::string, std::string> snapshot(const std::string& dir) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        files[fs::relative(e.path(), dir).string()] =
            e.is_regular_file() ? read_file(e.path().string()) : std::string("(directory)");
    return files;
}

// CPU seconds `pid` has used (utime + stime from /proc/PID/stat).
double cpu_seconds(pid_t pid) {
    const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) return 0;
    std::istringstream in(stat.substr(close + 2)); // state is field 3, utime 14, stime 15
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && in >> field; ++i) {
        if (i == 14) utime = std::stoull(field);
        if (i == 15) stime = std::stoull(field);
    }
    return double(utime + stime) / double(sysconf(_SC_CLK_TCK));
}

// Whether `pid` has a handler for `sig` (its bit in SigCgt of /proc/PID/status).
bool catches(pid_t pid, int sig) {
    for (const std::string& line : lines_of(read_file("/proc/" + std::to_string(pid) + "/status")))
        if (line.rfind("SigCgt:", 0) == 0)
            return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1) & 1) != 0;
    return false;
}

// No process is left in the run's process group: the children lnt-sim started were killed
// and reaped before it exited (an unreaped one would linger there, a zombie).
void expect_no_process_left(pid_t group, const std::vector<long>& children) {
    errno = 0;
    EXPECT_EQ(kill(-group, 0), -1) << "a process of the run is still there";
    EXPECT_EQ(errno, ESRCH);
    for (long c : children) {
        errno = 0;
        EXPECT_EQ(kill(pid_t(c), 0), -1) << "child " << c << " is still there";
        EXPECT_EQ(errno, ESRCH) << c;
    }
}

void expect_interrupted(const result& r, int sig, const std::string& line) {
    EXPECT_EQ(r.code, 128 + sig) << describe(r);
    EXPECT_EQ(r.out, "") << describe(r);
    EXPECT_EQ(r.err, line + "\n") << describe(r);
}

} // namespace

TEST(Signals, RunStopsMidSimulationLeavingNothing) {
    temp_dir d;
    {
        SCOPED_TRACE("SIGINT, a new output directory");
        started_run run({"run", "--variant", "v1", "--frames", "30", "--out", d / "new"});
        ASSERT_TRUE(run.wait_until([&] { return first_mask_staged(d / "new", "v1"); }))
            << describe(run.finish());
        ASSERT_EQ(kill(run.pid(), SIGINT), 0);
        expect_interrupted(run.finish(), SIGINT, "lnt-sim: interrupted (SIGINT); nothing written");
        EXPECT_FALSE(fs::exists(d / "new")) << "the run created it: it removes it";
        expect_no_process_left(run.pid(), {});
    }
    {
        SCOPED_TRACE("SIGTERM, a previous output in the directory");
        ASSERT_EQ(lnt_sim({"run", "--frames", "2", "--out", d / "prev"}).code, 0);
        const auto before = snapshot(d / "prev");
        started_run run(
            {"run", "--variant", "v1", "--frames", "30", "--overlay", "--out", d / "prev"});
        ASSERT_TRUE(run.wait_until([&] { return first_mask_staged(d / "prev", "v1"); }))
            << describe(run.finish());
        ASSERT_EQ(kill(run.pid(), SIGTERM), 0);
        expect_interrupted(run.finish(), SIGTERM,
                           "lnt-sim: interrupted (SIGTERM); nothing written");
        EXPECT_EQ(snapshot(d / "prev"), before) << "no staging left, the previous output whole";
    }
    {
        SCOPED_TRACE("SIGINT while the trace streams to its staged file");
        started_run run(
            {"run", "--variant", "v1", "--frames", "30", "--trace-level", "all", "--out", d / "t"});
        ASSERT_TRUE(run.wait_until([&] { return first_mask_staged(d / "t", "v1"); }))
            << describe(run.finish());
        std::uintmax_t staged_bytes = 0;
        std::error_code ec;
        for (const auto& [path, pid] : staging_dirs(d / "t")) {
            const std::uintmax_t bytes = fs::file_size(path + "/trace.json", ec);
            if (!ec) staged_bytes = std::max(staged_bytes, bytes);
        }
        ASSERT_EQ(kill(run.pid(), SIGINT), 0);
        expect_interrupted(run.finish(), SIGINT, "lnt-sim: interrupted (SIGINT); nothing written");
        EXPECT_FALSE(fs::exists(d / "t"));
        // Frame 0 done, its bus transactions (some 50,000) are on disk, not held.
        EXPECT_GT(staged_bytes, 1000000u);
    }
    {
        SCOPED_TRACE("SIGINT to the process group, golden only");
        started_run run({"run", "--frames", "100000", "--out", d / "golden"});
        ASSERT_TRUE(run.wait_until([&] { return first_mask_staged(d / "golden", "golden"); }))
            << describe(run.finish());
        ASSERT_EQ(kill(-run.pid(), SIGINT), 0);
        expect_interrupted(run.finish(), SIGINT, "lnt-sim: interrupted (SIGINT); nothing written");
        EXPECT_FALSE(fs::exists(d / "golden"));
    }
}

// --variant all: golden here, each variant in a child process. A signal to lnt-sim alone (kill
// PID) or to its whole process group (a terminal's Ctrl-C, which reaches the children too).
TEST(Signals, VariantAllKillsAndReapsItsChildren) {
    const std::vector<std::string> sims = registered_variants();
    for (const bool group : {false, true}) {
        SCOPED_TRACE(group ? "SIGINT to the process group" : "SIGTERM to lnt-sim");
        temp_dir d;
        ASSERT_EQ(lnt_sim({"run", "--frames", "1", "--out", d / "o"}).code, 0);
        const auto before = snapshot(d / "o");
        started_run run({"run", "--variant", "all", "--frames", "30", "-j",
                         std::to_string(sims.size()), "--out", d / "o"});
        // Every child has its staging directory and V1 has written its first frame.
        std::vector<long> children;
        ASSERT_TRUE(run.wait_until([&] {
            if (!first_mask_staged(d / "o", "v1")) return false;
            children.clear();
            for (const auto& [path, pid] : staging_dirs(d / "o"))
                if (pid != run.pid()) children.push_back(pid);
            return children.size() >= sims.size();
        })) << describe(run.finish());
        const int sig = group ? SIGINT : SIGTERM;
        ASSERT_EQ(kill(group ? -run.pid() : run.pid(), sig), 0);
        expect_interrupted(run.finish(), sig,
                           std::string("lnt-sim: interrupted (") + (group ? "SIGINT" : "SIGTERM") +
                               "); nothing written");
        EXPECT_EQ(snapshot(d / "o"), before);
        expect_no_process_left(run.pid(), children);
    }
}

TEST(Signals, BenchStopsWithoutItsLine) {
    started_run run({"bench", "--variant", "v1", "--frames", "30"});
    // bench writes nothing to watch: half a CPU second after it installed its handlers, it is
    // simulating (elaborating V1 takes a fraction of that, the 30 frames a few seconds). The
    // start-up before the handlers takes a varying part of a second (most under ASan).
    ASSERT_TRUE(run.wait_until([&] { return catches(run.pid(), SIGTERM); }))
        << describe(run.finish());
    const double handled_from = cpu_seconds(run.pid());
    ASSERT_TRUE(run.wait_until([&] { return cpu_seconds(run.pid()) > handled_from + 0.5; }))
        << describe(run.finish());
    ASSERT_EQ(kill(run.pid(), SIGTERM), 0);
    expect_interrupted(run.finish(), SIGTERM, "lnt-sim: interrupted (SIGTERM)");
}
