#include "testbench/testbench.hpp"

#include "models/common/initiator.hpp"
#include "variants/common/variant.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

namespace lnt::testbench {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string hex(uint64_t v) {
    char b[24];
    std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(v));
    return b;
}

// The first element where `got` differs from `want`, named by stage, memory and address.
template <class T, class U>
std::string first_difference(const char* stage, const char* what,
                             const variants::observed<std::vector<T>>& got,
                             const std::vector<U>& want) {
    const std::size_t n = std::min(got.value.size(), want.size());
    for (std::size_t i = 0; i < n; ++i)
        if (int64_t(got.value[i]) != int64_t(want[i]))
            return std::string(stage) + ": " + what + " element " + std::to_string(i) + " at " +
                   got.memory + " " + hex(got.address + i * got.element_bytes) + " is " +
                   std::to_string(int64_t(got.value[i])) + ", golden " +
                   std::to_string(int64_t(want[i]));
    if (got.value.size() != want.size())
        return std::string(stage) + ": " + what + " has " + std::to_string(got.value.size()) +
               " elements at " + got.memory + " " + hex(got.address) + ", golden " +
               std::to_string(want.size());
    return {};
}

std::string lut_difference(const char* stage, const char* what,
                           const variants::observed<std::vector<learned_model>>& got,
                           const std::vector<learned_model>& want) {
    for (std::size_t s = 0; s < std::min(got.value.size(), want.size()); ++s)
        if (!(got.value[s] == want[s]))
            return std::string(stage) + ": " + what + " slot " + std::to_string(s) + " at " +
                   got.memory + " " + hex(got.address + s * got.element_bytes) +
                   " differs from golden";
    return {};
}

// Mask pixels of the variant's mask that are not golden's (a pixel either mask lacks counts).
std::size_t wrong_mask_pixels(const std::vector<uint8_t>& mask,
                              const std::vector<uint8_t>& golden) {
    const std::size_t n = std::min(mask.size(), golden.size());
    std::size_t wrong = std::max(mask.size(), golden.size()) - n;
    for (std::size_t i = 0; i < n; ++i) wrong += mask[i] != golden[i];
    return wrong;
}

// What moved through the memories against golden, in pipeline order; empty when identical.
std::string check_frame(const frame_result& g, const variants::frame_observation& o,
                        uint32_t depth) {
    std::string d = first_difference("S1", "decimated frame", o.decimated, g.decimated.px);
    if (d.empty() && g.roi_valid && depth != g.hist.depth)
        d = "S2: histogram depth " + std::to_string(depth) + ", golden " +
            std::to_string(g.hist.depth) + " (" + o.hist_keys.memory + ")";
    if (d.empty() && g.roi_valid)
        d = first_difference("S2", "histogram key", o.hist_keys, g.hist.keys);
    if (d.empty() && g.roi_valid)
        d = first_difference("S2", "histogram count", o.hist_counts, g.hist.counts);
    if (d.empty() && g.roi_valid)
        d = first_difference(
            "S3", "ROI mean/variance", o.roi_stats,
            std::vector<int32_t>{g.mu[0], g.mu[1], g.mu[2], g.var[0], g.var[1], g.var[2]});
    if (d.empty())
        d = first_difference("S3", "mu'/sigma'^2", o.shifted_stats,
                             std::vector<int32_t>{g.mu_shifted[0], g.mu_shifted[1], g.mu_shifted[2],
                                                  g.var_shifted[0], g.var_shifted[1],
                                                  g.var_shifted[2]});
    if (d.empty()) d = lut_difference("S8", "LUT", o.lut, g.lut);
    for (std::size_t i = 0; d.empty() && i < o.lut_received.size(); ++i)
        d = lut_difference("S8", ("LUT received by scoring unit " + std::to_string(i)).c_str(),
                           o.lut_received[i], g.lut);
    if (d.empty() && !g.row_sums.empty())
        d = first_difference("S9", "row sum", o.row_sums, g.row_sums);
    if (d.empty() && o.horizon_at_pu0.value != g.horizon)
        d = "S9: horizon as PU0 received it at " + o.horizon_at_pu0.memory + " " +
            hex(o.horizon_at_pu0.address) + " is " + std::to_string(o.horizon_at_pu0.value) +
            ", golden " + std::to_string(g.horizon);
    if (d.empty()) {
        d = first_difference("S10", "mask byte", o.mask, g.mask.px);
        if (!d.empty())
            d += " (" + std::to_string(wrong_mask_pixels(o.mask.value, g.mask.px)) +
                 " pixels differ)";
    }
    return d;
}

// Elaborates `name` through the registry (one per process: SystemC elaborates once).
std::unique_ptr<variants::variant> elaborate(const std::string& name, config::registry& reg,
                                             const lnt_params& p) {
    const variants::variant_entry* e = variants::find_variant(name);
    if (!e) throw config::error("unknown variant '" + name + "'");
    models::apply_global_quantum(reg);
    std::unique_ptr<variants::variant> v = e->build(reg, p);
    reg.check_all_used(); // before anything runs: a typo in a variant's key is an error here
    return v;
}

} // namespace

variants::address_map declare_parameters(const std::string& variant, config::registry& reg,
                                         const lnt_params& p, std::vector<fault_target>* targets) {
    const std::unique_ptr<variants::variant> v = elaborate(variant, reg, p);
    if (targets) *targets = fault_targets();
    return v->distribution().map();
}

const std::vector<std::string>& simulated_variants() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const variants::variant_entry& e : variants::registry()) n.push_back(e.name);
        return n;
    }();
    return names;
}

variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const frame_provider& next, const run_options& options) {
    // A SystemC warning means the model is in doubt: stop rather than report numbers.
    sc_core::sc_report_handler::set_actions(sc_core::SC_WARNING,
                                            sc_core::SC_DISPLAY | sc_core::SC_THROW);
    std::unique_ptr<variants::variant> plat = elaborate(variant, reg, p);
    variants::distribution_system& dist = plat->distribution();

    variant_run run;
    plant_faults(*plat, options.faults, run.faults);
    run.variant = variant;
    run.clock_mhz = dist.pu0.clock_mhz();
    run.frame_period_us = dist.camera.frame_period().to_seconds() * 1e6;
    // The nearest PU0 cycle (a half rounds up), in integers: exact over all of sc_time's 64
    // bits, where a double's 53 could round a time within a few ps of a half cycle the wrong
    // way past about 10^11 cycles (10,000 V1 frames are 7 x 10^11).
    const uint64_t period = dist.pu0.clock_period().value();
    auto cycle_of = [&](const sc_core::sc_time& t) {
        return t.value() / period + (t.value() % period * 2 >= period);
    };

    // Wall time spent in the caller's `next`, on_frame and on_log: its work (reading the
    // input, writing outputs), not the simulation's.
    double caller_s = 0;
    // Frames between the camera and their check: at most the ring and the one being captured.
    std::map<int, streams::frame> in_flight;
    bool ended = false;
    std::size_t drops_released = 0; // of the camera's dropped frames
    dist.camera.set_source([&](uint64_t index, std::vector<uint8_t>& rgb) {
        // Under `drop` the camera drops a frame right after taking it, about eleven for each
        // that V1 processes: let go of them now, not when a later frame completes.
        const std::vector<uint64_t>& dropped = dist.camera.dropped_frames();
        for (; drops_released < dropped.size(); ++drops_released) {
            const int d = int(dropped[drops_released]);
            in_flight.erase(d);
            if (options.on_dropped) options.on_dropped(d);
        }
        streams::frame f;
        const auto next_start = std::chrono::steady_clock::now();
        const bool more = !ended && next(f);
        caller_s += seconds_since(next_start);
        if (!more) return ended = true, false;
        if (uint64_t(f.index) != index)
            throw std::logic_error("run_variant: the stream skipped to frame " +
                                   std::to_string(f.index));
        rgb = f.image.px;
        // The proximity sensor's verdict, where PU0 reads it.
        const uint32_t valid = f.roi_valid ? 1 : 0;
        dist.ddr.poke(variants::distribution::sensor_address(f.index) -
                          variants::distribution::ddr_base,
                      &valid, 4);
        ++run.frames_in;
        in_flight.emplace(f.index, std::move(f));
        return true;
    });
    dist.camera.on_frame_ready([&](const models::frame_info& info) {
        dist.log.frame(int(info.index)).written_cycle = cycle_of(info.ready);
    });
    // The units' log, frame by frame: what is handed over goes to on_log and, with keep_logs,
    // into the run; the log then holds only the frames in flight.
    std::size_t drops_handed = 0; // of the camera's dropped frames, in order
    auto hand_over_through = [&](int last) {
        std::map<int, frame_log> logs;
        const std::vector<uint64_t>& drops = dist.camera.dropped_frames();
        for (; drops_handed < drops.size() && int(drops[drops_handed]) <= last; ++drops_handed)
            logs[int(drops[drops_handed])].dropped = true;
        for (auto& [n, t] : dist.log.take_frames_through(last))
            if (t.mask_cycle) logs[n].timing = t; // frames whose mask reached DDR
        for (variants::stage_record& r : dist.log.take_records_through(last))
            logs[r.frame].stages.push_back(std::move(r));
        for (auto& [n, log] : logs) {
            log.frame = n;
            if (options.on_log) {
                const auto callback_start = std::chrono::steady_clock::now();
                options.on_log(run, log);
                caller_s += seconds_since(callback_start);
            }
            if (!options.keep_logs) continue;
            if (log.timing) run.timing.emplace(n, *log.timing);
            for (variants::stage_record& r : log.stages) run.stages.push_back(std::move(r));
        }
    };
    // The last frame completed, handed over when the next one is: the PS unit that reports
    // the horizon may log it after PU0 has put the mask in DDR.
    std::optional<int> completed;
    golden_model golden(p);
    std::size_t done = 0;
    double check_s = 0;  // wall time of the checks against golden, inside the simulation
    double golden_s = 0; // of which the golden model's
    dist.log.on_frame_done = [&](int n, uint64_t) {
        const auto check_start = std::chrono::steady_clock::now();
        // Frames before n that were never processed were dropped by the camera.
        while (!in_flight.empty() && in_flight.begin()->first < n)
            in_flight.erase(in_flight.begin());
        const auto it = in_flight.find(n);
        if (it == in_flight.end())
            throw std::logic_error("run_variant: frame " + std::to_string(n) + " done twice");
        const streams::frame& f = it->second;
        const auto golden_start = std::chrono::steady_clock::now();
        const frame_result g = golden.process(f.image, f.roi_valid);
        golden_s += seconds_since(golden_start);
        const variants::frame_observation o = plat->observe(n);
        variant_frame v;
        v.frame = n;
        v.source = f.source;
        v.mask = mask_image(p.width, p.height);
        v.mask.px = o.mask.value;
        v.lut = o.lut.value;
        v.horizon = o.horizon_at_pu0.value;
        variants::frame_timing& timing = dist.log.frame(n);
        timing.hist_probes = g.work.hist_probes;
        timing.pixels_scored = g.work.pixels_scored;
        timing.model_tests = g.work.model_tests;
        v.timing = timing;
        const std::string diff = check_frame(g, o, dist.log.frame(n).hist_depth);
        run.wrong_mask_pixels += wrong_mask_pixels(o.mask.value, g.mask.px);
        if (!diff.empty())
            run.mismatches.push_back("frame " + std::to_string(n) + " (" + v.source + "): " + diff);
        in_flight.erase(it);
        check_s += seconds_since(check_start);
        if (options.on_frame) {
            const auto callback_start = std::chrono::steady_clock::now();
            options.on_frame(v, g);
            caller_s += seconds_since(callback_start);
        }
        if (options.keep_frames) run.frames.push_back(std::move(v));
        if (completed) hand_over_through(*completed);
        completed = n;
        ++done;
        if (options.on_held)
            options.on_held({dist.log.records().size(), dist.log.frames().size(), in_flight.size(),
                             run.frames.size(), run.stages.size(), run.timing.size()});
        if (options.progress) options.progress(int(done));
    };

    const auto start = std::chrono::steady_clock::now();
    std::string error;
    try {
        sc_core::sc_start();
    } catch (const sc_core::sc_report& r) {
        // An exception in a firmware thread reaches here wrapped by the kernel (E549): keep the
        // firmware's own words.
        error = r.get_msg();
        const std::string wrapper = "uncaught exception: ";
        if (error.rfind(wrapper, 0) == 0) error.erase(0, wrapper.size());
    } catch (const std::exception& e) {
        error = e.what();
    }
    run.wall_s = seconds_since(start) - caller_s;
    run.check_s = check_s;
    run.golden_s = golden_s;
    for (uint64_t d : dist.camera.dropped_frames()) run.dropped.push_back(int(d));
    // The units wait for work forever: the run is complete when every frame the stream
    // supplied was processed or dropped.
    if (error.empty() && (!ended || done + run.dropped.size() != run.frames_in))
        error = variant + ": the simulation stopped after " + std::to_string(done) + " of " +
                std::to_string(run.frames_in) + " frames: " + dist.log.describe_waits();
    hand_over_through(std::numeric_limits<int>::max()); // what is left, completed or not
    run.components = models::all_statistics();
    run.end_cycle = cycle_of(sc_core::sc_time_stamp());
    if (!error.empty()) {
        if (options.faults.empty()) throw std::runtime_error(error);
        run.outcome = "detected";
        run.detection = error;
        return run;
    }
    if (done == 0) throw std::runtime_error(variant + ": no frame was processed");
    run.outcome = run.mismatches.empty() ? "masked" : "sdc";
    return run;
}

variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames) {
    if (frames.empty()) throw std::invalid_argument("run_variant: no frames");
    std::size_t i = 0;
    return run_variant(
        variant, reg, p,
        [&](streams::frame& f) {
            if (i == frames.size()) return false;
            f = frames[i++];
            return true;
        },
        run_options{});
}

} // namespace lnt::testbench
