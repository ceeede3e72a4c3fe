// PU0's firmware, the data distribution system's processor in every variant: frame in, S1,
// distribution of the ROI, sub-images and strips to the processing system, T_S, mask out.
// Data movement is written once here; the computation of S1 is a hook (`pu0_compute`) that a
// variant replaces (V1: MicroBlaze software; V2, V3: the RGBfil co-processors).
#pragma once

#include "variants/common/bsp.hpp"

#include <array>
#include <string>
#include <vector>

namespace lnt::variants {

// S1's computation on PU0. The default is the golden kernel as MicroBlaze software.
class pu0_compute {
  public:
    virtual ~pu0_compute() = default;
    // One decimated row from the five source rows (border rows resolved), `width` pixels.
    virtual void decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                              local_view<uint16_t> vsum, local_view<uint8_t> out);
};

// Where PU0 hands the work out: map regions and mailbox peers of the processing system.
struct processing_targets {
    std::string roi;  // region receiving the ROI (S2-S8)
    int roi_unit = 1; // unit computing S2-S8 (its mailbox peer number)
    struct scoring_unit {
        int unit;                 // mailbox peer number
        std::string buffer[2], k; // sub-image/strip double buffer, mask-strip buffer
    };
    std::vector<scoring_unit> scoring; // S9/S10 units, in sub-image order
};

void pu0_firmware(pu_board& board, pu0_compute& compute, const processing_targets& targets);

} // namespace lnt::variants
