// RGBM (paper 5.2): S2's ROI sums, three DSP48E1 slices, one per colour channel k (0 = R,
// 1 = G, 2 = B), each accumulating a_k = sum of z_k over the ROI (lnt-algorithm.md S2). The
// mean mu_k = a_k >> (P+Q) is taken in the co-processor's output wiring: data_out is
// P[s+31 : s] of slice k, s the shift the PU gives (a shift mux on the P bus), so the PU gets
// the finished 8-bit means.
//
// Slices: USE_MULT = NONE, USE_SIMD = ONE48, ALUMODE = 0000 (Z + X + Y), OPMODE X = A:B,
// Y = C, Z = P (0101111: P = P + A:B + C), Z = 0 for the call's first word (0001111: P =
// A:B + C, so no clear cycle). Each operation adds two bytes: the three-input adder takes one
// on A:B and one on C.
//
// Word formats (little-endian MicroBlaze: byte 0 in [7:0]):
//   command   control, command_word(op_mean, n): n pixels, 1 .. 2^24 - 1.
//   parameter data, [5:0] the shift s (0 .. 47), the other bits 0.
//   pixels    ceil(3n/4) data words: the ROI's interleaved bytes R G B R G B ... as the PU
//             loads them from its local memory M (lw), four bytes a word. Bytes past 3n in
//             the last word are ignored (the lanes' enables come from the byte counter).
//   results   three words mu_R, mu_G, mu_B (P_k >> s, the low 32 bits), the last with the end
//             signal.
// Byte lanes: byte j of word w is stream byte 4w + j, channel (4w + j) mod 3 = (phi + j) mod 3
// with the phase phi = w mod 3 (a mod-3 counter). So each word has a byte of every channel in
// lanes 0..2: slice k's A:B takes lane (k - phi) mod 3 (a 3:1 mux), and lane 3 is channel phi's
// second byte: slice phi's C takes it, the other slices' C take clear_reg (0) (a 2:1 mux).
// Disabled lanes of the last word read clear_reg. Widths: a sum of n < 2^24 bytes is below 2^32
// (the 48-bit P never wraps) and what V1's 32-bit sum gives.
//
// Schedule: the FSM latches a word a cycle (command, parameter, pixels); a pixel word latched
// on the edge L issues its three operations at L + 1, one on each slice, so a slice takes one
// word a cycle (II = 1) and RGBM keeps pace with any PU: it never back-pressures the link. The
// sums of the last word (latched at L) are ready at L + 1 + lat (lat = the slices' latency,
// AREG/CREG + PREG = 2 by default) and load three result registers; data_out sends them one a
// cycle, R at L + 1 + lat, G and B after, B with the end signal.
#pragma once

#include "models/coproc/coprocessor.hpp"

#include <array>

namespace lnt::models::coproc {

class rgbm : public coprocessor {
  public:
    static constexpr uint8_t op_mean = 1;
    static constexpr unsigned channels = 3;
    rgbm(const sc_core::sc_module_name& name, const config::scope& params);
    static dsp48e1::attributes slice_attributes();

  protected:
    void on_word(const fsl_word& w) override;

  private:
    enum class state : uint8_t { idle, parameter, pixels };
    void pixel_word(uint32_t data);

    state state_ = state::idle;
    uint64_t bytes_ = 0; // 3n
    uint64_t word_ = 0;  // pixel words latched so far
    uint64_t words_ = 0; // ceil(3n / 4)
    unsigned shift_ = 0; // the parameter s
    unsigned phase_ = 0; // word_ mod 3
    std::array<uint64_t, channels> sum_{};
    std::array<uint64_t, channels> ready_{};
};

} // namespace lnt::models::coproc
