// DSP48E1 slice (Virtex-6, UG369): bit-accurate functional core, no SystemC.
//
// `slice` computes one operation per call from the ports (A, B, C, D, PCIN, CARRYIN ...), the
// dynamic controls (OPMODE, ALUMODE, INMODE, CARRYINSEL) and the static attributes (USE_DPORT,
// USE_MULT, USE_SIMD, pattern detector, pipeline registers). It keeps the P register, so
// operations that feed P back (accumulate, P>>17) see the previous operation's result, as the
// hardware does when operations go down the pipeline one a cycle. `pipeline` (dsp48e1_pipeline)
// adds the latency of the registers in use.
//
// All port values are raw bit patterns in the low bits of an unsigned integer (A 30 bits,
// B 18, C 48, D 25, PCIN 48, P 48); `bits()` and `sext()` convert from and to signed values.
#pragma once

#include <cstdint>
#include <stdexcept>

namespace lnt::models::dsp48e1 {

inline constexpr uint64_t mask48 = (uint64_t{1} << 48) - 1;

// Low `width` bits of a two's-complement value.
constexpr uint64_t bits(int64_t v, unsigned width) {
    return static_cast<uint64_t>(v) & ((uint64_t{1} << width) - 1);
}
// Sign-extends the low `width` bits of `v`.
constexpr int64_t sext(uint64_t v, unsigned width) {
    const uint64_t m = uint64_t{1} << (width - 1);
    v &= (m << 1) - 1;
    return static_cast<int64_t>(v ^ m) - static_cast<int64_t>(m);
}

// Thrown for a configuration or control combination UG369 marks illegal or undefined.
class illegal : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

enum class simd_mode : uint8_t { one48, two24, four12 };
constexpr unsigned segments(simd_mode m) {
    return m == simd_mode::one48 ? 1 : m == simd_mode::two24 ? 2 : 4;
}
constexpr unsigned segment_width(simd_mode m) {
    return 48 / segments(m);
}

// OPMODE fields: X = [1:0], Y = [3:2], Z = [6:4]. Combine one of each with `|`.
namespace opmode {
inline constexpr uint8_t x_0 = 0, x_m = 1, x_p = 2, x_ab = 3;
inline constexpr uint8_t y_0 = 0 << 2, y_m = 1 << 2, y_ones = 2 << 2, y_c = 3 << 2;
inline constexpr uint8_t z_0 = 0 << 4, z_pcin = 1 << 4, z_p = 2 << 4, z_c = 3 << 4;
inline constexpr uint8_t z_p_macc_ext = 4 << 4; // P, only with X=0, Y=ones (MACC extend)
inline constexpr uint8_t z_pcin_shr17 = 5 << 4, z_p_shr17 = 6 << 4;
inline constexpr uint8_t m = x_m | y_m; // the multiplier uses both X and Y
} // namespace opmode

// ALUMODE values. The logic functions listed are with Y = 0; with Y = all ones (OPMODE[3:2] =
// 10) each gives its partner: XOR<->XNOR, AND->OR, AND NOT Z->OR NOT Z, NAND->NOR,
// NOT X OR Z->NOT X AND Z.
namespace alumode {
inline constexpr uint8_t add = 0x0;            // Z + X + Y + CIN
inline constexpr uint8_t minus_z_minus1 = 0x1; // -Z + (X + Y + CIN) - 1
inline constexpr uint8_t not_sum = 0x2;        // NOT(Z + X + Y + CIN)
inline constexpr uint8_t subtract = 0x3;       // Z - (X + Y + CIN)
inline constexpr uint8_t x_xor_z = 0x4, x_xnor_z = 0x5, x_xnor_z_b = 0x6, x_xor_z_b = 0x7;
inline constexpr uint8_t x_and_z = 0xC, x_and_not_z = 0xD, x_nand_z = 0xE, not_x_or_z = 0xF;
} // namespace alumode

// INMODE bits (pre-adder and A/B register selection).
namespace inmode {
inline constexpr uint8_t a1 = 1 << 0;     // multiplier A from A1 instead of A2 (timing only)
inline constexpr uint8_t a_zero = 1 << 1; // A into the pre-adder forced to 0
inline constexpr uint8_t d_en = 1 << 2;   // D into the pre-adder (else 0)
inline constexpr uint8_t sub = 1 << 3;    // pre-adder D - A (else D + A)
inline constexpr uint8_t b1 = 1 << 4;     // multiplier B from B1 instead of B2 (timing only)
} // namespace inmode

// CARRYINSEL values.
namespace carryinsel {
inline constexpr uint8_t carryin = 0, not_pcin47 = 1, carrycascin = 2, pcin47 = 3;
inline constexpr uint8_t carrycascout = 4, not_p47 = 5, round_ab = 6, p47 = 7;
} // namespace carryinsel

// Static attributes of one slice (the HDL generics).
struct attributes {
    bool use_dport = false; // USE_DPORT: pre-adder D +/- A in front of the multiplier
    bool use_mult = true;   // USE_MULT = MULTIPLY (false: NONE)
    simd_mode use_simd = simd_mode::one48;
    // Pipeline registers: AREG/BREG 0..2, the others 0..1.
    unsigned areg = 1, breg = 1, creg = 1, dreg = 1, adreg = 1, mreg = 1, preg = 1;
    bool use_pattern_detect = false;
    uint64_t pattern = 0;
    uint64_t mask = 0x3fffffffffff; // 1 = bit ignored (UG369 default)
    bool sel_pattern_c = false;     // SEL_PATTERN = C (else the PATTERN attribute)
    bool sel_mask_c = false;        // SEL_MASK = C (else the MASK attribute)

    // Throws `illegal` for out-of-range registers or SIMD with the multiplier.
    void validate() const;
    // Cycles from presenting the inputs to the result at P (timing-facts.md, DSP48E1 "latency
    // from registers"): the slower of the multiplier path (A/B or D/AD registers + MREG) and the
    // C register, plus PREG. Without the multiplier: A/B or C register + PREG.
    unsigned latency() const;
};

// One operation's ports and controls.
struct inputs {
    uint32_t a = 0;    // A[29:0]; A[24:0] to the multiplier/pre-adder, all 30 bits in A:B
    uint32_t b = 0;    // B[17:0]
    uint64_t c = 0;    // C[47:0]
    uint32_t d = 0;    // D[24:0]
    uint64_t pcin = 0; // PCIN[47:0], the upstream slice's PCOUT
    uint8_t opmode = 0;
    uint8_t alumode = 0;
    uint8_t inmode = 0;
    uint8_t carryinsel = 0;
    bool carryin = false;
    bool carrycascin = false;
};

struct outputs {
    uint64_t p = 0;             // P[47:0] (= PCOUT)
    uint8_t carryout = 0;       // CARRYOUT[3:0]; bits outside carryout_valid read 0
    uint8_t carryout_valid = 0; // ONE48: bit 3; TWO24: bits 3, 1; FOUR12: all; none with the
                                // multiplier or a logic function (UG369: not defined there)
    bool carrycascout = false;
    bool multsignout = false;
    bool patterndetect = false;
    bool patternbdetect = false;
    bool overflow = false; // pattern-detector overflow/underflow (need PREG = 1)
    bool underflow = false;

    int64_t p_signed() const { return sext(p, 48); }
    // SIMD segment `i` of P (0 = least significant), unsigned.
    uint64_t segment(simd_mode m, unsigned i) const {
        const unsigned w = segment_width(m);
        return (p >> (i * w)) & ((uint64_t{1} << w) - 1);
    }
    // Carry-out of SIMD segment `i` (CARRYOUT[3] for ONE48; [1], [3] for TWO24).
    bool segment_carry(simd_mode m, unsigned i) const {
        const unsigned bit = (i + 1) * (4 / segments(m)) - 1;
        return (carryout >> bit) & 1;
    }
};

class slice {
  public:
    explicit slice(const attributes& attr = {});

    // Computes one operation and loads the output registers (P, CARRYCASCOUT and the pattern
    // history), which later operations see as feedback. Throws `illegal` for combinations
    // UG369 leaves undefined (X and Y not both M, P feedback without PREG, Z = 111, ...).
    outputs eval(const inputs& in);

    // The output registers as the last operation left them.
    const outputs& p_reg() const { return p_; }
    // RSTP/RSTALLCARRYIN: clears P, CARRYCASCOUT and the pattern history.
    void reset();
    const attributes& attr() const { return attr_; }

  private:
    attributes attr_;
    outputs p_;
};

} // namespace lnt::models::dsp48e1
