// Variant 2: V1 plus co-processors on Fast Simplex Links, each an FSM with DSP48E1 slices
// (architecture.md "Variant 2"; paper 5.2, Figures 11-16). The data distribution system and
// the MicroBlaze processing system are V1's; the compute hooks of S1 (PU0: RGBfil x3), S2, S3,
// S5, S6 (PU1: RGBM, RGBV, AC, CMS) and S9, S10 (each scoring PU: HD, S) drive co-processors.
// S4, S7 and S8 stay software, as in V1. This file is the wiring.
#pragma once

#include "models/coproc/hd.hpp"
#include "models/coproc/rgbfil.hpp"
#include "models/coproc/rgbm.hpp"
#include "models/coproc/rgbv.hpp"
#include "models/coproc/s.hpp"
#include "variants/common/mb_processing.hpp"
#include "variants/common/variant.hpp"
#include "variants/v2/ps_coproc.hpp"
#include "variants/v2/pu0_rgbfil.hpp"
#include "variants/v2/pu1_stats.hpp"

#include <memory>
#include <vector>

namespace lnt::variants::v2 {

// PU1's hooks: S2's mean on RGBM, S3's variance on RGBV (S2's histogram stays software).
class pu1_coproc_compute : public pu1_compute {
  public:
    // FSL ports of PU1's co-processors.
    static constexpr unsigned rgbm_port = 0, rgbv_port = 1;
    rgb3 roi_mean(pu_ctx& ctx, byte_view roi, int n, int log2_n) override {
        return stats_.mean(ctx, roi, n, log2_n);
    }
    rgb3 roi_variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu) override {
        return stats_.variance(ctx, roi, n, log2_n, mu);
    }

  private:
    roi_stats_engine stats_{rgbm_port, rgbv_port};
};

class platform : public sc_core::sc_module, public variant {
  public:
    platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p);

    distribution_system& distribution() override { return dist; }
    frame_observation observe(int frame) override;
    std::string name() const override { return "v2"; }

    bus_plan bus;
    distribution_system dist;
    mb_processing_system ps;
    // PU0's RGBfil co-processors, R, G, B (FSL ports 0, 1, 2).
    std::vector<std::unique_ptr<models::coproc::rgbfil>> rgbfil;
    // PU1's RGBM (S2) and RGBV (S3), on its FSL ports 0 and 1.
    std::unique_ptr<models::coproc::rgbm> rgbm;
    std::unique_ptr<models::coproc::rgbv> rgbv;
    // Each scoring PU's HD (S9, FSL port 0) and S (S10, FSL port 1) co-processors.
    static constexpr unsigned hd_port = 0, s_port = 1;
    std::vector<std::unique_ptr<models::coproc::hd>> hd;
    std::vector<std::unique_ptr<models::coproc::scorer>> scorer;

  private:
    // Connects `cp` to FSL port `port` of `pu` (master: puts into it; slave: gets from it).
    static void attach(models::microblaze& pu, unsigned port, models::coproc::coprocessor& cp);

    pu0_rgbfil_compute pu0_compute_;
    pu1_coproc_compute pu1_compute_; // TODO(v2 S5, S6): the PU1 co-processor engines
    std::vector<std::unique_ptr<ps_coproc_compute>> ps_compute_; // one per scoring PU
};

} // namespace lnt::variants::v2
