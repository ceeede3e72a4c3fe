#include "variants/v3/v3.hpp"

namespace lnt::variants::v3 {

platform::platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p)
    : sc_module(name),
      dist(config::scope(reg, "v3"), p, bus, cpe_processing_system::pu0_irqs({reg, "v3"})),
      ps(dist, bus) {
    pu0_compute_ = pu0_rgbfil_compute(dist.fused_loops());
    rgbfil = make_pu0_rgbfil(config::scope(reg, "v3"), dist.pu0, pu0_compute_);
    dist.connect(bus);
    dist.check_elaborated({});
    ps.check_elaborated(dist.pu0);
    dist.pu0.run([this](models::microblaze&) {
        pu_board b = dist.pu0_board();
        ps.add_pu0_mailboxes(b);
        pu0_firmware(b, pu0_compute_, ps.targets());
    });
    ps.run();
}

frame_observation platform::observe(int frame) {
    frame_observation o = dist.observe(frame);
    ps.observe(o, dist.log.frame(frame).hist_depth);
    return o;
}

} // namespace lnt::variants::v3
