// Variant 3: custom data path (architecture.md "Variant 3"; paper 5.3, Figures 17-23). The data
// distribution system and PU0 with its three RGBfil co-processors are V2's; the processing
// system is custom processing elements on BRAM ports: CPE1 for the ROI work (S2-S8), CPE2 and
// CPE3 for horizon detection and scoring (S9, S10) on their halves. This file is the wiring.
#pragma once

#include "variants/common/pu0_rgbfil.hpp"
#include "variants/common/variant.hpp"
#include "variants/v3/cpe_processing.hpp"

#include <memory>
#include <vector>

namespace lnt::variants::v3 {

class platform : public sc_core::sc_module, public variant {
  public:
    platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p);

    distribution_system& distribution() override { return dist; }
    frame_observation observe(int frame) override;
    std::string name() const override { return "v3"; }

    bus_plan bus;
    distribution_system dist;
    cpe_processing_system ps;
    // PU0's RGBfil co-processors, R, G, B (FSL ports 0, 1, 2), as in V2.
    std::vector<std::unique_ptr<models::coproc::rgbfil>> rgbfil;

  private:
    pu0_rgbfil_compute pu0_compute_;
};

} // namespace lnt::variants::v3
