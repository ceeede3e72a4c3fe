#include "testbench/reports.hpp"

#include "testbench/faults.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace lnt::testbench {
namespace {

int stage_number(const std::string& s) {
    return std::stoi(s.substr(1));
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

const char* const frames_header =
    "frame,written_cycle,start_cycle,mask_cycle,latency_cycles,latency_us,processing_cycles,"
    "processing_us,deadline_met,hist_depth,kmeans_iters,horizon,roi_valid,lut_update,lut_"
    "addition,lut_replacement,lut_discard,hist_probes,pixels_scored,model_tests,status";

// One frame's unit rows plus, where a stage ran on several units, its `all` row from the first
// start to the last end; ordered by stage number, unit, `all` last (two records of one stage
// on one unit, which only a corrupted frame number makes, stay in the order they were logged).
std::vector<variants::stage_record> frame_rows(const std::vector<variants::stage_record>& logged) {
    std::vector<variants::stage_record> rows = logged;
    std::map<int, std::vector<const variants::stage_record*>> by_stage;
    for (const auto& r : logged) by_stage[stage_number(r.stage)].push_back(&r);
    for (const auto& [stage, recs] : by_stage) {
        if (recs.size() < 2) continue;
        variants::stage_record all{recs[0]->frame, recs[0]->stage, "all", UINT64_MAX, 0};
        for (const auto* r : recs) {
            all.start_cycle = std::min(all.start_cycle, r->start_cycle);
            all.end_cycle = std::max(all.end_cycle, r->end_cycle);
        }
        rows.push_back(all);
    }
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
        const int sa = stage_number(a.stage), sb = stage_number(b.stage);
        if (sa != sb) return sa < sb;
        if ((a.unit == "all") != (b.unit == "all")) return b.unit == "all";
        return a.unit < b.unit;
    });
    return rows;
}

// A run's kept logs as run_variant handed them over: one a frame number, in frame order.
std::map<int, frame_log> logs_of(const variant_run& run) {
    std::map<int, frame_log> logs;
    for (int n : run.dropped) logs[n].dropped = true;
    for (const auto& [n, t] : run.timing) logs[n].timing = t;
    for (const auto& r : run.stages) logs[r.frame].stages.push_back(r);
    for (auto& [n, log] : logs) log.frame = n;
    return logs;
}

frame_reports replayed(const variant_run& run, std::ostream* stages, std::ostream* frames) {
    frame_reports reports(stages, frames);
    for (const auto& [n, log] : logs_of(run)) reports.add(run, log);
    return reports;
}

} // namespace

void frame_reports::stats::add(uint64_t v) {
    min = std::min(min, v);
    max = std::max(max, v);
    sum += double(v);
    ++n;
}

nlohmann::json frame_reports::stats::to_json(double clock_mhz) const {
    const double mean = n ? sum / n : 0;
    return {{"mean_cycles", mean},
            {"min_cycles", n ? min : 0},
            {"max_cycles", max},
            {"mean_us", mean / clock_mhz},
            {"min_us", (n ? double(min) : 0) / clock_mhz},
            {"max_us", double(max) / clock_mhz},
            {"frames", n}};
}

frame_reports::frame_reports(std::ostream* stages_csv, std::ostream* frames_csv)
    : stages_csv_(stages_csv), frames_csv_(frames_csv) {
    if (stages_csv_) *stages_csv_ << "frame,stage,unit,start_cycle,end_cycle,cycles\n";
    if (frames_csv_) *frames_csv_ << frames_header << '\n';
}

void frame_reports::add(const variant_run& run, const frame_log& log) {
    // A stage's span: its `all` row (last among the stage's rows) or its only unit's.
    std::map<int, uint64_t> span;
    for (const auto& r : frame_rows(log.stages)) {
        if (stages_csv_)
            *stages_csv_ << r.frame << ',' << r.stage << ',' << r.unit << ',' << r.start_cycle
                         << ',' << r.end_cycle << ',' << r.end_cycle - r.start_cycle << '\n';
        const int stage = stage_number(r.stage);
        if (r.unit == "all" || !span.count(stage)) span[stage] = r.end_cycle - r.start_cycle;
    }
    for (const auto& [stage, cycles] : span) per_stage_[stage].add(cycles);

    if (!log.timing) {
        // A dropped frame has its index and status, the columns between empty.
        static const std::string separators(
            std::size_t(std::count(frames_header, frames_header + std::strlen(frames_header), ',')),
            ',');
        if (log.dropped && frames_csv_) *frames_csv_ << log.frame << separators << "dropped\n";
        return;
    }
    const variants::frame_timing& t = *log.timing;
    // Its processing began at its S1's start (the frame may have waited in the ring).
    uint64_t start = UINT64_MAX;
    for (const auto& r : log.stages)
        if (r.stage == "S1") start = std::min(start, r.start_cycle);
    if (start == UINT64_MAX) start = t.written_cycle;
    const uint64_t latency = t.mask_cycle - t.written_cycle;
    const double period_cycles = run.frame_period_us * run.clock_mhz;
    latency_.add(latency);
    processing_.add(t.mask_cycle - start);
    missed_ += double(latency) > period_cycles;
    first_written_ = std::min(first_written_, t.written_cycle);
    last_mask_ = std::max(last_mask_, t.mask_cycle);
    mask_cycles_.push_back(t.mask_cycle);
    ++timed_frames_;
    if (t.roi_valid) depth_.add(t.hist_depth);
    if (frames_csv_)
        *frames_csv_ << log.frame << ',' << t.written_cycle << ',' << start << ',' << t.mask_cycle
                     << ',' << latency << ',' << fmt("%.3f", double(latency) / run.clock_mhz) << ','
                     << t.mask_cycle - start << ','
                     << fmt("%.3f", double(t.mask_cycle - start) / run.clock_mhz) << ','
                     << (double(latency) <= period_cycles ? "true" : "false") << ',' << t.hist_depth
                     << ',' << t.kmeans_iters << ',' << t.horizon << ','
                     << (t.roi_valid ? "true" : "false") << ',' << t.lut.updates << ','
                     << t.lut.additions << ',' << t.lut.replacements << ',' << t.lut.discards << ','
                     << t.hist_probes << ',' << t.pixels_scored << ',' << t.model_tests
                     << ",processed\n";
}

nlohmann::json frame_reports::summary(const variant_run& run) const {
    // Steady state: one frame every median mask-to-mask interval.
    std::vector<uint64_t> masks = mask_cycles_, gaps;
    std::sort(masks.begin(), masks.end());
    for (std::size_t i = 1; i < masks.size(); ++i) gaps.push_back(masks[i] - masks[i - 1]);
    std::sort(gaps.begin(), gaps.end());
    const double median_gap = gaps.empty() ? 0.0 : double(gaps[gaps.size() / 2]);
    nlohmann::json faults = nlohmann::json::array();
    for (const fault_record& f : run.faults)
        faults.push_back(
            {{"spec", f.spec}, {"fired", f.fired}, {"what", f.what}, {"cycle", f.cycle}});
    nlohmann::json v = {
        {"variant", run.variant},
        {"clock_mhz", run.clock_mhz},
        {"frames", timed_frames_},
        {"dropped_frames", run.dropped},
        {"outcome", run.outcome},
        {"first_difference", run.mismatches.empty() ? "" : run.mismatches[0]},
        {"mismatched_frames", run.mismatches.size()},
        {"wrong_mask_pixels", run.wrong_mask_pixels},
        {"detection", run.detection},
        {"faults", faults},
        {"steady_state_fps", median_gap > 0 ? run.clock_mhz * 1e6 / median_gap : 0.0},
        {"frame_period_us", run.frame_period_us},
        {"stages", nlohmann::json::object()},
        {"frame_latency", latency_.to_json(run.clock_mhz)},
        {"processing_latency", processing_.to_json(run.clock_mhz)},
        {"deadline_misses", missed_},
        {"end_cycle", run.end_cycle},
        {"simulation_wall_s", run.wall_s}};
    for (const auto& [s, st] : per_stage_)
        v["stages"]["S" + std::to_string(s)] = st.to_json(run.clock_mhz);
    // The histogram depth S2 reached, over the frames whose ROI was valid: what a sweep over
    // synthetic:SEED:depth=N plots its stages against.
    v["hist_depth"] = {{"mean", depth_.n ? depth_.sum / depth_.n : 0.0},
                       {"min", depth_.n ? depth_.min : uint64_t{0}},
                       {"max", depth_.max},
                       {"frames", depth_.n}};
    const double span_s =
        double(last_mask_ - std::min(first_written_, last_mask_)) / (run.clock_mhz * 1e6);
    v["achieved_fps"] = span_s > 0 ? double(timed_frames_) / span_s : 0.0;
    return v;
}

report_files::report_files(const std::string& stages_path, const std::string& frames_path)
    : stages_path_(stages_path), frames_path_(frames_path), stages_(stages_path, std::ios::binary),
      frames_(frames_path, std::ios::binary), reports_(&stages_, &frames_) {
    check();
}

void report_files::add(const variant_run& run, const frame_log& log) {
    reports_.add(run, log);
    check();
}

void report_files::close() {
    stages_.close();
    frames_.close();
    check();
}

void report_files::check() const {
    if (!stages_) throw std::runtime_error(stages_path_ + ": cannot write");
    if (!frames_) throw std::runtime_error(frames_path_ + ": cannot write");
}

std::vector<variants::stage_record> stage_rows(const variant_run& run) {
    std::vector<variants::stage_record> rows;
    for (const auto& [n, log] : logs_of(run))
        for (variants::stage_record& r : frame_rows(log.stages)) rows.push_back(std::move(r));
    return rows;
}

std::string stages_csv(const variant_run& run) {
    std::ostringstream os;
    replayed(run, &os, nullptr);
    return os.str();
}

std::string frames_csv(const variant_run& run) {
    std::ostringstream os;
    replayed(run, nullptr, &os);
    return os.str();
}

nlohmann::json summary_json(const std::vector<variant_run>& runs) {
    nlohmann::json out = {{"variants", nlohmann::json::array()}};
    for (const variant_run& run : runs)
        out["variants"].push_back(replayed(run, nullptr, nullptr).summary(run));
    return out;
}

std::string components_csv(const variant_run& run) {
    std::ostringstream os;
    os << "component,stat,value\n";
    for (const auto& r : run.components)
        os << r.component << ',' << r.stat << ',' << r.value << '\n';
    return os.str();
}

} // namespace lnt::testbench
