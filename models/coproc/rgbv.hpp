// RGBV (paper 5.2, Fig. 14): S3's ROI variance, four DSP48E1 slices: sigma^2_k = (sum over
// the ROI of (z_k - mu_k)^2) >> (P+Q), with the 8-bit mean mu_k (lnt-algorithm.md S3). As in
// RGBM, the shift is the output wiring's: data_out is P[s+31 : s] of slice k's sum.
//
// Slices:
//   0 (SUB): USE_MULT = NONE, USE_SIMD = FOUR12, OPMODE X = A:B, Y = 0, Z = C (0110011),
//     ALUMODE = 0011 (Z - (X + Y + CIN)): four 12-bit lanes z - mu at once, one a byte of the
//     pixel word. C lane j ([12j+11 : 12j]) is byte j of data_in (zero-extended), A:B lane j
//     is the mean of that byte's channel. z - mu is -255 .. 255: it fits a 12-bit lane.
//   1..3 (MACC k = 0, 1, 2 for R, G, B): USE_MULT = MULTIPLY, USE_SIMD = ONE48, OPMODE X, Y =
//     M, Z = P (0100101: P = P + A*B), Z = 0 for the channel's first product (0000101: P = M,
//     no clear cycle); ALUMODE = 0000. A[24:0] and B[17:0] are the same difference, a lane of
//     slice 0's P sign-extended from bit 11 by the wiring. A square is at most 255^2 < 2^17 and
//     the sum of n < 2^24 of them below 2^40: the 48-bit P never wraps, and P >> s is V1's
//     64-bit sum >> s (the low 32 bits, as its int32 result).
//
// Word formats (little-endian MicroBlaze: byte 0 in [7:0]):
//   command   control, command_word(op_variance, n): n pixels, 1 .. 2^24 - 1.
//   parameter data: mu_R [7:0], mu_G [15:8], mu_B [23:16], the shift s [29:24] (0 .. 47),
//             [31:30] 0. The FSM loads it into the mu register, whose three lane patterns feed
//             A:B of slice 0.
//   pixels    ceil(3n/4) data words of the ROI's interleaved bytes R G B R G B ..., as RGBM
//             takes them; bytes past 3n in the last word are ignored.
//   results   three words sigma^2_R, sigma^2_G, sigma^2_B, the last with the end signal.
// Byte lanes: byte j of word w is channel (phi + j) mod 3, phi = w mod 3 (RGBM's mod-3
// counter). A:B of slice 0 is one of three patterns of the mu register selected by phi:
// lane j = mu_{(phi + j) mod 3}. Lanes 0..2 of slice 0's P go to the MACC slice of their
// channel; lane 3 is channel phi's second byte, so MACC phi takes lane 0 and then lane 3.
//
// Schedule, per pixel word latched on the edge L: SUB issues at t = L + 1 and its differences
// are ready at r = t + lat_s (lat_s = AREG/CREG + PREG = 2 by default). At r the MACC slices of
// lanes 0, 1, 2 issue (one each: the three channels), and at r + 1 MACC phi issues lane 3, still
// reading slice 0's P; so the next subtraction may land in P no earlier than r + 2: the FSM
// holds data_in one cycle (it latches the next word at t + 1 or later, issuing at t + 2). II =
// 2 cycles a word; a MACC slice gets 4 products in 3 words (6 cycles), so it is always free at
// r. A PU putting a word a cycle fills the input FIFO and is back-pressured (a firmware loop of
// a load, a put and loop control takes longer than 2 cycles a word and is not). Products are
// ready lat_m = AREG + MREG + PREG = 3 after issue; after the last word the sums go out from
// when each is ready, one a cycle, B with the end signal. For a full last word (n a multiple of
// 4, phi = 2): R and G at r + lat_m, B at r + 1 + lat_m, sent at r + lat_m, + 1, + 2.
#pragma once

#include "models/coproc/coprocessor.hpp"

#include <array>

namespace lnt::models::coproc {

class rgbv : public coprocessor {
  public:
    static constexpr uint8_t op_variance = 1;
    static constexpr unsigned channels = 3;
    static constexpr std::size_t sub_slice = 0;
    // The MACC slice of channel k.
    static constexpr std::size_t macc_slice(unsigned k) { return 1 + k; }
    rgbv(const sc_core::sc_module_name& name, const config::scope& params);
    static dsp48e1::attributes sub_attributes();
    static dsp48e1::attributes macc_attributes();
    // The parameter word.
    static constexpr uint32_t parameter_word(uint8_t mu_r, uint8_t mu_g, uint8_t mu_b,
                                             unsigned shift) {
        return uint32_t{mu_r} | uint32_t{mu_g} << 8 | uint32_t{mu_b} << 16 | (shift & 0x3f) << 24;
    }

  protected:
    void on_word(const fsl_word& w) override;

  private:
    enum class state : uint8_t { idle, parameter, pixels };
    void pixel_word(uint32_t data);

    state state_ = state::idle;
    uint64_t bytes_ = 0; // 3n
    uint64_t word_ = 0;  // pixel words latched so far
    uint64_t words_ = 0; // ceil(3n / 4)
    unsigned shift_ = 0;
    unsigned phase_ = 0;                   // word_ mod 3
    std::array<uint64_t, 3> mu_lanes_{};   // A:B of slice 0 for each phase
    std::array<bool, channels> started_{}; // the channel has its first product
    std::array<uint64_t, channels> sum_{};
    std::array<uint64_t, channels> ready_{};
};

} // namespace lnt::models::coproc
