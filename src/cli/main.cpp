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
#include <sstream>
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

std::vector<streams::frame> load_frames(const options& o, const lnt_params& p, std::string& desc) {
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    auto stream = streams::open_stream(o.input, so);
    desc = stream->description();
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    return frames;
}

std::string frame_name(int index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", index);
    return buf;
}

class progress_line {
  public:
    progress_line(std::string what, std::size_t total)
        : what_(std::move(what)), total_(total), tty_(isatty(STDERR_FILENO)) {}
    ~progress_line() {
        if (tty_ && shown_) std::fprintf(stderr, "\r\033[K");
    }
    void operator()(int done) {
        if (!tty_) return;
        shown_ = true;
        std::fprintf(stderr, "\r  %s: frame %d/%zu", what_.c_str(), done, total_);
    }

  private:
    std::string what_;
    std::size_t total_;
    bool tty_, shown_ = false;
};

// Golden results with the float reference's quality figures, per frame.
struct golden_run {
    std::vector<frame_result> results;
    std::vector<report::frame_quality> quality;
    double wall_s = 0;
};

golden_run run_golden(const lnt_params& p, const std::vector<streams::frame>& frames) {
    golden_run g;
    golden_model model(p);
    float_model reference(p);
    progress_line progress("golden", frames.size());
    const auto start = std::chrono::steady_clock::now();
    for (const streams::frame& f : frames) {
        g.results.push_back(model.process(f.image, f.roi_valid));
        const float_result fr = reference.process(f.image, f.roi_valid);
        report::frame_quality q;
        q.float_diff = mask_difference(g.results.back().mask, fr.mask);
        if (f.truth) {
            q.iou = mask_iou(g.results.back().mask, *f.truth);
            q.iou_float = mask_iou(fr.mask, *f.truth);
        }
        g.quality.push_back(q);
        progress(int(g.results.size()));
    }
    g.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return g;
}

void write_golden(const options& o, const std::vector<streams::frame>& frames,
                  const golden_run& g) {
    report::staged_dir out(o.out, "golden");
    out.make_subdir("masks");
    if (o.overlay) out.make_subdir("overlay");
    std::ostringstream jsonl;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const frame_result& r = g.results[i];
        jsonl << report::frame_record(r, frames[i].source, g.quality[i]).dump() << "\n";
        report::write_mask_png(out.path("masks/" + frame_name(r.frame) + ".png"), r.mask);
        if (o.overlay)
            report::write_rgb_png(out.path("overlay/" + frame_name(r.frame) + ".png"),
                                  report::overlay(frames[i].image, r.mask, r.horizon));
    }
    report::write_text_atomic(out.path("frames.jsonl"), jsonl.str());
    out.commit();
}

// A variant's frames.jsonl record: what the variant's own units produced.
nlohmann::json variant_record(const testbench::variant_frame& v, const variants::frame_timing& t) {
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

void write_variant(const options& o, const std::vector<streams::frame>& frames,
                   const testbench::variant_run& run) {
    report::staged_dir out(o.out, run.variant);
    out.make_subdir("masks");
    if (o.overlay) out.make_subdir("overlay");
    std::ostringstream jsonl;
    for (const testbench::variant_frame& v : run.frames) {
        jsonl << variant_record(v, run.timing.at(v.frame)).dump() << "\n";
        report::write_mask_png(out.path("masks/" + frame_name(v.frame) + ".png"), v.mask);
        if (o.overlay)
            report::write_rgb_png(
                out.path("overlay/" + frame_name(v.frame) + ".png"),
                report::overlay(frames[std::size_t(v.frame)].image, v.mask, v.horizon));
    }
    report::write_text_atomic(out.path("frames.jsonl"), jsonl.str());
    report::write_text_atomic(out.path("stages.csv"), testbench::stages_csv(run));
    report::write_text_atomic(out.path("frames.csv"), testbench::frames_csv(run));
    report::write_text_atomic(out.path("components.csv"), testbench::components_csv(run));
    if (o.trace) {
        std::ostringstream trace;
        models::trace::global().write_chrome_json(trace);
        report::write_text_atomic(out.path("trace.json"), trace.str());
    }
    out.commit();
}

int run(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    std::string desc;
    const std::vector<streams::frame> frames = load_frames(o, p, desc);
    const std::vector<std::string> sims = simulated(o);
    if (sims.size() > 1)
        throw std::runtime_error("one SystemC variant per run for now (" +
                                 std::to_string(sims.size()) + " requested)");
    std::vector<testbench::variant_run> runs;
    for (const std::string& v : sims) {
        progress_line progress(v, frames.size());
        std::size_t next = 0;
        testbench::run_options ro;
        ro.trace = o.trace;
        ro.progress = std::ref(progress);
        ro.faults = o.faults;
        runs.push_back(testbench::run_variant(
            v, reg, p,
            [&](streams::frame& f) {
                if (next == frames.size()) return false;
                f = frames[next++];
                return true;
            },
            ro));
    }
    const golden_run g = run_golden(p, frames);
    if (o.variant == "golden" || o.variant == "all") write_golden(o, frames, g);
    for (const auto& r : runs) write_variant(o, frames, r);

    double diff = 0, iou = 0, iou_float = 0;
    int with_truth = 0;
    std::printf("frame  horizon  depth  iters  navigable  add upd rep dis  float_diff  IoU\n");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const frame_result& r = g.results[i];
        const report::frame_quality& q = g.quality[i];
        diff += q.float_diff;
        if (q.iou) iou += *q.iou, iou_float += *q.iou_float, ++with_truth;
        std::printf("%5d  %7d  %5u  %5d  %8.2f%%  %3d %3d %3d %3d  %9.3f%%  %s\n", r.frame,
                    r.horizon, r.work.hist_depth, r.work.kmeans_iters,
                    100.0 * double(r.navigable) / double(r.mask.px.size()), r.work.lut.additions,
                    r.work.lut.updates, r.work.lut.replacements, r.work.lut.discards,
                    100.0 * q.float_diff,
                    q.iou ? std::to_string(*q.iou).substr(0, 6).c_str() : "-");
    }
    std::printf("lnt-sim run: %s, %zu frame%s of %s; golden model %.2f s\n", o.variant.c_str(),
                frames.size(), frames.size() == 1 ? "" : "s", desc.c_str(), g.wall_s);
    std::printf("  quality: integer and float masks differ on %.3f%% of pixels (mean)\n",
                100.0 * diff / double(std::max<std::size_t>(frames.size(), 1)));
    if (with_truth)
        std::printf("  IoU vs ground truth (%d frames): integer %.4f, float %.4f\n", with_truth,
                    iou / with_truth, iou_float / with_truth);
    // The summary always describes this run (a golden-only run has no timed variant), so an
    // older variant's summary never outlives the run that replaced the output.
    nlohmann::json summary = testbench::summary_json(runs);
    nlohmann::json params = nlohmann::json::object();
    for (const config::param_info& i : reg.declared()) // what the user set, not what V1 derives
        if (i.origin == "--set" ||
            (!o.config_file.empty() && i.origin.rfind(o.config_file + ":", 0) == 0))
            params[i.key] = i.value_text;
    summary["run"] = {
        {"input", desc}, {"frames", frames.size()}, {"variant", o.variant}, {"parameters", params}};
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
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    const auto total_start = std::chrono::steady_clock::now();
    auto stream = streams::open_stream(o.input, so);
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
        model_s = r.wall_s - r.check_s - input_s; // the provider runs inside the simulation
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
    const variants::address_map m = testbench::declare_parameters(o.variant, reg, p);
    std::printf("address map of %s (region, base, size, crossbar slave port):\n",
                o.variant.c_str());
    for (const variants::region& r : m.regions())
        std::printf("  %-18s 0x%08llx  %10llu  s%u\n", r.name.c_str(),
                    static_cast<unsigned long long>(r.base),
                    static_cast<unsigned long long>(r.size), r.slave);
    std::printf("memories and mailboxes (flip:MEMORY:..., mailbox:NAME@N):\n");
    for (const std::string& t : testbench::fault_targets()) std::printf("  %s\n", t.c_str());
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
