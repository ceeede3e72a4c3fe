#include "models/dsp48e1/dsp48e1.hpp"

#include <algorithm>
#include <string>

namespace lnt::models::dsp48e1 {
namespace {

constexpr uint64_t mask(unsigned width) {
    return (uint64_t{1} << width) - 1;
}

std::string binary(unsigned v, unsigned width) {
    std::string s;
    for (unsigned i = width; i-- > 0;) s += ((v >> i) & 1) ? '1' : '0';
    return s;
}

std::string op_text(uint8_t op) {
    return "OPMODE " + binary(op, 7);
}

void range(unsigned v, unsigned hi, const char* name) {
    if (v > hi)
        throw illegal(std::string("DSP48E1: ") + name + " must be 0.." + std::to_string(hi) +
                      ", got " + std::to_string(v));
}

void width(unsigned v, unsigned w, const char* name) {
    if (v > mask(w))
        throw illegal(std::string("DSP48E1: ") + name + " is " + std::to_string(w) + " bits, got " +
                      std::to_string(v));
}

} // namespace

void attributes::validate() const {
    range(areg, 2, "AREG");
    range(breg, 2, "BREG");
    range(creg, 1, "CREG");
    range(dreg, 1, "DREG");
    range(adreg, 1, "ADREG");
    range(mreg, 1, "MREG");
    range(preg, 1, "PREG");
    range(inmodereg, 1, "INMODEREG");
    range(opmodereg, 1, "OPMODEREG");
    range(alumodereg, 1, "ALUMODEREG");
    range(carryinreg, 1, "CARRYINREG");
    range(carryinselreg, 1, "CARRYINSELREG");
    // ACOUT/BCOUT come from the last register, or from the first of two.
    const auto casc = [](unsigned reg, unsigned cascreg, const char* what) {
        if (reg == 2 ? (cascreg != 1 && cascreg != 2) : cascreg != reg)
            throw illegal(std::string("DSP48E1: ") + what);
    };
    casc(areg, acascreg, "ACASCREG must equal AREG for AREG = 0 or 1, and be 1 or 2 for AREG = 2");
    casc(breg, bcascreg, "BCASCREG must equal BREG for BREG = 0 or 1, and be 1 or 2 for BREG = 2");
    if (use_simd != simd_mode::one48 && use_mult != mult_usage::none)
        throw illegal("DSP48E1: USE_SIMD = TWO24/FOUR12 requires USE_MULT = NONE");
    if (use_mult == mult_usage::none && mreg != 0)
        throw illegal("DSP48E1: USE_MULT = NONE requires MREG = 0 (no multiplier to register)");
    if (use_dport && use_mult == mult_usage::none)
        throw illegal("DSP48E1: USE_DPORT = TRUE requires the multiplier (USE_MULT = MULTIPLY or "
                      "DYNAMIC)");
    if (autoreset_patdet != autoreset::no_reset && (!use_pattern_detect || preg == 0))
        throw illegal(
            "DSP48E1: AUTORESET_PATDET requires USE_PATTERN_DETECT = PATDET and PREG = 1");
    if (pattern > mask48 || mask > mask48) throw illegal("DSP48E1: PATTERN and MASK are 48 bits");
}

unsigned attributes::latency(path p) const {
    const unsigned ad = use_dport ? adreg : 0;
    switch (p) {
    case path::a_mult:
        return areg + ad + mreg + preg;
    case path::a1_mult:
        return std::min(areg, 1u) + ad + mreg + preg;
    case path::a_concat:
        return areg + preg;
    case path::b_mult:
        return breg + mreg + preg;
    case path::b1_mult:
        return std::min(breg, 1u) + mreg + preg;
    case path::b_concat:
        return breg + preg;
    case path::c:
        return creg + preg;
    case path::d:
        return dreg + adreg + mreg + preg;
    case path::inmode:
        return inmodereg + ad + mreg + preg;
    case path::inmode_b:
        return inmodereg + mreg + preg;
    case path::opmode:
        return opmodereg + preg;
    case path::alumode:
        return alumodereg + preg;
    case path::carryinsel:
        return carryinselreg + preg;
    case path::carryin:
        return carryinreg + preg;
    case path::cascade:
        break;
    }
    return preg;
}

unsigned attributes::latency() const {
    unsigned l = 0;
    for (path p :
         {path::a_mult, path::a_concat, path::b_mult, path::b_concat, path::c, path::inmode,
          path::opmode, path::alumode, path::carryinsel, path::carryin, path::cascade})
        l = std::max(l, latency(p));
    return use_dport ? std::max(l, latency(path::d)) : l;
}

struct slice::stage {
    uint32_t a_src = 0, b_src = 0; // A or ACIN, B or BCIN
    uint32_t a1 = 0, a2 = 0, b1 = 0, b2 = 0, d = 0;
    uint64_t c = 0;
    uint8_t inmode = 0, opmode = 0, alumode = 0, carryinsel = 0;
    bool carryin = false;
    // The multiplier's inputs this cycle, and what they make.
    uint32_t ad_now = 0;
    uint64_t m_now = 0;
    bool m_now_defined = true, round_now = false;
    // M at the ALU: after MREG, or m_now.
    uint64_t m = 0;
    bool m_defined = true, round = false;
};

slice::slice(const attributes& attr) : attr_(attr) {
    attr_.validate();
    reset();
}

void slice::reset() {
    r_ = registers{};
    r_.carryout_valid = carryout_bits(attr_.use_simd);
}

slice::stage slice::front(const inputs& ports, bool transparent) const {
    width(ports.opmode, 7, "OPMODE");
    width(ports.alumode, 4, "ALUMODE");
    width(ports.inmode, 5, "INMODE");
    width(ports.carryinsel, 3, "CARRYINSEL");
    const attributes& at = attr_;
    const auto reg = [transparent](unsigned used, auto stored, auto now) {
        return used && !transparent ? stored : now;
    };
    stage s;
    s.a_src = (at.a_input == input_source::cascade ? ports.acin : ports.a) & mask(30);
    s.b_src = (at.b_input == input_source::cascade ? ports.bcin : ports.b) & mask(18);
    s.a1 = reg(at.areg, r_.a1, s.a_src);
    s.a2 = reg(at.areg, r_.a2, s.a_src);
    s.b1 = reg(at.breg, r_.b1, s.b_src);
    s.b2 = reg(at.breg, r_.b2, s.b_src);
    s.c = reg(at.creg, r_.c, ports.c & mask48);
    s.d = reg(at.dreg, r_.d, static_cast<uint32_t>(ports.d & mask(25)));
    s.inmode = reg(at.inmodereg, r_.inmode, ports.inmode);
    s.opmode = reg(at.opmodereg, r_.opmode, ports.opmode);
    s.alumode = reg(at.alumodereg, r_.alumode, ports.alumode);
    s.carryinsel = reg(at.carryinselreg, r_.carryinsel, ports.carryinsel);
    s.carryin = reg(at.carryinreg, r_.carryin, ports.carryin);

    // INMODE[1] zeroes the multiplier's A with or without the D port; [3:2] need the D port.
    const uint64_t a_sel = ((s.inmode & inmode::a1) ? s.a1 : s.a2) & mask(25);
    const uint64_t a_gated = (s.inmode & inmode::a_zero) ? 0 : a_sel;
    const uint64_t d_gated = (s.inmode & inmode::d_en) ? s.d : 0;
    s.ad_now = static_cast<uint32_t>(
        ((s.inmode & inmode::sub) ? d_gated - a_gated : d_gated + a_gated) & mask(25));
    const uint64_t a_mult = at.use_dport ? reg(at.adreg, r_.ad, s.ad_now) : a_gated;
    const uint64_t b_mult = (s.inmode & inmode::b1) ? s.b1 : s.b2;
    // 25 x 18 signed fits in 43 bits; without a multiplier M is 0 (Xilinx's unisim model).
    s.m_now = at.multiplier() ? bits(sext(a_mult, 25) * sext(b_mult, 18), 48) : 0;
    // Xilinx's and yosys's simulation models both make M unknown while the CARRYINSEL port
    // reads 010, whichever operation it belongs to.
    s.m_now_defined = ports.carryinsel != carryinsel::carrycascin;
    s.round_now = ((a_mult >> 24) & 1) == ((b_mult >> 17) & 1);
    s.m = reg(at.mreg, r_.m, s.m_now);
    s.m_defined = reg(at.mreg, r_.m_defined, s.m_now_defined);
    s.round = reg(at.mreg, r_.round, s.round_now);
    return s;
}

slice::fault slice::diagnose(uint8_t op, uint8_t alu, uint8_t inm, uint8_t cis,
                             bool m_defined) const {
    const attributes& at = attr_;
    const unsigned xs = op & 3, ys = (op >> 2) & 3, zs = (op >> 4) & 7;
    const bool logic = (alu & 0x4) != 0;
    const bool multiply = xs == 1 || ys == 1;

    // UG369's illegal and undefined selections, and where the two simulation models disagree.
    // The first that applies is reported.
    if (multiply && !(xs == 1 && ys == 1)) return fault::multiply_not_xy;
    if (multiply && !at.multiplier()) return fault::multiply_without_multiplier;
    if (multiply && cis == carryinsel::carrycascin) return fault::multiply_carrycascin;
    if (multiply && !m_defined) return fault::multiply_m_undefined;
    if (xs == 3 && at.use_mult == mult_usage::multiply &&
        ((at.areg == 0 && at.breg == 0 && (at.mreg == 0 || at.preg == 0)) ||
         (at.mreg == 0 && at.preg == 0)))
        return fault::ab_needs_registers;
    if (zs == 7) return fault::z_111;
    if (zs == 4 && (op & 0xF) != 0x8) return fault::macc_extend_opmode;
    if (at.preg == 0 && (xs == 2 || zs == 2 || zs == 4 || zs == 6)) return fault::p_feedback_preg;
    if (at.preg == 0 &&
        (cis == carryinsel::carrycascout || cis == carryinsel::not_p47 || cis == carryinsel::p47))
        return fault::carryinsel_feedback_preg;
    if ((alu & 0xC) == 0x8) return fault::alumode_undefined;
    if (logic && (ys == 1 || ys == 3)) return fault::logic_y;
    if (logic && zs == 4) return fault::logic_macc_extend;
    // The simulation models disagree here (A versus the unloaded A1/B1 register).
    if ((inm & inmode::a1) && at.areg == 0) return fault::a1_without_areg;
    if ((inm & inmode::b1) && at.breg == 0) return fault::b1_without_breg;
    return fault::none;
}

std::string slice::message(fault f, uint8_t op, uint8_t alu, uint8_t cis) {
    std::string why;
    switch (f) {
    case fault::none:
        return {};
    case fault::multiply_not_xy:
        why = "X and Y must both select M (OPMODE[3:0] = 0101) to use the multiplier";
        break;
    case fault::multiply_without_multiplier:
        why = "selects the multiplier but USE_MULT = NONE";
        break;
    case fault::multiply_carrycascin:
        why = "a multiply with CARRYINSEL = 010 (CARRYCASCIN) is undefined";
        break;
    case fault::multiply_m_undefined:
        why = "multiplies an M register loaded while CARRYINSEL was 010 (CARRYCASCIN), which "
              "leaves M undefined";
        break;
    case fault::ab_needs_registers:
        why = "X = A:B with USE_MULT = MULTIPLY needs AREG/BREG and MREG/PREG registers "
              "(use USE_MULT = DYNAMIC or NONE)";
        break;
    case fault::z_111:
        why = "Z = 111 is undefined";
        break;
    case fault::macc_extend_opmode:
        why = "Z = 100 (MACC extend) requires OPMODE[3:0] = 1000";
        break;
    case fault::p_feedback_preg:
        why = "feeds P back, which requires PREG = 1";
        break;
    case fault::carryinsel_feedback_preg:
        why = "CARRYINSEL = " + binary(cis, 3) + " feeds P back, which requires PREG = 1";
        break;
    case fault::alumode_undefined:
        why = "ALUMODE = " + binary(alu, 4) + " is undefined";
        break;
    case fault::logic_y:
        why = "ALUMODE = " + binary(alu, 4) + " (logic) requires OPMODE[3:2] = 00 or 10";
        break;
    case fault::logic_macc_extend:
        why = "MACC extend with a logic ALUMODE is undefined";
        break;
    case fault::a1_without_areg:
        why = "INMODE[0] = 1 selects A1, which requires AREG = 1 or 2";
        break;
    case fault::b1_without_breg:
        why = "INMODE[4] = 1 selects B1, which requires BREG = 1 or 2";
        break;
    }
    return "DSP48E1: " + op_text(op) + ": " + why;
}

std::string slice::reason(const stage& s) const {
    return message(diagnose(s.opmode, s.alumode, s.inmode, s.carryinsel, s.m_defined), s.opmode,
                   s.alumode, s.carryinsel);
}

outputs slice::alu(const stage& s, const inputs& ports) const {
    // The message only when it is thrown: the verdict is a code.
    if (const fault f = diagnose(s.opmode, s.alumode, s.inmode, s.carryinsel, s.m_defined);
        f != fault::none)
        throw illegal(message(f, s.opmode, s.alumode, s.carryinsel));
    const attributes& at = attr_;
    const uint8_t op = s.opmode;
    const unsigned xs = op & 3, ys = (op >> 2) & 3, zs = (op >> 4) & 7;
    const uint8_t alu = s.alumode, cis = s.carryinsel;
    const bool logic = (alu & 0x4) != 0;
    const bool multiply = xs == 1 || ys == 1;

    const uint64_t ab = ((uint64_t{s.a2} << 18) | s.b2) & mask48;
    const uint64_t pcin = ports.pcin & mask48;
    // The multiplier's two partial products add up to M; X carries it all, Y nothing.
    const uint64_t x = xs == 0 ? 0 : xs == 1 ? s.m : xs == 2 ? r_.p : ab;
    uint64_t y = 0;
    if (ys == 3)
        y = s.c;
    else if (ys == 2)
        y = (zs == 4 && !ports.multsignin) ? 0 : mask48; // MACC extend: MULTSIGNIN
    uint64_t z = 0;
    switch (zs) {
    case 1:
        z = pcin;
        break;
    case 2:
    case 4:
        z = r_.p;
        break;
    case 3:
        z = s.c;
        break;
    case 5:
        z = bits(sext(pcin, 48) >> 17, 48);
        break;
    case 6:
        z = bits(sext(r_.p, 48) >> 17, 48);
        break;
    default:
        break;
    }

    uint64_t cin = 0;
    switch (cis) {
    case carryinsel::carryin:
        cin = s.carryin;
        break;
    case carryinsel::not_pcin47:
        cin = !((pcin >> 47) & 1);
        break;
    case carryinsel::carrycascin:
        cin = ports.carrycascin;
        break;
    case carryinsel::pcin47:
        cin = (pcin >> 47) & 1;
        break;
    case carryinsel::carrycascout:
        cin = r_.carrycascout;
        break;
    case carryinsel::not_p47:
        cin = !((r_.p >> 47) & 1);
        break;
    case carryinsel::round_ab:
        cin = s.round;
        break;
    default:
        cin = (r_.p >> 47) & 1;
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
        const simd_mode sm = at.use_simd;
        const unsigned w = segment_width(sm), n = segments(sm), step = 4 / n;
        uint64_t sum = 0;
        uint8_t carries = 0;
        for (unsigned seg = 0; seg < n; ++seg) {
            const unsigned lo = seg * w;
            const uint64_t t = ((zz >> lo) & mask(w)) + ((x >> lo) & mask(w)) +
                               ((y >> lo) & mask(w)) + (seg == 0 ? cin : 0);
            sum |= (t & mask(w)) << lo;
            carries |= static_cast<uint8_t>(((t >> w) & 1) << ((seg + 1) * step - 1));
        }
        out.p = ((alu & 0x2) ? ~sum : sum) & mask48;
        out.carrycascout = (carries >> 3) & 1;
        if (!multiply) {
            out.carryout_valid = carryout_bits(sm);
            // Subtraction reports NOT borrow.
            out.carryout = (alu == alumode::subtract ? ~carries : carries) & out.carryout_valid;
        }
    }
    // MACC extend passes the upstream sign on; otherwise the sign of M (unisim).
    out.multsignout = zs == 4 ? ports.multsignin : (s.m >> 47) & 1;
    out.multsignout_valid =
        zs == 4 || (at.multiplier() && s.m_defined && cis != carryinsel::carrycascin);

    if (at.use_pattern_detect) {
        const uint64_t pattern = at.sel_pattern_c ? s.c : at.pattern;
        uint64_t ignore = at.mask;
        switch (at.sel_mask) {
        case mask_source::c:
            ignore = s.c;
            break;
        case mask_source::rounding1:
            ignore = (~s.c << 1) & mask48;
            break;
        case mask_source::rounding2:
            ignore = (~s.c << 2) & mask48;
            break;
        case mask_source::mask:
            break;
        }
        const uint64_t care = ~ignore & mask48;
        out.patterndetect = ((out.p ^ pattern) & care) == 0;
        out.patternbdetect = ((out.p ^ ~pattern) & care) == 0;
    } else {
        // Nothing to compare: both detectors read 1 (both simulation models).
        out.patterndetect = out.patternbdetect = true;
    }
    return out;
}

bool slice::autoreset_due() const {
    // AUTORESET_PATDET clears the P stage on the edge after a match (or after a match ends).
    return (attr_.autoreset_patdet == autoreset::reset_match && r_.pd) ||
           (attr_.autoreset_patdet == autoreset::reset_not_match && r_.pd_past && !r_.pd);
}

void slice::load_p(registers& r, const outputs& o, bool load, bool clear) const {
    if (clear) {
        r.p = 0;
        r.carryout = 0;
        r.carryout_valid = carryout_bits(attr_.use_simd);
        r.carrycascout = r.multsignout = false;
        r.multsignout_valid = true;
        r.pd = r.pbd = r.pd_past = r.pbd_past = false;
    } else if (load) {
        r.p = o.p;
        r.carryout = o.carryout;
        r.carryout_valid = o.carryout_valid;
        r.carrycascout = o.carrycascout;
        r.multsignout = o.multsignout;
        r.multsignout_valid = o.multsignout_valid;
        r.pd_past = r.pd;
        r.pbd_past = r.pbd;
        r.pd = o.patterndetect;
        r.pbd = o.patternbdetect;
    }
}

outputs slice::from_p(const registers& r) const {
    outputs o;
    o.p = r.p;
    o.carryout = r.carryout;
    o.carryout_valid = r.carryout_valid;
    o.carrycascout = r.carrycascout;
    o.multsignout = r.multsignout;
    o.multsignout_valid = r.multsignout_valid;
    o.patterndetect = r.pd;
    o.patternbdetect = r.pbd;
    // Leaving an all-match (or all-mismatch) state to neither.
    o.overflow = r.pd_past && !r.pd && !r.pbd;
    o.underflow = r.pbd_past && !r.pd && !r.pbd;
    return o;
}

outputs slice::p_reg() const {
    return from_p(r_);
}

outputs slice::out() const {
    const attributes& at = attr_;
    outputs o = at.preg ? from_p(r_) : alu(front(in, false), in);
    const uint32_t a_src = (at.a_input == input_source::cascade ? in.acin : in.a) & mask(30);
    const uint32_t b_src = (at.b_input == input_source::cascade ? in.bcin : in.b) & mask(18);
    o.acout = at.areg == 0 ? a_src : (at.areg == 2 && at.acascreg == 1) ? r_.a1 : r_.a2;
    o.bcout = at.breg == 0 ? b_src : (at.breg == 2 && at.bcascreg == 1) ? r_.b1 : r_.b2;
    return o;
}

void slice::clock() {
    const attributes& at = attr_;
    const stage s = front(in, false);
    const outputs o = alu(s, in); // throws before any register changes
    registers n = r_;
    if (at.areg) {
        if (rst.a) {
            n.a1 = n.a2 = 0;
        } else {
            if (ce.a1) n.a1 = s.a_src;
            if (ce.a2) n.a2 = at.areg == 2 ? r_.a1 : s.a_src;
        }
    }
    if (at.breg) {
        if (rst.b) {
            n.b1 = n.b2 = 0;
        } else {
            if (ce.b1) n.b1 = s.b_src;
            if (ce.b2) n.b2 = at.breg == 2 ? r_.b1 : s.b_src;
        }
    }
    if (at.creg) n.c = rst.c ? 0 : ce.c ? in.c & mask48 : r_.c;
    if (at.dreg) n.d = rst.d ? 0 : ce.d ? static_cast<uint32_t>(in.d & mask(25)) : r_.d;
    if (at.adreg) n.ad = rst.d ? 0 : ce.ad ? s.ad_now : r_.ad;
    if (at.mreg) {
        if (rst.m) {
            n.m = 0;
            n.m_defined = true;
        } else if (ce.m) {
            n.m = s.m_now;
            n.m_defined = s.m_now_defined;
        }
        n.round = rst.allcarryin ? false : ce.m ? s.round_now : r_.round;
    }
    if (at.inmodereg) n.inmode = rst.inmode ? 0 : ce.inmode ? in.inmode : r_.inmode;
    if (at.opmodereg) n.opmode = rst.ctrl ? 0 : ce.ctrl ? in.opmode : r_.opmode;
    if (at.carryinselreg) n.carryinsel = rst.ctrl ? 0 : ce.ctrl ? in.carryinsel : r_.carryinsel;
    if (at.alumodereg) n.alumode = rst.alumode ? 0 : ce.alumode ? in.alumode : r_.alumode;
    if (at.carryinreg) n.carryin = rst.allcarryin ? false : ce.carryin ? in.carryin : r_.carryin;
    if (at.preg) {
        load_p(n, o, ce.p, rst.p || autoreset_due());
    }
    r_ = n;
}

std::string slice::check(const inputs& op) const {
    try {
        return reason(front(op, true));
    } catch (const illegal& e) { // a control wider than its port
        return e.what();
    }
}

outputs slice::eval(const inputs& op) {
    const attributes& at = attr_;
    const stage s = front(op, true);
    outputs o = alu(s, op);
    if (at.preg) {
        load_p(r_, o, true, autoreset_due());
        o = from_p(r_);
    }
    o.acout = s.a_src;
    o.bcout = s.b_src;
    return o;
}

} // namespace lnt::models::dsp48e1
