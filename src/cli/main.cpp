// lnt-sim: the command line. Users' scripts rely on this contract (README, "Command line").
#include "config/params.hpp"
#include "lnt/float_ref.hpp"
#include "lnt/golden.hpp"
#include "models/common/trace.hpp"
#include "report/compare.hpp"
#include "report/report.hpp"
#include "streams/streams.hpp"
#include "testbench/reports.hpp"
#include "testbench/testbench.hpp"

#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace {

using namespace lnt;

const char* usage_text = R"(usage:
  lnt-sim run   [--variant golden|VARIANT|all] [--input SRC] [--frames N] [--resize]
                [--overlay] [--trace] [--truth DIR] [--roi-valid FILE] [--inject FAULT]...
                [--config FILE] [--set KEY=VALUE]... --out DIR
  lnt-sim bench [--variant golden|VARIANT] [--input SRC] [--frames N] [--resize]
                [--roi-valid FILE] [--config FILE] [--set KEY=VALUE]...
  lnt-sim compare OLD NEW [--tolerance PERCENT]
  lnt-sim params [--variant golden|VARIANT|all] [--config FILE] [--set KEY=VALUE]...
  lnt-sim map --variant VARIANT [--config FILE] [--set KEY=VALUE]...
  lnt-sim help

VARIANT: a simulated variant (lnt-sim help lists them).
SRC: a directory of images (sorted by name), a video file, an image, or synthetic[:SEED]
(the default: procedural terrain with ground truth, 30 frames unless --frames says).
FAULT: flip:MEMORY:BYTE:BIT@CYCLE, cdma-drop@N, cdma-flip:BIT@N or mailbox:NAME@N
(lnt-sim map names the memories and mailboxes). Exit codes of run: 0 every output identical
to golden, 3 an output differs, 4 a unit detected an error or the run hung.
OLD, NEW: run directories (their summary.json) or summary.json files.
)";

// The usage text and the variants this build has.
std::string usage() {
    std::string s = usage_text;
    s += "Variants:";
    for (const variants::variant_entry& e : variants::registry())
        s += "\n  " + e.name + ": " + e.description;
    return s + "\n";
}

struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct options {
    std::string command;
    std::string variant = "golden";
    std::string input = "synthetic";
    std::string out;
    std::string config_file;
    std::vector<std::string> sets;
    std::vector<std::string> positional;
    streams::stream_options stream;
    bool overlay = false;
    bool trace = false;
    double tolerance = 0;
    std::vector<testbench::fault_spec> faults;
};

const std::vector<std::string>& known_variants() {
    static const std::vector<std::string> v = [] {
        std::vector<std::string> names = {"golden"};
        for (const std::string& s : testbench::simulated_variants()) names.push_back(s);
        return names;
    }();
    return v;
}

options parse(int argc, char** argv) {
    if (argc < 2) throw usage_error("no command given");
    options o;
    o.command = argv[1];
    if (o.command == "help" || o.command == "--help" || o.command == "-h") {
        if (argc > 2) throw usage_error("help takes no arguments");
        return o;
    }
    if (o.command != "run" && o.command != "bench" && o.command != "params" &&
        o.command != "compare" && o.command != "map")
        throw usage_error("unknown command '" + o.command + "'");
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) throw usage_error(std::string(argv[i]) + " needs a value");
        return argv[++i];
    };
    const bool streams = o.command == "run" || o.command == "bench";
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        if (o.command == "compare" && a == "--tolerance") {
            const std::string v = value(i);
            char* end = nullptr;
            o.tolerance = std::strtod(v.c_str(), &end);
            if (*end || end == v.c_str() || !(o.tolerance >= 0))
                throw usage_error("--tolerance '" + v + "': expected a percentage >= 0");
        } else if (o.command == "compare" && a.rfind("--", 0) != 0)
            o.positional.push_back(a);
        else if (o.command != "compare" && a == "--config")
            o.config_file = value(i);
        else if (o.command != "compare" && a == "--set")
            o.sets.push_back(value(i));
        else if (o.command != "compare" && a == "--variant")
            o.variant = value(i);
        else if (streams && a == "--input")
            o.input = value(i);
        else if (streams && a == "--frames") {
            const std::string v = value(i);
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (*end || end == v.c_str() || n < 1 || n > 10000000)
                throw usage_error("--frames '" + v + "': expected a whole number >= 1");
            o.stream.max_frames = int(n);
        } else if (streams && a == "--resize")
            o.stream.resize = true;
        else if (streams && a == "--roi-valid")
            o.stream.roi_valid_file = value(i);
        else if (o.command == "run" && a == "--overlay")
            o.overlay = true;
        else if (o.command == "run" && a == "--trace")
            o.trace = true;
        else if (o.command == "run" && a == "--truth")
            o.stream.truth_dir = value(i);
        else if (o.command == "run" && a == "--out")
            o.out = value(i);
        else if (o.command == "run" && a == "--inject") {
            try {
                o.faults.push_back(testbench::parse_fault(value(i)));
            } catch (const config::error& e) {
                throw usage_error(e.what());
            }
        } else
            throw usage_error("unknown option '" + a + "' for '" + o.command + "'");
    }
    if (o.command == "run" && o.out.empty()) throw usage_error("run needs --out DIR");
    if (o.trace && o.variant == "golden")
        throw usage_error(
            "--trace records a simulated variant's schedule: use --variant v1 or all");
    if (!o.faults.empty() && o.variant == "golden")
        throw usage_error("--inject plants faults in a simulated variant: use --variant");
    if (o.command == "map" && o.variant == "golden")
        throw usage_error("map lists a simulated variant's address map: use --variant");
    if (o.command == "compare" && o.positional.size() != 2)
        throw usage_error("compare needs two runs: OLD NEW");
    const auto& names = known_variants();
    const bool all_ok = o.command == "run" || o.command == "params";
    // "map" and "bench" take one simulated variant; "map" no golden.
    if (o.command != "compare" && !(all_ok && o.variant == "all") &&
        std::find(names.begin(), names.end(), o.variant) == names.end()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        throw usage_error("unknown variant '" + o.variant + "' (implemented: " + list +
                          (all_ok ? ", or all" : "") + ")");
    }
    return o;
}

std::vector<std::string> simulated(const options& o) {
    if (o.variant == "all") return testbench::simulated_variants();
    if (o.variant == "golden") return {};
    return {o.variant};
}

// Parameters from the config file and --set; the algorithm's are read (and checked) here, the
// variant's when its platform is elaborated. Unused keys are checked then, or here for golden.
lnt_params load_params(const options& o, config::registry& reg) {
    if (!o.config_file.empty()) reg.load_file(o.config_file);
    for (const std::string& s : o.sets) reg.set_override(s);
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    if (simulated(o).empty()) reg.check_all_used();
    return p;
}

// The input stream: frames are read or generated when they are needed, never held.
std::unique_ptr<streams::frame_stream> open_input(const options& o, const lnt_params& p) {
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    return streams::open_stream(o.input, so);
}

std::string frame_name(int index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", index);
    return buf;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// "frame N" on stderr when it is a terminal; the stream's length is known only at its end.
class progress_line {
  public:
    explicit progress_line(std::string what)
        : what_(std::move(what)), tty_(isatty(STDERR_FILENO)) {}
    ~progress_line() {
        if (tty_ && shown_) std::fprintf(stderr, "\r\033[K");
    }
    void operator()(int done) {
        if (!tty_) return;
        shown_ = true;
        std::fprintf(stderr, "\r  %s: frame %d", what_.c_str(), done);
    }

  private:
    std::string what_;
    bool tty_, shown_ = false;
};

// One output directory, DIR/golden or DIR/VARIANT, filled as frames complete: masks/,
// overlay/ (--overlay) and frames.jsonl, a line a frame. It is built in a staging directory
// and moved into place by commit(): a run that fails before leaves nothing of it.
class frame_outputs {
  public:
    frame_outputs(const options& o, const std::string& name)
        : dir_(o.out, name), overlay_(o.overlay), jsonl_path_(dir_.path("frames.jsonl")) {
        dir_.make_subdir("masks");
        if (overlay_) dir_.make_subdir("overlay");
        jsonl_.open(jsonl_path_, std::ios::binary);
        if (!jsonl_) throw std::runtime_error(jsonl_path_ + ": cannot write");
    }
    // `image` is the input frame, which the overlay is drawn on.
    void add(int frame, const nlohmann::json& record, const mask_image& mask, int horizon,
             const rgb_image& image) {
        jsonl_ << record.dump() << "\n";
        report::write_mask_png(dir_.path("masks/" + frame_name(frame) + ".png"), mask);
        if (overlay_)
            report::write_rgb_png(dir_.path("overlay/" + frame_name(frame) + ".png"),
                                  report::overlay(image, mask, horizon));
    }
    // A file beside frames.jsonl, in the staging directory.
    std::string path(const std::string& name) const { return dir_.path(name); }
    void commit() {
        jsonl_.close();
        if (!jsonl_) throw std::runtime_error(jsonl_path_ + ": cannot write");
        dir_.commit();
    }

  private:
    report::staged_dir dir_;
    bool overlay_;
    std::string jsonl_path_;
    std::ofstream jsonl_;
};

// A frame's line in the terminal table: the few numbers of its golden result.
struct frame_line {
    int frame = 0;
    int horizon = 0;
    uint32_t hist_depth = 0;
    int kmeans_iters = 0;
    uint64_t navigable = 0, pixels = 0;
    lut_actions lut;
    report::frame_quality quality;
};

// Golden results scored against the float reference (and the ground truth where the stream
// has it), frame by frame; of each frame only its table line is kept.
class quality_log {
  public:
    explicit quality_log(const lnt_params& p) : reference_(p) {}

    // `f` is the frame golden processed as frame `index` of the stream.
    report::frame_quality add(int index, const frame_result& g, const streams::frame& f) {
        const float_result fr = reference_.process(f.image, f.roi_valid);
        report::frame_quality q;
        q.float_diff = mask_difference(g.mask, fr.mask);
        if (f.truth) {
            q.iou = mask_iou(g.mask, *f.truth);
            q.iou_float = mask_iou(fr.mask, *f.truth);
        }
        lines_.push_back({index, g.horizon, g.work.hist_depth, g.work.kmeans_iters, g.navigable,
                          g.mask.px.size(), g.work.lut, q});
        return q;
    }

    void print_table() const {
        std::printf("frame  horizon  depth  iters  navigable  add upd rep dis  float_diff  IoU\n");
        for (const frame_line& l : lines_)
            std::printf("%5d  %7d  %5u  %5d  %8.2f%%  %3d %3d %3d %3d  %9.3f%%  %s\n", l.frame,
                        l.horizon, l.hist_depth, l.kmeans_iters,
                        100.0 * double(l.navigable) / double(l.pixels), l.lut.additions,
                        l.lut.updates, l.lut.replacements, l.lut.discards,
                        100.0 * l.quality.float_diff,
                        l.quality.iou ? std::to_string(*l.quality.iou).substr(0, 6).c_str() : "-");
    }

    void print_summary() const {
        double diff = 0, iou = 0, iou_float = 0;
        int with_truth = 0;
        for (const frame_line& l : lines_) {
            diff += l.quality.float_diff;
            if (l.quality.iou)
                iou += *l.quality.iou, iou_float += *l.quality.iou_float, ++with_truth;
        }
        std::printf("  quality: integer and float masks differ on %.3f%% of pixels (mean)\n",
                    100.0 * diff / double(std::max<std::size_t>(lines_.size(), 1)));
        if (with_truth)
            std::printf("  IoU vs ground truth (%d frames): integer %.4f, float %.4f\n", with_truth,
                        iou / with_truth, iou_float / with_truth);
    }

  private:
    float_model reference_;
    std::vector<frame_line> lines_;
};

// A variant's frames.jsonl record: what the variant's own units produced.
nlohmann::json variant_record(const testbench::variant_frame& v) {
    const variants::frame_timing& t = v.timing;
    uint64_t navigable = 0;
    for (uint8_t b : v.mask.px) navigable += b != 0;
    return {{"frame", v.frame},
            {"source", v.source},
            {"roi_valid", t.roi_valid},
            {"horizon", v.horizon},
            {"roi_mean", {t.roi_mean[0], t.roi_mean[1], t.roi_mean[2]}},
            {"roi_var", {t.roi_var[0], t.roi_var[1], t.roi_var[2]}},
            {"hist_depth", t.hist_depth},
            {"kmeans_iters", t.kmeans_iters},
            {"navigable", navigable},
            {"lut_actions", report::lut_actions_json(t.lut)},
            {"lut", report::lut_json(v.lut)},
            {"mask_hash", report::mask_hash(v.mask)},
            {"latency_cycles", t.mask_cycle - t.written_cycle}};
}

// The stream is read once. With a variant, golden runs inside the variant's pass: the
// testbench's golden results, on exactly the frames the variant processed (the camera may drop
// some), are what DIR/golden and the table show, so golden/ and the variant's outputs are the
// two sides of the same comparison and golden is not computed twice. Each frame's outputs are
// written when it completes; only its table line and the variant's stage records stay.
int run(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const std::unique_ptr<streams::frame_stream> stream = open_input(o, p);
    const std::vector<std::string> sims = simulated(o);
    if (sims.size() > 1)
        throw std::runtime_error("one SystemC variant per run for now (" +
                                 std::to_string(sims.size()) + " requested)");
    quality_log quality(p);
    double golden_s = 0; // the golden model and the float reference
    uint64_t frames_in = 0;
    std::optional<frame_outputs> golden_out;
    if (o.variant == "golden" || o.variant == "all") golden_out.emplace(o, "golden");
    // Golden's result `g` for frame `index` of the stream, the input `f`.
    auto add_golden = [&](int index, const frame_result& g, const streams::frame& f) {
        const auto start = std::chrono::steady_clock::now();
        const report::frame_quality q = quality.add(index, g, f);
        golden_s += seconds_since(start);
        if (!golden_out) return;
        nlohmann::json record = report::frame_record(g, f.source, q);
        record["frame"] = index; // golden counts the frames it saw: the stream's index names it
        golden_out->add(index, record, g.mask, g.horizon, f.image);
    };

    std::vector<testbench::variant_run> runs;
    std::optional<frame_outputs> variant_out;
    if (sims.empty()) {
        progress_line progress("golden");
        golden_model model(p);
        for (streams::frame f; stream->next(f);) {
            ++frames_in;
            const auto start = std::chrono::steady_clock::now();
            const frame_result g = model.process(f.image, f.roi_valid);
            golden_s += seconds_since(start);
            add_golden(f.index, g, f);
            progress(int(frames_in));
        }
    } else {
        const std::string& v = sims.front();
        variant_out.emplace(o, v);
        // Frames between the stream and their completion, for the float reference, the ground
        // truth and the overlay: at most the camera's ring and the frame being captured. Frames
        // the camera dropped go when a later frame completes.
        std::map<int, streams::frame> held;
        // An input or output error inside the simulation is the run's own error: it must stop
        // the run as itself, not be classified as a fault the units detected.
        std::exception_ptr failure;
        auto guarded = [&failure](const auto& body) {
            try {
                return body();
            } catch (...) {
                failure = std::current_exception();
                throw;
            }
        };
        progress_line progress(v);
        testbench::run_options ro;
        ro.trace = o.trace;
        ro.progress = std::ref(progress);
        ro.faults = o.faults;
        ro.keep_frames = false;
        ro.on_frame = [&](const testbench::variant_frame& vf, const frame_result& g) {
            guarded([&] {
                held.erase(held.begin(), held.lower_bound(vf.frame));
                const auto it = held.find(vf.frame);
                if (it == held.end())
                    throw std::logic_error("frame " + std::to_string(vf.frame) +
                                           " completed but was never read from the stream");
                add_golden(vf.frame, g, it->second);
                variant_out->add(vf.frame, variant_record(vf), vf.mask, vf.horizon,
                                 it->second.image);
                held.erase(it);
            });
        };
        const auto next = [&](streams::frame& f) {
            return guarded([&] {
                if (!stream->next(f)) return false;
                held.emplace(f.index, f); // a copy: the testbench takes `f`
                return true;
            });
        };
        testbench::variant_run r;
        try {
            r = testbench::run_variant(v, reg, p, next, ro);
        } catch (...) {
            if (failure) std::rethrow_exception(failure);
            throw;
        }
        if (failure) std::rethrow_exception(failure);
        frames_in = r.frames_in;
        golden_s += r.golden_s;
        report::write_text_atomic(variant_out->path("stages.csv"), testbench::stages_csv(r));
        report::write_text_atomic(variant_out->path("frames.csv"), testbench::frames_csv(r));
        report::write_text_atomic(variant_out->path("components.csv"),
                                  testbench::components_csv(r));
        if (o.trace) {
            std::ofstream trace(variant_out->path("trace.json"), std::ios::binary);
            models::trace::global().write_chrome_json(trace);
            if (!trace.flush())
                throw std::runtime_error(variant_out->path("trace.json") + ": cannot write");
        }
        runs.push_back(std::move(r));
    }
    if (golden_out) golden_out->commit();
    if (variant_out) variant_out->commit();

    quality.print_table();
    std::string dropped;
    for (const auto& r : runs)
        if (!r.dropped.empty())
            dropped = ", " + std::to_string(r.dropped.size()) + " dropped by the camera";
    std::printf("lnt-sim run: %s, %llu frame%s of %s%s; golden model %.2f s\n", o.variant.c_str(),
                static_cast<unsigned long long>(frames_in), frames_in == 1 ? "" : "s",
                stream->description().c_str(), dropped.c_str(), golden_s);
    quality.print_summary();
    // The summary always describes this run (a golden-only run has no timed variant), so an
    // older variant's summary never outlives the run that replaced the output.
    nlohmann::json summary = testbench::summary_json(runs);
    nlohmann::json params = nlohmann::json::object();
    for (const config::param_info& i : reg.declared()) // what the user set, not what V1 derives
        if (i.origin == "--set" ||
            (!o.config_file.empty() && i.origin.rfind(o.config_file + ":", 0) == 0))
            params[i.key] = i.value_text;
    summary["run"] = {{"input", stream->description()},
                      {"frames", frames_in},
                      {"variant", o.variant},
                      {"parameters", params}};
    report::write_text_atomic(o.out + "/summary.json", summary.dump(1) + "\n");
    report::write_text_atomic(o.out + "/summary.md", testbench::summary_markdown(summary));
    if (!runs.empty()) std::printf("\n%s", testbench::summary_table(summary).c_str());
    if (o.variant == "golden" || o.variant == "all")
        std::printf("  output: %s/golden (masks/, frames.jsonl%s)\n", o.out.c_str(),
                    o.overlay ? ", overlay/" : "");
    std::printf("  output: %s/summary.md, summary.json\n", o.out.c_str());
    for (const auto& r : runs)
        std::printf(
            "  output: %s/%s (masks/, frames.jsonl, stages.csv, frames.csv, components.csv%s%s)\n",
            o.out.c_str(), r.variant.c_str(), o.overlay ? ", overlay/" : "",
            o.trace ? ", trace.json" : "");
    int code = 0;
    for (const auto& r : runs) {
        for (const testbench::fault_record& f : r.faults)
            std::printf("  fault %s: %s\n", f.spec.c_str(),
                        f.fired ? (f.what + " at cycle " + std::to_string(f.cycle)).c_str()
                                : "never fired (its trigger did not come)");
        if (r.outcome == "detected") {
            std::printf("  %s: detected: %s\n", r.variant.c_str(), r.detection.c_str());
            code = 4;
            continue;
        }
        if (r.mismatches.empty()) {
            std::printf("  %s: %severything the units moved and produced is identical to golden "
                        "on every frame\n",
                        r.variant.c_str(), r.faults.empty() ? "" : "masked: ");
            continue;
        }
        std::printf("  %s: %s: %zu frame%s differ from golden, first at %s\n", r.variant.c_str(),
                    r.faults.empty() ? "differs" : "sdc", r.mismatches.size(),
                    r.mismatches.size() == 1 ? "" : "s", r.mismatches.front().c_str());
        for (const std::string& m : r.mismatches)
            std::fprintf(stderr, "lnt-sim: %s differs from golden at %s\n", r.variant.c_str(),
                         m.c_str());
        code = std::max(code, 3);
    }
    return code;
}

// Peak resident memory of this process, in MB.
double peak_rss_mb() {
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

// Frames are read or generated when the model needs them (memory stays flat over any stream);
// the whole run and the model alone are timed apart.
int bench(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const auto total_start = std::chrono::steady_clock::now();
    const std::unique_ptr<streams::frame_stream> stream = open_input(o, p);
    double input_s = 0;
    auto next = [&](streams::frame& f) {
        const auto t = std::chrono::steady_clock::now();
        const bool more = stream->next(f);
        input_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        return more;
    };
    uint64_t frames = 0, dropped = 0;
    double model_s = 0, check_s = 0;
    uint64_t navigable = 0; // printed, so the work cannot be optimised away
    if (o.variant == "golden") {
        golden_model model(p);
        for (streams::frame f; next(f); ++frames) {
            const auto t = std::chrono::steady_clock::now();
            navigable += model.process(f.image, f.roi_valid).navigable;
            model_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        }
    } else {
        testbench::run_options ro;
        ro.keep_frames = false;
        ro.on_frame = [&](const testbench::variant_frame& v, const frame_result&) {
            for (uint8_t b : v.mask.px) navigable += b != 0;
        };
        const testbench::variant_run r = testbench::run_variant(o.variant, reg, p, next, ro);
        if (!r.mismatches.empty())
            throw std::runtime_error(o.variant + " differs from golden at " + r.mismatches.front());
        frames = r.frames_in - r.dropped.size();
        dropped = r.dropped.size();
        check_s = r.check_s;
        model_s = r.wall_s - r.check_s;
    }
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - total_start).count();
    std::printf(
        "{\"variant\":\"%s\",\"frames\":%llu,\"dropped\":%llu,"
        "\"total_s\":%.6f,\"total_fps\":%.2f,\"model_s\":%.6f,\"model_fps\":%.2f,"
        "\"input_s\":%.6f,\"check_s\":%.6f,\"peak_rss_mb\":%.1f,\"navigable_total\":%llu}\n",
        o.variant.c_str(), static_cast<unsigned long long>(frames),
        static_cast<unsigned long long>(dropped), total_s,
        total_s > 0 ? double(frames) / total_s : 0.0, model_s,
        model_s > 0 ? double(frames) / model_s : 0.0, input_s, check_s, peak_rss_mb(),
        static_cast<unsigned long long>(navigable));
    return 0;
}

int params(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    for (const std::string& v : simulated(o)) testbench::declare_parameters(v, reg, p);
    std::fputs(reg.describe().c_str(), stdout);
    return 0;
}

// The variant's address map (region, base, size, crossbar slave) and the memories and
// mailboxes faults can name.
int map(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    std::vector<std::string> targets;
    const variants::address_map m = testbench::declare_parameters(o.variant, reg, p, &targets);
    std::printf("address map of %s (region, base, size, crossbar slave port):\n",
                o.variant.c_str());
    for (const variants::region& r : m.regions())
        std::printf("  %-18s 0x%08llx  %10llu  s%u\n", r.name.c_str(),
                    static_cast<unsigned long long>(r.base),
                    static_cast<unsigned long long>(r.size), r.slave);
    std::printf("memories and mailboxes (flip:MEMORY:..., mailbox:NAME@N):\n");
    for (const std::string& t : targets) std::printf("  %s\n", t.c_str());
    return 0;
}

int compare(const options& o) {
    const report::comparison c = report::compare_summaries(
        report::read_summary(o.positional[0]), report::read_summary(o.positional[1]), o.tolerance);
    std::fputs(c.notes.c_str(), stdout);
    std::fputs(c.table.c_str(), stdout);
    std::printf("%d stage%s beyond the %.3f%% tolerance, %d present in one run only\n", c.beyond,
                c.beyond == 1 ? "" : "s", o.tolerance, c.missing);
    return c.beyond || c.missing ? 1 : 0;
}

} // namespace

// libsystemc's own main() calls sc_main; lnt-sim has its own main (below) so that it controls
// the environment before SystemC starts, and this definition only satisfies the link.
int sc_main(int, char**) {
    return 0;
}

int main(int argc, char** argv) {
    setenv("SC_COPYRIGHT_MESSAGE", "DISABLE", 1); // keep stdout to results (bench: one JSON line)
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); // our errors say it
    try {
        const options o = parse(argc, argv);
        if (o.command == "run") return run(o);
        if (o.command == "bench") return bench(o);
        if (o.command == "params") return params(o);
        if (o.command == "compare") return compare(o);
        if (o.command == "map") return map(o);
        std::fputs(usage().c_str(), stdout);
        return 0;
    } catch (const usage_error& e) {
        std::fprintf(stderr, "lnt-sim: %s\n%s", e.what(), usage().c_str());
        return 2;
    } catch (const std::exception& e) {
        std::string msg = e.what();
        std::replace(msg.begin(), msg.end(), '\n', ' '); // SystemC reports span lines
        std::fprintf(stderr, "lnt-sim: error: %s\n", msg.c_str());
        return 1;
    }
}
