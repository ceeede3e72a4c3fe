// The image-stream testbench, shared by every variant: it feeds a stream's frames through the
// platform's camera model at the frame rate, reads each mask back from DDR (debug transport,
// no timing) and the LUT and horizon from the units' memories, checks all three against the
// golden model, and collects the per-stage cycles the units logged.
#pragma once

#include "config/params.hpp"
#include "lnt/golden.hpp"
#include "models/common/component.hpp"
#include "streams/streams.hpp"
#include "variants/common/stage_log.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace lnt::testbench {

struct variant_frame {
    int frame = 0;
    std::string source;
    mask_image mask;
    std::vector<learned_model> lut;
    int horizon = 0;
};

struct variant_run {
    std::string variant;
    double clock_mhz = 100;
    double frame_period_us = 0;
    std::vector<variant_frame> frames;
    std::vector<variants::stage_record> stages; // per unit; "all" rows are added by reports
    std::map<int, variants::frame_timing> timing;
    std::vector<models::stat_row> components;
    uint64_t end_cycle = 0;
    double wall_s = 0;
    // Frames whose mask, LUT or horizon differ from golden, with what differed.
    std::vector<std::string> mismatches;
};

// Elaborates `variant` without running it, so that its parameters are declared in `reg`
// (`lnt-sim params`) and checked.
void declare_parameters(const std::string& variant, config::registry& reg, const lnt_params& p);

// The SystemC variants this build has.
const std::vector<std::string>& simulated_variants();

// Elaborates `variant` (parameters from `reg`, checked before anything runs), runs `frames`
// through it and compares each frame with `golden` (the golden model's results for the same
// frames). SystemC elaborates once per process: call this at most once.
variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames,
                        const std::vector<frame_result>& golden, bool trace);

// The same, with the golden results produced on demand: `golden` is called once the platform
// is elaborated and every parameter checked, so a configuration error costs no golden run.
// `progress` (optional) is called with the number of frames done.
using golden_provider = std::function<const std::vector<frame_result>&()>;
variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames, const golden_provider& golden,
                        bool trace, const std::function<void(int)>& progress);

} // namespace lnt::testbench
