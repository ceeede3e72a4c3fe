#include "models/dsp48e1/dsp48e1.hpp"

#include <algorithm>
#include <string>

namespace lnt::models::dsp48e1 {
namespace {

constexpr uint64_t mask(unsigned width) {
    return (uint64_t{1} << width) - 1;
}

std::string hex(unsigned v) {
    static const char* digits = "0123456789abcdef";
    std::string s = "0x";
    s += digits[(v >> 4) & 0xF];
    s += digits[v & 0xF];
    return s;
}

} // namespace

void attributes::validate() const {
    if (areg > 2 || breg > 2) throw illegal("DSP48E1: AREG and BREG must be 0, 1 or 2");
    if (creg > 1 || dreg > 1 || adreg > 1 || mreg > 1 || preg > 1)
        throw illegal("DSP48E1: CREG, DREG, ADREG, MREG and PREG must be 0 or 1");
    if (use_simd != simd_mode::one48 && use_mult)
        throw illegal("DSP48E1: USE_SIMD TWO24/FOUR12 requires USE_MULT = NONE");
    if (use_dport && !use_mult) throw illegal("DSP48E1: USE_DPORT requires the multiplier");
}

unsigned attributes::latency() const {
    const unsigned ab = std::max(areg, breg);
    if (!use_mult) return std::max(ab, creg) + preg;
    const unsigned pre = use_dport ? std::max(ab, dreg) + adreg : ab;
    return std::max(pre + mreg, creg) + preg;
}

slice::slice(const attributes& attr) : attr_(attr) {
    attr_.validate();
}

void slice::reset() {
    p_ = outputs{};
}

outputs slice::eval(const inputs& in) {
    const unsigned xs = in.opmode & 3, ys = (in.opmode >> 2) & 3, zs = (in.opmode >> 4) & 7;
    const uint8_t alu = in.alumode & 0xF;
    const bool logic = (alu & 0x4) != 0;
    const bool mult = xs == 1 || ys == 1;

    // UG369's illegal selections.
    if (in.opmode > 0x7F) throw illegal("DSP48E1: OPMODE is 7 bits, got " + hex(in.opmode));
    if (mult && !(xs == 1 && ys == 1))
        throw illegal("DSP48E1: OPMODE " + hex(in.opmode) + ": X and Y must both select M");
    if (mult && !attr_.use_mult)
        throw illegal("DSP48E1: OPMODE selects M but the multiplier is not in use");
    if (zs == 7) throw illegal("DSP48E1: OPMODE " + hex(in.opmode) + ": Z = 111 is illegal");
    if (zs == 4 && (in.opmode & 0xF) != 0x8)
        throw illegal("DSP48E1: OPMODE Z = 100 (MACC extend) requires OPMODE[3:0] = 1000");
    const bool feeds_p = xs == 2 || zs == 2 || zs == 4 || zs == 6 ||
                         in.carryinsel == carryinsel::carrycascout ||
                         in.carryinsel == carryinsel::not_p47 || in.carryinsel == carryinsel::p47;
    if (feeds_p && attr_.preg == 0)
        throw illegal("DSP48E1: OPMODE/CARRYINSEL feed P back, which requires PREG = 1");
    if ((alu & 0xC) == 0x8)
        throw illegal("DSP48E1: ALUMODE " + hex(alu) + " is not a defined function");
    if (logic && (ys == 1 || ys == 3))
        throw illegal("DSP48E1: logic functions need OPMODE[3:2] = 00 or 10");
    if (in.carryinsel > 7) throw illegal("DSP48E1: CARRYINSEL is 3 bits");

    // Pre-adder and multiplier: AD = (D or 0) +/- (A[24:0] or 0), 25 bits, times B.
    const uint64_t a25 = (in.inmode & inmode::a_zero) ? 0 : in.a & mask(25);
    uint64_t a_mult = in.a & mask(25);
    if (attr_.use_dport) {
        const uint64_t d = (in.inmode & inmode::d_en) ? in.d & mask(25) : 0;
        a_mult = ((in.inmode & inmode::sub) ? d - a25 : d + a25) & mask(25);
    }
    const int64_t product = sext(a_mult, 25) * sext(in.b, 18); // fits in 43 bits
    const uint64_t m = bits(product, 48);
    const uint64_t p_prev = p_.p;

    const uint64_t ab = ((uint64_t{in.a & mask(30)} << 18) | (in.b & mask(18))) & mask48;
    const uint64_t c = in.c & mask48;
    const uint64_t pcin = in.pcin & mask48;
    // The multiplier's two partial products add up to M; X carries it all, Y nothing.
    const uint64_t x = xs == 0 ? 0 : xs == 1 ? m : xs == 2 ? p_prev : ab;
    const uint64_t y = ys == 3 ? c : ys == 2 ? mask48 : 0;
    uint64_t z = 0;
    switch (zs) {
    case 1:
        z = pcin;
        break;
    case 2:
    case 4:
        z = p_prev;
        break;
    case 3:
        z = c;
        break;
    case 5:
        z = bits(sext(pcin, 48) >> 17, 48);
        break;
    case 6:
        z = bits(sext(p_prev, 48) >> 17, 48);
        break;
    default:
        break;
    }

    uint64_t cin = 0;
    switch (in.carryinsel) {
    case carryinsel::carryin:
        cin = in.carryin;
        break;
    case carryinsel::not_pcin47:
        cin = !((pcin >> 47) & 1);
        break;
    case carryinsel::carrycascin:
        cin = in.carrycascin;
        break;
    case carryinsel::pcin47:
        cin = (pcin >> 47) & 1;
        break;
    case carryinsel::carrycascout:
        cin = p_.carrycascout;
        break;
    case carryinsel::not_p47:
        cin = !((p_prev >> 47) & 1);
        break;
    case carryinsel::round_ab:
        cin = ((a_mult >> 24) & 1) == ((in.b >> 17) & 1);
        break;
    case carryinsel::p47:
        cin = (p_prev >> 47) & 1;
        break;
    default:
        break;
    }

    outputs out;
    const uint64_t zz = (alu & 0x1) ? ~z & mask48 : z; // ALUMODE[0] inverts Z
    if (logic) {
        // Bitwise: XOR of X, Y, Z, or (ALUMODE[3]) their majority, which with Y = 0 is AND
        // and with Y = ones is OR; ALUMODE[1] inverts the result. No carry.
        const uint64_t r = (alu & 0x8) ? (x & y) | (x & zz) | (y & zz) : x ^ y ^ zz;
        out.p = ((alu & 0x2) ? ~r : r) & mask48;
    } else {
        // Z' + X + Y + CIN in each SIMD segment; the carry chain breaks at segment edges and
        // CIN enters the lowest one. ALUMODE[1] inverts the sum (NOT, and with ALUMODE[0] the
        // subtraction Z - (X+Y+CIN) = NOT(NOT Z + X + Y + CIN)).
        const simd_mode sm = attr_.use_simd;
        const unsigned w = segment_width(sm), n = segments(sm), step = 4 / n;
        uint64_t sum = 0;
        uint8_t carries = 0;
        for (unsigned s = 0; s < n; ++s) {
            const unsigned lo = s * w;
            const uint64_t t = ((zz >> lo) & mask(w)) + ((x >> lo) & mask(w)) +
                               ((y >> lo) & mask(w)) + (s == 0 ? cin : 0);
            sum |= (t & mask(w)) << lo;
            carries |= static_cast<uint8_t>(((t >> w) & 1) << ((s + 1) * step - 1));
        }
        out.p = ((alu & 0x2) ? ~sum : sum) & mask48;
        out.carrycascout = (carries >> 3) & 1;
        if (!mult) {
            out.carryout_valid = sm == simd_mode::one48 ? 0x8 : sm == simd_mode::two24 ? 0xA : 0xF;
            // Subtraction reports NOT borrow.
            out.carryout = (alu == alumode::subtract ? ~carries : carries) & out.carryout_valid;
        }
    }
    out.multsignout = (m >> 42) & 1;

    if (attr_.use_pattern_detect) {
        const uint64_t pattern = (attr_.sel_pattern_c ? c : attr_.pattern) & mask48;
        const uint64_t care = ~(attr_.sel_mask_c ? c : attr_.mask) & mask48;
        out.patterndetect = ((out.p ^ pattern) & care) == 0;
        out.patternbdetect = ((out.p ^ ~pattern) & care) == 0;
        if (attr_.preg) {
            // Leaving an all-match (or all-mismatch) state to neither: over- or underflow.
            const bool neither = !out.patterndetect && !out.patternbdetect;
            out.overflow = p_.patterndetect && neither;
            out.underflow = p_.patternbdetect && neither;
        }
    }
    p_ = out;
    return out;
}

} // namespace lnt::models::dsp48e1
