#include "variants/v1/v1.hpp"

namespace lnt::variants::v1 {

platform::platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p)
    : sc_module(name),
      dist(config::scope(reg, "v1"), p, bus, mb_processing_system::pu0_irqs({reg, "v1"})),
      ps(dist, bus) {
    dist.connect(bus);
    dist.check_elaborated(ps.units());
    ps.check_elaborated();
    dist.pu0.run([this](models::microblaze&) {
        pu_board b = dist.pu0_board();
        ps.add_pu0_mailboxes(b);
        pu0_firmware(b, pu0_software_, ps.targets());
    });
    // One software hook object serves every scoring PU: its verdict cache is the simulator's.
    ps.run(pu1_software_, [this](int) -> ps_compute& { return ps_software_; });
}

frame_observation platform::observe(int frame) {
    frame_observation o = dist.observe(frame);
    ps.observe(o, dist.log.frame(frame).hist_depth);
    return o;
}

} // namespace lnt::variants::v1
