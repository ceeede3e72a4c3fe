// What a variant's units report while they run: per frame and stage, which unit ran it from
// which cycle to which, and the per-frame data that drive timing. The reports (stages.csv,
// frames.csv, summary) are computed from this log, never from expected values.
#pragma once

#include "lnt/types.hpp"

#include <cstdint>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace lnt::variants {

struct stage_record {
    int frame = 0;
    std::string stage; // "S1" .. "S10"
    std::string unit;  // "pu0", "pu1", ...
    uint64_t start_cycle = 0;
    uint64_t end_cycle = 0;
};

struct frame_timing {
    uint64_t written_cycle = 0; // the camera's frame-ready
    uint64_t mask_cycle = 0;    // the mask is in DDR
    uint32_t hist_depth = 0;
    int kmeans_iters = 0;
    int horizon = 0;
    bool roi_valid = true;
    rgb3 roi_mean{}, roi_var{}; // as the unit computed them (S2, S3)
    lut_actions lut;
    // The data's work on this frame, from the golden model the testbench runs on the same frames
    // (the variant's results are checked identical to it, and its kernels' trip counts are the
    // same data's): S2's key comparisons, S10's scored pixels and model tests.
    uint64_t hist_probes = 0, pixels_scored = 0, model_tests = 0;
};

class stage_log {
  public:
    void add(int frame, const std::string& stage, const std::string& unit, uint64_t start,
             uint64_t end) {
        records_.push_back({frame, stage, unit, start, end});
    }
    frame_timing& frame(int n) { return frames_[n]; }
    // PU0 reports that frame `n`'s mask is in DDR, at its local cycle `cycle`.
    void frame_done(int n, uint64_t cycle) {
        if (on_frame_done) on_frame_done(n, cycle);
    }
    std::function<void(int frame, uint64_t cycle)> on_frame_done;
    // `*slot` says what `unit` is sleeping on (null: running), so a run that stops blocked can
    // say; the slot outlives the simulation run.
    void watch(const std::string& unit, const std::string* const* slot) { waits_[unit] = slot; }
    std::string describe_waits() const {
        std::string s;
        for (const auto& [unit, slot] : waits_)
            if (*slot) s += (s.empty() ? "" : "; ") + unit + " waits for " + **slot;
        return s.empty() ? "no unit is waiting" : s;
    }
    const std::vector<stage_record>& records() const { return records_; }
    const std::map<int, frame_timing>& frames() const { return frames_; }
    // Hand over, and forget, what the log holds of frames up to `n` (records in the order they
    // were logged): taken as frames complete, the log holds only the frames in flight.
    std::vector<stage_record> take_records_through(int n) {
        std::vector<stage_record> taken, kept;
        for (stage_record& r : records_) (r.frame <= n ? taken : kept).push_back(std::move(r));
        records_ = std::move(kept);
        return taken;
    }
    std::map<int, frame_timing> take_frames_through(int n) {
        std::map<int, frame_timing> taken;
        const auto end = frames_.upper_bound(n);
        taken.insert(std::make_move_iterator(frames_.begin()), std::make_move_iterator(end));
        frames_.erase(frames_.begin(), end);
        return taken;
    }

  private:
    std::vector<stage_record> records_;
    std::map<int, frame_timing> frames_;
    std::map<std::string, const std::string* const*> waits_;
};

} // namespace lnt::variants
