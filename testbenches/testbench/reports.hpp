// Reports of a variant run, computed from what the units logged: stages.csv (one row per unit
// and, where a stage ran on several units, one `all` row spanning them), frames.csv,
// components.csv, and each variant's object in summary.json (its text, summary.md and the
// terminal table, is report/summary's).
#pragma once

#include "report/summary.hpp"
#include "testbench/testbench.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace lnt::testbench {

// A run's stages.csv and frames.csv rows and its summary statistics, built frame by frame from
// the logs run_variant hands over (run_options::on_log), in frame order: each frame's rows go
// to their streams at once, and the summary keeps running statistics, so what this holds does
// not grow with the stream but for each frame's mask cycle (8 bytes a frame: the steady state
// is the median interval between masks).
class frame_reports {
  public:
    // Writes each file's header; a null stream is a file not wanted.
    frame_reports(std::ostream* stages_csv, std::ostream* frames_csv);
    void add(const variant_run& run, const frame_log& log);
    // The run's object in summary.json: per stage (its `all` span, or its only unit's)
    // mean/min/max cycles and µs; frame latency; processing time; achieved and steady-state
    // fps; deadline misses; dropped frames; the outcome against golden (the first difference
    // and how many frames differ) and the faults. The frames' statistics are this object's,
    // the rest `run`'s.
    nlohmann::json summary(const variant_run& run) const;

  private:
    struct stats {
        uint64_t min = UINT64_MAX, max = 0;
        double sum = 0;
        int n = 0;
        void add(uint64_t v);
        nlohmann::json to_json(double clock_mhz) const;
    };
    std::ostream* stages_csv_;
    std::ostream* frames_csv_;
    std::map<int, stats> per_stage_; // by stage number
    stats latency_, processing_;
    stats depth_; // hist_depth of the frames whose ROI was valid
    std::size_t timed_frames_ = 0; // frames whose mask reached DDR
    int missed_ = 0;
    uint64_t first_written_ = UINT64_MAX, last_mask_ = 0;
    std::vector<uint64_t> mask_cycles_;
};

// A single-variant run's stages.csv and frames.csv in its (staging) directory, written as its
// frames are handed over, and its summary statistics.
class report_files {
  public:
    report_files(const std::string& stages_path, const std::string& frames_path);
    void add(const variant_run& run, const frame_log& log); // "PATH: cannot write" on failure
    void close();                                           // the same
    nlohmann::json summary(const variant_run& run) const { return reports_.summary(run); }

  private:
    void check() const;
    std::string stages_path_, frames_path_;
    std::ofstream stages_, frames_;
    frame_reports reports_;
};

// The same reports of a run that kept its logs (run_options::keep_logs).
// Unit rows plus `all` rows, ordered by frame, stage number, unit (`all` last).
std::vector<variants::stage_record> stage_rows(const variant_run& run);
std::string stages_csv(const variant_run& run);
std::string frames_csv(const variant_run& run);
// A summary.json `variants` list, an object per run (frame_reports::summary).
nlohmann::json summary_json(const std::vector<variant_run>& runs);

std::string components_csv(const variant_run& run);

// The side-by-side terminal table and summary.md, whichever form the summary has
// (report/summary.hpp; lnt_report, which whoever calls these links).
inline std::string summary_table(const nlohmann::json& summary) {
    return report::summary_table(summary);
}
inline std::string summary_markdown(const nlohmann::json& summary) {
    return report::summary_markdown(summary);
}

} // namespace lnt::testbench
