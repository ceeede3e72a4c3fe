#include "testbench/reports.hpp"

#include "testbench/faults.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

namespace lnt::testbench {
namespace {

int stage_number(const std::string& s) {
    return std::stoi(s.substr(1));
}

struct stats {
    uint64_t min = UINT64_MAX, max = 0;
    double sum = 0;
    int n = 0;
    void add(uint64_t v) {
        min = std::min(min, v);
        max = std::max(max, v);
        sum += double(v);
        ++n;
    }
    nlohmann::json to_json(double clock_mhz) const {
        const double mean = n ? sum / n : 0;
        return {{"mean_cycles", mean},
                {"min_cycles", n ? min : 0},
                {"max_cycles", max},
                {"mean_us", mean / clock_mhz},
                {"min_us", (n ? double(min) : 0) / clock_mhz},
                {"max_us", double(max) / clock_mhz},
                {"frames", n}};
    }
};

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// When each frame's processing began: its S1's start (the frame may have waited in the ring).
std::map<int, uint64_t> processing_starts(const variant_run& run) {
    std::map<int, uint64_t> start;
    for (const auto& r : run.stages)
        if (r.stage == "S1")
            start[r.frame] =
                start.count(r.frame) ? std::min(start[r.frame], r.start_cycle) : r.start_cycle;
    return start;
}

} // namespace

std::vector<variants::stage_record> stage_rows(const variant_run& run) {
    std::vector<variants::stage_record> rows = run.stages;
    std::map<std::pair<int, int>, std::vector<const variants::stage_record*>> by_stage;
    for (const auto& r : run.stages) by_stage[{r.frame, stage_number(r.stage)}].push_back(&r);
    for (const auto& [key, recs] : by_stage) {
        if (recs.size() < 2) continue;
        variants::stage_record all{key.first, recs[0]->stage, "all", UINT64_MAX, 0};
        for (const auto* r : recs) {
            all.start_cycle = std::min(all.start_cycle, r->start_cycle);
            all.end_cycle = std::max(all.end_cycle, r->end_cycle);
        }
        rows.push_back(all);
    }
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
        const int sa = stage_number(a.stage), sb = stage_number(b.stage);
        if (a.frame != b.frame) return a.frame < b.frame;
        if (sa != sb) return sa < sb;
        if ((a.unit == "all") != (b.unit == "all")) return b.unit == "all";
        return a.unit < b.unit;
    });
    return rows;
}

std::string stages_csv(const variant_run& run) {
    std::ostringstream os;
    os << "frame,stage,unit,start_cycle,end_cycle,cycles\n";
    for (const auto& r : stage_rows(run))
        os << r.frame << ',' << r.stage << ',' << r.unit << ',' << r.start_cycle << ','
           << r.end_cycle << ',' << r.end_cycle - r.start_cycle << '\n';
    return os.str();
}

std::string frames_csv(const variant_run& run) {
    const std::string header =
        "frame,written_cycle,start_cycle,mask_cycle,latency_cycles,latency_us,processing_cycles,"
        "processing_us,deadline_met,hist_depth,kmeans_iters,horizon,roi_valid,lut_update,lut_"
        "addition,lut_replacement,lut_discard,status";
    std::ostringstream os;
    os << header << '\n';
    const double period_cycles = run.frame_period_us * run.clock_mhz;
    const std::map<int, uint64_t> starts = processing_starts(run);
    std::map<int, std::string> rows; // by frame: processed frames and the camera's drops
    // A dropped frame has its index and status, the columns between empty.
    const std::string separators(std::size_t(std::count(header.begin(), header.end(), ',')), ',');
    for (int n : run.dropped) rows[n] = std::to_string(n) + separators + "dropped\n";
    for (const auto& [n, t] : run.timing) {
        std::ostringstream row;
        const uint64_t latency = t.mask_cycle - t.written_cycle;
        const uint64_t start = starts.count(n) ? starts.at(n) : t.written_cycle;
        row << n << ',' << t.written_cycle << ',' << start << ',' << t.mask_cycle << ',' << latency
            << ',' << fmt("%.3f", double(latency) / run.clock_mhz) << ',' << t.mask_cycle - start
            << ',' << fmt("%.3f", double(t.mask_cycle - start) / run.clock_mhz) << ','
            << (double(latency) <= period_cycles ? "true" : "false") << ',' << t.hist_depth << ','
            << t.kmeans_iters << ',' << t.horizon << ',' << (t.roi_valid ? "true" : "false") << ','
            << t.lut.updates << ',' << t.lut.additions << ',' << t.lut.replacements << ','
            << t.lut.discards << ",processed\n";
        rows[n] = row.str();
    }
    for (const auto& [n, text] : rows) os << text;
    return os.str();
}

std::string components_csv(const variant_run& run) {
    std::ostringstream os;
    os << "component,stat,value\n";
    for (const auto& r : run.components)
        os << r.component << ',' << r.stat << ',' << r.value << '\n';
    return os.str();
}

nlohmann::json summary_json(const std::vector<variant_run>& runs) {
    nlohmann::json out = {{"variants", nlohmann::json::array()}};
    for (const variant_run& run : runs) {
        std::map<int, stats> per_stage;
        std::map<std::pair<int, int>, uint64_t> span; // (frame, stage) -> cycles of its span
        for (const auto& r : stage_rows(run)) {
            const std::pair<int, int> key{r.frame, stage_number(r.stage)};
            // The `all` row comes last for a stage and replaces its unit rows.
            if (r.unit == "all" || !span.count(key)) span[key] = r.end_cycle - r.start_cycle;
        }
        for (const auto& [key, cycles] : span) per_stage[key.second].add(cycles);
        stats latency, processing;
        const std::map<int, uint64_t> starts = processing_starts(run);
        int missed = 0;
        const double period_cycles = run.frame_period_us * run.clock_mhz;
        uint64_t first_written = UINT64_MAX, last_mask = 0;
        for (const auto& [n, t] : run.timing) {
            const uint64_t l = t.mask_cycle - t.written_cycle;
            latency.add(l);
            processing.add(t.mask_cycle - (starts.count(n) ? starts.at(n) : t.written_cycle));
            missed += double(l) > period_cycles;
            first_written = std::min(first_written, t.written_cycle);
            last_mask = std::max(last_mask, t.mask_cycle);
        }
        // Steady state: one frame every median mask-to-mask interval.
        std::vector<uint64_t> masks, gaps;
        for (const auto& [n, t] : run.timing) masks.push_back(t.mask_cycle);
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
            {"frames", run.timing.size()},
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
            {"frame_latency", latency.to_json(run.clock_mhz)},
            {"processing_latency", processing.to_json(run.clock_mhz)},
            {"deadline_misses", missed},
            {"end_cycle", run.end_cycle},
            {"simulation_wall_s", run.wall_s}};
        for (const auto& [s, st] : per_stage)
            v["stages"]["S" + std::to_string(s)] = st.to_json(run.clock_mhz);
        // The histogram depth S2 reached, over the frames whose ROI was valid: what a sweep
        // over synthetic:SEED:depth=N plots its stages against.
        stats depth;
        for (const auto& [n, t] : run.timing)
            if (t.roi_valid) depth.add(t.hist_depth);
        v["hist_depth"] = {{"mean", depth.n ? depth.sum / depth.n : 0.0},
                           {"min", depth.n ? depth.min : 0},
                           {"max", depth.max},
                           {"frames", depth.n}};
        const double span_s =
            double(last_mask - std::min(first_written, last_mask)) / (run.clock_mhz * 1e6);
        v["achieved_fps"] = span_s > 0 ? double(run.timing.size()) / span_s : 0.0;
        out["variants"].push_back(v);
    }
    return out;
}

} // namespace lnt::testbench
