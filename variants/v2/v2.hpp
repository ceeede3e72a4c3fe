// Variant 2: V1 plus co-processors on Fast Simplex Links, each an FSM with DSP48E1 slices
// (architecture.md "Variant 2"; paper 5.2, Figures 11-16). The data distribution system and
// the MicroBlaze processing system are V1's; the compute hooks of S1 (PU0: RGBfil x3), S2, S3,
// S5, S6 (PU1: RGBM, RGBV, AC, CMS) and S9, S10 (each scoring PU: HD, S) drive co-processors.
// S4, S7 and S8 stay software, as in V1. This file is the wiring.
#pragma once

#include "models/coproc/ac.hpp"
#include "models/coproc/cms.hpp"
#include "models/coproc/hd.hpp"
#include "models/coproc/rgbfil.hpp"
#include "models/coproc/rgbm.hpp"
#include "models/coproc/rgbv.hpp"
#include "models/coproc/s.hpp"
#include "variants/common/mb_processing.hpp"
#include "variants/common/pu0_rgbfil.hpp"
#include "variants/common/variant.hpp"
#include "variants/v2/ps_coproc.hpp"
#include "variants/v2/pu1_clusters.hpp"
#include "variants/v2/pu1_stats.hpp"

#include <memory>
#include <vector>

namespace lnt::variants::v2 {

// PU1's hooks: S2's mean on RGBM, S3's variance on RGBV (S2's histogram stays software), S5's
// assignment on AC (its update step stays software), S6 on CMS.
class pu1_coproc_compute : public pu1_compute {
  public:
    // FSL ports of PU1's co-processors.
    static constexpr unsigned rgbm_port = 0, rgbv_port = 1, ac_port = 2, cms_port = 3;
    rgb3 roi_mean(pu_ctx& ctx, byte_view roi, int n, int log2_n) override {
        return stats_.mean(ctx, roi, n, log2_n);
    }
    rgb3 roi_variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu) override {
        return stats_.variance(ctx, roi, n, log2_n, mu);
    }
    kmeans_result kmeans(pu_ctx& ctx, half_view keys, half_view counts, uint32_t depth, int shift,
                         std::vector<rgb3> c0, int max_iters) override {
        return clusters_.kmeans(ctx, keys, counts, depth, shift, std::move(c0), max_iters);
    }
    std::vector<training_model> covariance_sums(pu_ctx& ctx, half_view keys, half_view counts,
                                                uint32_t depth, int shift,
                                                const kmeans_result& km) override {
        return clusters_.covariance_sums(ctx, keys, counts, depth, shift, km);
    }

  private:
    roi_stats_engine stats_{rgbm_port, rgbv_port};
    cluster_engine clusters_{ac_port, cms_port};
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
    // PU1's AC (S5) and CMS (S6), on its FSL ports 2 and 3.
    std::unique_ptr<models::coproc::ac> ac;
    std::unique_ptr<models::coproc::cms> cms;
    // Each scoring PU's HD (S9, FSL port 0) and S (S10, FSL port 1) co-processors.
    static constexpr unsigned hd_port = 0, s_port = 1;
    std::vector<std::unique_ptr<models::coproc::hd>> hd;
    std::vector<std::unique_ptr<models::coproc::scorer>> scorer;

  private:
    // Connects `cp` to FSL port `port` of `pu` (master: puts into it; slave: gets from it).
    static void attach(models::microblaze& pu, unsigned port, models::coproc::coprocessor& cp);

    pu0_rgbfil_compute pu0_compute_;
    pu1_coproc_compute pu1_compute_;
    std::vector<std::unique_ptr<ps_coproc_compute>> ps_compute_; // one per scoring PU
};

} // namespace lnt::variants::v2
