// lnt-sim: the command line. Users' scripts rely on this contract (README, "Command line").
#include "config/params.hpp"
#include "lnt/float_ref.hpp"
#include "lnt/golden.hpp"
#include "report/report.hpp"
#include "streams/streams.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using namespace lnt;

const char* usage_text = R"(usage:
  lnt-sim run   [--variant golden] [--input SRC] [--frames N] [--resize] [--overlay]
                [--truth DIR] [--roi-valid FILE] [--config FILE] [--set KEY=VALUE]... --out DIR
  lnt-sim bench [--variant golden] [--input SRC] [--frames N] [--resize]
                [--roi-valid FILE] [--config FILE] [--set KEY=VALUE]...
  lnt-sim params [--config FILE] [--set KEY=VALUE]...   list every parameter
  lnt-sim help

SRC: a directory of images (sorted by name), a video file, an image, or synthetic[:SEED]
(the default: procedural terrain with ground truth, 30 frames unless --frames says).
)";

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
    streams::stream_options stream;
    bool overlay = false;
};

options parse(int argc, char** argv) {
    if (argc < 2) throw usage_error("no command given");
    options o;
    o.command = argv[1];
    if (o.command == "help" || o.command == "--help" || o.command == "-h") return o;
    if (o.command != "run" && o.command != "bench" && o.command != "params")
        throw usage_error("unknown command '" + o.command + "'");
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) throw usage_error(std::string(argv[i]) + " needs a value");
        return argv[++i];
    };
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const bool takes_stream = o.command != "params";
        if (a == "--config")
            o.config_file = value(i);
        else if (a == "--set")
            o.sets.push_back(value(i));
        else if (takes_stream && a == "--variant")
            o.variant = value(i);
        else if (takes_stream && a == "--input")
            o.input = value(i);
        else if (takes_stream && a == "--frames") {
            const std::string v = value(i);
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (*end || end == v.c_str() || n < 1 || n > 10000000)
                throw usage_error("--frames '" + v + "': expected a whole number >= 1");
            o.stream.max_frames = int(n);
        } else if (takes_stream && a == "--resize")
            o.stream.resize = true;
        else if (takes_stream && a == "--roi-valid")
            o.stream.roi_valid_file = value(i);
        else if (o.command == "run" && a == "--overlay")
            o.overlay = true;
        else if (o.command == "run" && a == "--truth")
            o.stream.truth_dir = value(i);
        else if (o.command == "run" && a == "--out")
            o.out = value(i);
        else
            throw usage_error("unknown option '" + a + "' for '" + o.command + "'");
    }
    if (o.command == "run" && o.out.empty()) throw usage_error("run needs --out DIR");
    if (o.command != "params" && o.variant != "golden")
        throw usage_error("unknown variant '" + o.variant + "' (implemented: golden)");
    return o;
}

lnt_params load_params(const options& o, config::registry& reg) {
    if (!o.config_file.empty()) reg.load_file(o.config_file);
    for (const std::string& s : o.sets) reg.set_override(s);
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    reg.check_all_used();
    return p;
}

std::string frame_name(int index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", index);
    return buf;
}

int run(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    auto stream = streams::open_stream(o.input, so);

    report::staged_dir out(o.out, o.variant);
    out.make_subdir("masks");
    if (o.overlay) out.make_subdir("overlay");
    golden_model model(p);
    float_model reference(p);
    const bool tty = isatty(STDERR_FILENO);
    std::ostringstream jsonl, table;
    table << "frame  horizon  depth  iters  navigable  add upd rep dis  float_diff  IoU\n";
    double diff_sum = 0, iou_sum = 0, iou_float_sum = 0;
    int frames = 0, with_truth = 0;
    const auto start = std::chrono::steady_clock::now();
    streams::frame f;
    while (stream->next(f)) {
        const frame_result r = model.process(f.image, f.roi_valid);
        const float_result fr = reference.process(f.image, f.roi_valid);
        report::frame_quality q;
        q.float_diff = mask_difference(r.mask, fr.mask);
        if (f.truth) {
            q.iou = mask_iou(r.mask, *f.truth);
            q.iou_float = mask_iou(fr.mask, *f.truth);
            iou_sum += *q.iou;
            iou_float_sum += *q.iou_float;
            ++with_truth;
        }
        diff_sum += q.float_diff;
        char row[160];
        std::snprintf(
            row, sizeof row, "%5d  %7d  %5u  %5d  %8.2f%%  %3d %3d %3d %3d  %9.3f%%  %s\n", r.frame,
            r.horizon, r.work.hist_depth, r.work.kmeans_iters,
            100.0 * double(r.navigable) / double(r.mask.px.size()), r.work.lut.additions,
            r.work.lut.updates, r.work.lut.replacements, r.work.lut.discards, 100.0 * q.float_diff,
            q.iou ? std::to_string(*q.iou).substr(0, 6).c_str() : "-");
        table << row;
        jsonl << report::frame_record(r, f.source, q).dump() << "\n";
        report::write_mask_png(out.path("masks/" + frame_name(r.frame) + ".png"), r.mask);
        if (o.overlay)
            report::write_rgb_png(out.path("overlay/" + frame_name(r.frame) + ".png"),
                                  report::overlay(f.image, r.mask, r.horizon));
        ++frames;
        if (tty) std::fprintf(stderr, "\r  %s: frame %d", o.variant.c_str(), frames);
    }
    if (tty) std::fprintf(stderr, "\r\033[K");
    report::write_text_atomic(out.path("frames.jsonl"), jsonl.str());
    out.commit();
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::fputs(table.str().c_str(), stdout);
    std::printf("lnt-sim run: %s, %d frame%s of %s in %.2f s\n", o.variant.c_str(), frames,
                frames == 1 ? "" : "s", stream->description().c_str(), secs);
    std::printf("  quality: integer and float masks differ on %.3f%% of pixels (mean)\n",
                100.0 * diff_sum / std::max(frames, 1));
    if (with_truth)
        std::printf("  IoU vs ground truth (%d frames): integer %.4f, float %.4f\n", with_truth,
                    iou_sum / with_truth, iou_float_sum / with_truth);
    std::printf("  output: %s (masks/, frames.jsonl%s)\n", out.final_path().c_str(),
                o.overlay ? ", overlay/" : "");
    return 0;
}

int bench(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    auto stream = streams::open_stream(o.input, so);
    // Frames are decoded (or rendered) first, so the time is the model's alone.
    std::vector<streams::frame> frames;
    for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    golden_model model(p);
    uint64_t checksum = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const streams::frame& f : frames)
        checksum += model.process(f.image, f.roi_valid).navigable;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("{\"variant\":\"%s\",\"frames\":%zu,\"wall_s\":%.6f,\"fps\":%.2f,"
                "\"navigable_total\":%llu}\n",
                o.variant.c_str(), frames.size(), secs, secs > 0 ? frames.size() / secs : 0.0,
                static_cast<unsigned long long>(checksum));
    return 0;
}

int params(const options& o) {
    config::registry reg;
    load_params(o, reg);
    std::fputs(reg.describe().c_str(), stdout);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const options o = parse(argc, argv);
        if (o.command == "run") return run(o);
        if (o.command == "bench") return bench(o);
        if (o.command == "params") return params(o);
        std::fputs(usage_text, stdout);
        return 0;
    } catch (const usage_error& e) {
        std::fprintf(stderr, "lnt-sim: %s\n%s", e.what(), usage_text);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lnt-sim: error: %s\n", e.what());
        return 1;
    }
}
