// One scoring module's eq. 25 datapath (lnt-algorithm.md S10) on four DSP48E1 slices, the
// design of V2's S co-processor pipe (models/coproc/s.hpp: the derivation of the widths, the
// two 24-bit chunk columns and why four slices): a model L accepts the shifted pixel p when
// T = q + K_L < 0, q = d^T ACMS_L d, d = p - mu_L, K_L = -(bound_L + 1) with
// bound_L = floor(th * DCMS_L / W_L) clamped to [-2^68, 2^68] (the divider of load_models).
//   D  FOUR12 subtract: lanes d_k = p_k - mu_L,k.
//   E  P = A * B = e_i, the six coefficients (d_a d_b, doubled off the diagonal).
//   L  P = C + A * B, then P = P + A * B five times: T_lo over A_lo_i = ACMS_i[23:0], C = K_lo.
//   H  the same over A_hi_i = ACMS_i >> 24, C = K_hi, then P = P + C with C = T_lo >> 24.
// A model takes one slot of II = 7 cycles (H's seven operations); in a slot starting at s,
// D at s, E_i at s + lD + i, L_i at s + lD + lE + i, H_i at s + lD + lE + lL - 1 + i, H's
// carry at s + lD + lE + lL + 5; the sign is ready at s + V, V = lD + lE + lL + lH + 5.
// Shared by V2's S co-processor and V3's scoring modules.
#pragma once

#include "lnt/kernels.hpp"
#include "models/dsp48e1/timed_slice.hpp"

#include <array>
#include <cstdint>

namespace lnt::models::dsp48e1 {

struct score_slices {
    dsp48e1::timed_slice *d, *e, *l, *h;
    static constexpr unsigned ii = 7; // cycles a model's slot
    // Operations a model's slot issues on D, E, L and H.
    static constexpr std::array<unsigned, 4> ops{1, 6, 6, 7};
    static dsp48e1::attributes d_attributes();
    static dsp48e1::attributes m_attributes(); // E, L, H
    // V: cycles from a slot's start to its sign.
    unsigned verdict_cycles() const;
};

// A model as the module's register file holds it.
struct score_registers {
    uint32_t mu_lanes = 0;              // mu_L,k in 12-bit lanes (8-bit registers)
    std::array<uint32_t, 6> lo{}, hi{}; // A_lo_i (24 bits), A_hi_i (25-bit pattern)
    uint32_t k_lo = 0;                  // K[23:0]
    uint64_t k_hi = 0;                  // K >> 24, 48-bit pattern
    // The registers for `m` and threshold `th`; `m.w` > 0. ACMS entries are taken as 49-bit
    // signed values (|A| < 2^48 in a LUT the spec allows).
    static score_registers load(const score_model& m, int64_t th);
    // floor(th * dcms / w) clamped to [-2^68, 2^68]: the divider's result (w > 0). A product
    // th * dcms beyond 127 bits is clamped by its sign, as le_scaled decides it.
    static i128 bound(int64_t th, i128 dcms, int64_t w);
};

// Whether model `m` accepts the pixel (lanes of the shifted p_k) in the slot starting at `s`.
// Throws std::logic_error when the slot's operations collide on a slice.
// `pixel_lanes`: four12_lanes (four12.hpp) of the shifted colour.
bool score_model_accepts(score_slices& sl, const score_registers& m, uint64_t pixel_lanes,
                         uint64_t s);

} // namespace lnt::models::dsp48e1
