#include "testbench/testbench.hpp"

#include "models/common/initiator.hpp"
#include "models/common/trace.hpp"
#include "variants/v1/firmware.hpp"
#include "variants/v1/platform.hpp"

#include <chrono>
#include <stdexcept>

namespace lnt::testbench {
namespace {

std::string describe_difference(const frame_result& g, const variant_frame& v) {
    std::string what;
    if (g.mask.px != v.mask.px) {
        std::size_t n = 0;
        for (std::size_t i = 0; i < g.mask.px.size(); ++i) n += g.mask.px[i] != v.mask.px[i];
        what += " mask (" + std::to_string(n) + " pixels)";
    }
    if (g.lut != v.lut) what += " LUT";
    if (g.horizon != v.horizon)
        what += " horizon (" + std::to_string(v.horizon) + ", golden " + std::to_string(g.horizon) +
                ")";
    return what;
}

variant_run run_v1(config::registry& reg, const lnt_params& p,
                   const std::vector<streams::frame>& frames, const golden_provider& golden_of,
                   const std::function<void(int)>& progress) {
    using namespace variants::v1;
    models::apply_global_quantum(reg);
    platform plat("v1", reg, p, int(frames.size()));
    reg.check_all_used(); // before anything runs: a typo in a v1.* key is an error here
    const std::vector<frame_result>& golden = golden_of();
    if (golden.size() != frames.size())
        throw std::invalid_argument("run_variant: golden results do not match the frames");

    variant_run run;
    run.variant = "v1";
    run.clock_mhz = plat.pus[0]->clock_mhz();
    run.frame_period_us = plat.camera.frame_period().to_seconds() * 1e6;
    const uint64_t ddr_base_addr = ddr_base;
    for (const streams::frame& f : frames) {
        plat.camera.push_frame(f.image.px);
        const uint32_t valid = f.roi_valid ? 1 : 0;
        plat.ddr.poke(plat.sensor_address(f.index) - ddr_base_addr, &valid, 4);
    }
    const double period_ns = plat.pus[0]->clock_period().to_seconds() * 1e9;
    plat.camera.on_frame_ready([&](const models::frame_info& info) {
        plat.log.frame(int(info.index)).written_cycle =
            uint64_t(info.ready.to_seconds() * 1e9 / period_ns + 0.5);
    });
    plat.on_frame_done = [&](int n, uint64_t) {
        variant_frame v;
        v.frame = n;
        v.source = frames[std::size_t(n)].source;
        v.mask = mask_image(p.width, p.height);
        plat.ddr.peek(plat.mask_address(n) - ddr_base_addr, v.mask.px.data(), v.mask.px.size());
        std::vector<uint32_t> words(std::size_t(p.n) * lut_slot_words);
        plat.pus[1]->lmb().peek(pu1_lut, words.data(), words.size() * 4);
        v.lut = deserialize_lut(words, p.n);
        uint32_t h = 0;
        plat.pus[2]->lmb().peek(ps_horizon, &h, 4);
        v.horizon = int(h);
        const std::string diff = describe_difference(golden[std::size_t(n)], v);
        if (!diff.empty())
            run.mismatches.push_back("frame " + std::to_string(n) + " (" + v.source + "):" + diff);
        run.frames.push_back(std::move(v));
        if (progress) progress(int(run.frames.size()));
    };

    const auto start = std::chrono::steady_clock::now();
    try {
        sc_core::sc_start();
    } catch (const sc_core::sc_report& r) {
        // An exception in a firmware thread reaches here wrapped by the kernel (E549): keep the
        // firmware's own words.
        std::string msg = r.get_msg();
        const std::string wrapper = "uncaught exception: ";
        if (msg.rfind(wrapper, 0) == 0) msg.erase(0, wrapper.size());
        throw std::runtime_error(msg);
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (run.frames.size() != frames.size())
        throw std::runtime_error("v1: the simulation stopped after " +
                                 std::to_string(run.frames.size()) + " of " +
                                 std::to_string(frames.size()) + " frames (a unit is blocked)");
    run.stages = plat.log.records();
    run.timing = plat.log.frames();
    run.components = models::all_statistics();
    run.end_cycle = uint64_t(sc_core::sc_time_stamp().to_seconds() * 1e9 / period_ns + 0.5);
    return run;
}

} // namespace

void declare_parameters(const std::string& variant, config::registry& reg, const lnt_params& p) {
    if (variant != "v1") throw config::error("unknown variant '" + variant + "'");
    models::apply_global_quantum(reg);
    variants::v1::platform plat("v1", reg, p, 1);
    reg.check_all_used();
}

const std::vector<std::string>& simulated_variants() {
    static const std::vector<std::string> names = {"v1"};
    return names;
}

variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames, const golden_provider& golden,
                        bool trace, const std::function<void(int)>& progress) {
    if (frames.empty()) throw std::invalid_argument("run_variant: no frames");
    // A SystemC warning means the model is in doubt: stop rather than report numbers.
    sc_core::sc_report_handler::set_actions(sc_core::SC_WARNING,
                                            sc_core::SC_DISPLAY | sc_core::SC_THROW);
    models::trace::global().set_enabled(trace);
    if (variant == "v1") return run_v1(reg, p, frames, golden, progress);
    throw config::error("unknown variant '" + variant + "'");
}

variant_run run_variant(const std::string& variant, config::registry& reg, const lnt_params& p,
                        const std::vector<streams::frame>& frames,
                        const std::vector<frame_result>& golden, bool trace) {
    return run_variant(variant, reg, p, frames,
                       [&]() -> const std::vector<frame_result>& { return golden; }, trace, {});
}

} // namespace lnt::testbench
