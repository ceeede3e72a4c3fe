#include "variants/v2/v2.hpp"

namespace lnt::variants::v2 {

platform::platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p)
    : sc_module(name),
      dist(config::scope(reg, "v2"), p, bus, mb_processing_system::pu0_irqs({reg, "v2"})),
      ps(dist, bus) {
    const config::scope v2(reg, "v2");
    const bool fused = dist.fused_loops();
    pu0_compute_ = pu0_rgbfil_compute(fused);
    rgbfil = make_pu0_rgbfil(v2, dist.pu0, pu0_compute_);
    const config::scope pu1 = v2.sub("pu1");
    rgbm = std::make_unique<models::coproc::rgbm>("pu1_rgbm", pu1.sub("rgbm"));
    attach(ps.pu1(), pu1_coproc_compute::rgbm_port, *rgbm);
    rgbv = std::make_unique<models::coproc::rgbv>("pu1_rgbv", pu1.sub("rgbv"));
    attach(ps.pu1(), pu1_coproc_compute::rgbv_port, *rgbv);
    ac = std::make_unique<models::coproc::ac>("pu1_ac", pu1.sub("ac"));
    attach(ps.pu1(), pu1_coproc_compute::ac_port, *ac);
    cms = std::make_unique<models::coproc::cms>("pu1_cms", pu1.sub("cms"));
    attach(ps.pu1(), pu1_coproc_compute::cms_port, *cms);
    for (int i = 0; i < ps.ps_count(); ++i) {
        const std::string u = "pu" + std::to_string(2 + i);
        hd.push_back(
            std::make_unique<models::coproc::hd>((u + "_hd").c_str(), v2.sub(u).sub("hd")));
        scorer.push_back(
            std::make_unique<models::coproc::scorer>((u + "_s").c_str(), v2.sub(u).sub("s")));
        attach(ps.ps(i), hd_port, *hd.back());
        attach(ps.ps(i), s_port, *scorer.back());
        ps_compute_.push_back(std::make_unique<ps_coproc_compute>(hd_port, s_port, *hd.back(),
                                                                  *scorer.back(), fused));
    }
    dist.connect(bus);
    dist.check_elaborated(ps.units());
    ps.check_elaborated();
    dist.pu0.run([this](models::microblaze&) {
        pu_board b = dist.pu0_board();
        ps.add_pu0_mailboxes(b);
        pu0_firmware(b, pu0_compute_, ps.targets());
    });
    ps.run(pu1_compute_, [this](int i) -> ps_compute& { return *ps_compute_.at(std::size_t(i)); });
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
