// Variant 1: MPSoC of MicroBlaze PUs on an AXI interconnect with a CDMA and mailboxes
// (architecture.md "Variant 1"; paper 5.1, Figures 6-8): the data distribution system and the
// MicroBlaze processing system, every stage computed in software. This file is the wiring.
#pragma once

#include "variants/common/mb_processing.hpp"
#include "variants/common/variant.hpp"

namespace lnt::variants::v1 {

class platform : public sc_core::sc_module, public variant {
  public:
    // Declares every `v1.*` parameter in `reg` and checks the configuration against the
    // algorithm's parameters: throws config::error naming the parameter or buffer that does
    // not fit, before anything runs.
    platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p);

    distribution_system& distribution() override { return dist; }
    frame_observation observe(int frame) override;
    std::string name() const override { return "v1"; }

    bus_plan bus;
    distribution_system dist;
    mb_processing_system ps;

  private:
    pu0_compute pu0_software_;
    pu1_compute pu1_software_;
    ps_compute ps_software_;
};

} // namespace lnt::variants::v1
