// The image-stream testbench, shared by every variant: it feeds a stream's frames through the
// platform's camera model at the frame rate, reads each mask back from DDR (debug transport,
// no timing) and the LUT and horizon from the units' memories, checks all three against the
// golden model, and collects the per-stage cycles the units logged.
#pragma once

#include "config/params.hpp"
#include "lnt/golden.hpp"
#include "models/common/component.hpp"
#include "streams/streams.hpp"
#include "testbench/faults.hpp"
#include "variants/common/stage_log.hpp"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lnt::testbench {

struct variant_frame {
    int frame = 0;
    std::string source;
    mask_image mask;
    std::vector<learned_model> lut;
    int horizon = 0;
    variants::frame_timing timing; // what the units logged for it, complete when it is done
};

// What the units logged for one frame number, handed over once no unit logs more for it.
struct frame_log {
    int frame = 0;
    bool dropped = false;                         // the camera dropped it (policy drop)
    std::optional<variants::frame_timing> timing; // its mask reached DDR
    std::vector<variants::stage_record> stages;   // per unit, in the order they were logged
};

struct variant_run {
    std::string variant;
    double clock_mhz = 100;
    double frame_period_us = 0;
    std::vector<variant_frame> frames;
    // Every frame's logs (unless keep_logs is off): stage records per unit ("all" rows are
    // added by reports) and the timing of the frames whose mask reached DDR.
    std::vector<variants::stage_record> stages;
    std::map<int, variants::frame_timing> timing;
    std::vector<models::stat_row> components;
    uint64_t end_cycle = 0;
    double wall_s = 0;        // the simulation, checks included, the caller's callbacks not
    double check_s = 0;       // the checks against golden (golden model, reading back, comparing)
    double golden_s = 0;      // the golden model alone, within check_s
    std::vector<int> dropped; // stream indices the camera dropped (policy drop)
    uint64_t frames_in = 0;   // frames the stream supplied
    // Frames where something the units moved or produced differs from golden: the first
    // difference, naming frame, stage, memory and address.
    std::vector<std::string> mismatches;
    // Mask pixels that differ from golden's, summed over the processed frames (a silent data
    // corruption's visible damage; 0 when only intermediate results differ).
    uint64_t wrong_mask_pixels = 0;
    // masked: every output identical to golden; sdc: an output differs and no unit noticed
    // (mismatches.front() names the first); detected: a unit raised an error or the run hung
    // (`detection` says which and why).
    std::string outcome;
    std::string detection;
    std::vector<fault_record> faults;
};

// Elaborates `variant` without running it, so that its parameters are declared in `reg`
// (`lnt-sim params`) and checked; returns its address map and, in `targets`, the memories and
// mailboxes faults can name with the memories' sizes (`lnt-sim map`).
variants::address_map declare_parameters(const std::string& variant, config::registry& reg,
                                         const lnt_params& p,
                                         std::vector<fault_target>* targets = nullptr);

// The SystemC variants this build has (the variant registry's names).
const std::vector<std::string>& simulated_variants();

// Yields the stream's next frame; false at its end. Called when the camera needs the frame.
using frame_provider = std::function<bool(streams::frame&)>;

// What the testbench holds of the stream's frames between them: the units' log (stage records
// and per-frame timing not handed over yet), the input frames between the camera and their
// check, and what the run keeps (variant_run's frames, stages and timing).
struct held_state {
    std::size_t log_records = 0, log_frames = 0, frames_in_flight = 0;
    std::size_t kept_frames = 0, kept_records = 0, kept_timing = 0;
};

// A trace is recorded while models::trace::global() is open (the caller opens it).
struct run_options {
    std::function<void(int)> progress; // frames done so far
    // Each frame the variant processed, with the golden model's result for the same frame
    // (golden processes exactly the frames the variant processed, in order).
    std::function<void(const variant_frame&, const frame_result&)> on_frame;
    bool keep_frames = true; // keep every frame's mask and LUT in variant_run::frames
    // Each frame number's log, in frame order: a completed frame's once the next one completes
    // (a unit may still log for it until then), dropped frames with it, and at the end
    // whatever is left (frames that never completed). The run passed has its variant, clock
    // and frame period.
    std::function<void(const variant_run&, const frame_log&)> on_log;
    bool keep_logs = true; // keep every frame's log in variant_run::stages and ::timing
    // A frame the camera dropped (policy `drop`), as soon as the testbench learns it (when the
    // camera asks for the next frame): the caller can let go of it then.
    std::function<void(int)> on_dropped;
    // Called as each frame completes with what the testbench still holds of the frames (the
    // check that it does not grow with the stream when nothing is kept).
    std::function<void(const held_state&)> on_held;
    // Faults to plant: a run with faults classifies its outcome instead of failing when a unit
    // detects an error or the run hangs.
    std::vector<fault_spec> faults;
};

// Elaborates `variant` (parameters from `reg`, checked before anything runs), feeds the frames
// `next` yields through its camera, checks what each processed frame moved and produced
// against the golden model, and collects the per-stage cycles the units logged. Memory does
// not grow with the stream (unless keep_frames or keep_logs). SystemC elaborates once per
// process: call this at most once.
variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const frame_provider& next, const run_options& options);
// The same over frames held in memory.
variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames);

} // namespace lnt::testbench
