// One HD row module's ground-like test (lnt-algorithm.md S9, paper Fig. 20(a)) on four DSP48E1
// slices, the configuration of V2's HD co-processor (models/coproc/hd.hpp, "Slices"):
//   D    USE_SIMD = FOUR12, no multiplier; P = C - A:B per 12-bit lane: lane k = t_k - mu'_k.
//   Q_k  USE_MULT = MULTIPLY; P = C - A * B = sigma^2'_k - d_k^2 (A = B = lane k of D's P).
// g = P1[47] | P2[47] | P3[47]: the pixel is not ground-like. D's result is usable lD cycles
// after its issue, the squares lQ after theirs, so g is ready at D's issue + lD + lQ.
// Shared by V2's HD co-processor and V3's scoring elements.
#pragma once

#include "lnt/types.hpp"
#include "models/dsp48e1/timed_slice.hpp"

#include <array>
#include <cstdint>

namespace lnt::models::dsp48e1 {

struct hd_slices {
    dsp48e1::timed_slice* d;
    std::array<dsp48e1::timed_slice*, 3> q;
    // D's attributes, then Q's (all three alike).
    static dsp48e1::attributes d_attributes();
    static dsp48e1::attributes q_attributes();
};

// The statistics registers: mu'_k in D's A:B lanes, sigma^2'_k in the Q slices' C.
struct hd_registers {
    uint32_t mu_lanes = 0;
    std::array<int32_t, 3> var{};
    // mu'_k are 8-bit registers (the low byte of each value is wired).
    static hd_registers load(const rgb3& mu_s, const rgb3& var_s);
};

// g for the shifted colour (t_R, t_G, t_B) with D issued at `at` and each square at D's
// result; true when the pixel is not ground-like.
bool hd_not_ground(hd_slices& s, const hd_registers& r, uint32_t t_r, uint32_t t_g, uint32_t t_b,
                   uint64_t at);

} // namespace lnt::models::dsp48e1
