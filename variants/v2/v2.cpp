#include "variants/v2/v2.hpp"

namespace lnt::variants::v2 {

platform::platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p)
    : sc_module(name),
      dist(config::scope(reg, "v2"), p, bus, mb_processing_system::pu0_irqs({reg, "v2"})),
      ps(dist, bus) {
    const config::scope v2(reg, "v2");
    static const char* const channel[3] = {"r", "g", "b"};
    for (unsigned c = 0; c < 3; ++c) {
        const std::string n = std::string("rgbfil_") + channel[c];
        rgbfil.push_back(
            std::make_unique<models::coproc::rgbfil>(("pu0_" + n).c_str(), v2.sub("pu0").sub(n)));
        attach(dist.pu0, pu0_rgbfil_compute::port[c], *rgbfil.back());
    }
    const config::scope pu1 = v2.sub("pu1");
    rgbm = std::make_unique<models::coproc::rgbm>("pu1_rgbm", pu1.sub("rgbm"));
    attach(ps.pu1(), pu1_coproc_compute::rgbm_port, *rgbm);
    rgbv = std::make_unique<models::coproc::rgbv>("pu1_rgbv", pu1.sub("rgbv"));
    attach(ps.pu1(), pu1_coproc_compute::rgbv_port, *rgbv);
    ac = std::make_unique<models::coproc::ac>("pu1_ac", pu1.sub("ac"));
    attach(ps.pu1(), pu1_coproc_compute::ac_port, *ac);
    cms = std::make_unique<models::coproc::cms>("pu1_cms", pu1.sub("cms"));
    attach(ps.pu1(), pu1_coproc_compute::cms_port, *cms);
    dist.connect(bus);
    dist.check_elaborated(ps.units());
    ps.check_elaborated();
    dist.pu0.run([this](models::microblaze&) {
        pu_board b = dist.pu0_board();
        ps.add_pu0_mailboxes(b);
        pu0_firmware(b, pu0_compute_, ps.targets());
    });
    ps.run(pu1_compute_, [this](int) -> ps_compute& { return ps_software_; });
}

void platform::attach(models::microblaze& pu, unsigned port, models::coproc::coprocessor& cp) {
    pu.connect_fsl_master(port, cp.from_pu());
    pu.connect_fsl_slave(port, cp.to_pu());
}

frame_observation platform::observe(int frame) {
    frame_observation o = dist.observe(frame);
    ps.observe(o, dist.log.frame(frame).hist_depth);
    return o;
}

} // namespace lnt::variants::v2
