#include "models/dsp48e1/dsp48e1.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>

// GCC's basic-block (SLP) vectorizer packs unrelated 64-bit operations of eval()'s evaluators
// (two masks, two XORs) into SSE registers and back through the stack: more instructions, not
// fewer, on the path eval() is measured by (dsp48e1_eval_bench).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-tree-slp-vectorize")
#endif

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

namespace {

// The one-byte fields of `outputs` from CARRYOUT to OVERFLOW lie side by side; the model keeps
// them as one 64-bit word with each field at its byte (little-endian), at the bit positions
// here; slice::unpack() copies the word into `outputs`. eval() is limited by the instructions it
// executes: one word is one load, store or OR where the fields would be eight. The P register
// keeps no OVERFLOW but the detectors' previous values, each one bit above its detector (so
// that one shift makes the history); p_word() makes OVERFLOW and UNDERFLOW of them.
namespace flag {
constexpr unsigned carryout = 0, carryout_valid = 8, carrycascout = 16, multsignout = 24;
constexpr unsigned multsignout_valid = 32, patterndetect = 40, patternbdetect = 48;
constexpr unsigned overflow = 56, underflow = 63; // in outputs (slice::result) only
constexpr unsigned pd_past = 41, pbd_past = 49;   // in registers::flags only
constexpr uint64_t bit(unsigned pos) {
    return uint64_t{1} << pos;
}
constexpr uint64_t detectors = bit(patterndetect) | bit(patternbdetect);
constexpr uint64_t history = detectors << 1;
static_assert((bit(pd_past) | bit(pbd_past)) == history);

inline bool get(uint64_t flags, unsigned pos) {
    return (flags >> pos) & 1;
}

// The P register's flags after loading `now` (an ALU result) over `last` (the P register's):
// the detectors of the last P become the history.
inline uint64_t load(uint64_t now, uint64_t last) {
    return now | (last & detectors) << 1;
}

// The outputs of a P register's flags: OVERFLOW (UNDERFLOW) when the detector (the complement
// detector) matched the last P and neither matches this one.
inline uint64_t p_word(uint64_t flags) {
    const uint64_t now = flags & ~history;
    const uint64_t was = (now & detectors) == 0 ? (flags & history) >> 1 : 0;
    return now | (was & bit(patterndetect)) << (overflow - patterndetect) |
           (was & bit(patternbdetect)) << (underflow - patternbdetect);
}
} // namespace flag

inline uint64_t all_if(bool b) {
    return b ? mask48 : 0;
}

// P or PCIN shifted right 17, arithmetically (Z = 101, 110).
inline uint64_t shr17(uint64_t v) {
    return bits(sext(v, 48) >> 17, 48);
}

// A24 XNOR B17 of the multiplier's inputs, the rounding carry of CARRYINSEL = 110.
inline bool round_bit(uint64_t a_mult, uint64_t b_mult) {
    return ((a_mult >> 24) & 1) == ((b_mult >> 17) & 1);
}

// The SIMD adder: Z' + X + Y + CIN in each segment of a 48-bit word, the carry chain broken at
// the segment edges, CIN into the lowest segment. Even segments (0, 2) and odd ones (1, 3) are
// added apart, so each segment's sum (at most 2 bits wider, three operands) spills into the free
// segment above it; the bit just above a segment is its carry-out, as the hardware's.
template <simd_mode SM>
struct adder {
    static constexpr unsigned n = segments(SM), w = segment_width(SM), step = 4 / n;
    static constexpr uint64_t lanes(unsigned parity) {
        uint64_t v = 0;
        for (unsigned seg = parity; seg < n; seg += 2) v |= mask(w) << (seg * w);
        return v;
    }
    static constexpr uint64_t carries_of(unsigned parity) {
        uint64_t v = 0;
        for (unsigned seg = parity; seg < n; seg += 2) v |= uint64_t{1} << ((seg + 1) * w);
        return v;
    }
    // Each segment's carry, moved down to bit seg * w, times this lands on bit 40 + its
    // CARRYOUT bit, and the top segment's also on bit 40 + 16 (CARRYCASCOUT): shifted down 40,
    // the carries are where namespace flag has them. The other partial products fall on
    // distinct bits elsewhere (no carries between them), checked below.
    static constexpr uint64_t gather() {
        uint64_t v = uint64_t{1} << (40 + flag::carrycascout - (n - 1) * w);
        for (unsigned seg = 0; seg < n; ++seg)
            v |= uint64_t{1} << (40 + (seg + 1) * step - 1 - seg * w);
        return v;
    }
    static constexpr uint64_t even = lanes(0), odd = lanes(1);
    static constexpr uint64_t carry_flags =
        uint64_t{carryout_bits(SM)} | flag::bit(flag::carrycascout);

    // The segments' carries (each at bit seg * w) as flags: CARRYOUT and CARRYCASCOUT.
    static constexpr uint64_t flags_of(uint64_t at_segments) {
        return ((at_segments * gather()) >> 40) & carry_flags;
    }
    static constexpr bool gather_works() {
        for (unsigned c = 0; c < (1u << n); ++c) {
            uint64_t at_segments = 0, want = 0;
            for (unsigned seg = 0; seg < n; ++seg)
                if ((c >> seg) & 1) {
                    at_segments |= uint64_t{1} << (seg * w);
                    want |= uint64_t{1} << ((seg + 1) * step - 1);
                }
            if ((c >> (n - 1)) & 1) want |= flag::bit(flag::carrycascout);
            if (flags_of(at_segments) != want) return false;
        }
        return true;
    }
    static_assert(gather_works());

    // The sum, and the segment carries as flags (CARRYOUT, CARRYCASCOUT). Z, usually P when
    // an operation feeds P back, goes in last: the previous P is one addition from the next.
    static uint64_t add(uint64_t zz, uint64_t x, uint64_t y, uint64_t cin, uint64_t& carries) {
        if constexpr (n == 1) {
            const uint64_t t = zz + (x + y + cin);
            // One segment: its carry is CARRYOUT[3] and CARRYCASCOUT.
            carries = (0 - ((t >> 48) & 1)) & carry_flags;
            return t & mask48;
        } else {
            const uint64_t e = (zz & even) + ((x & even) + (y & even) + cin);
            const uint64_t o = (zz & odd) + ((x & odd) + (y & odd));
            carries = flags_of(((e & carries_of(0)) | (o & carries_of(1))) >> w);
            return (e & even) | (o & odd);
        }
    }

    // The same for two operands, Z' + X + CIN (what eval()'s ordinary shapes add), in all
    // segments at once: with each segment's top bit left out no carry leaves a segment; the top
    // bits are then XORed in, and a segment's carry-out is the majority of the top bits and
    // the carry into the top bit.
    static uint64_t add(uint64_t zz, uint64_t x, uint64_t cin, uint64_t& carries) {
        if constexpr (n == 1) {
            const uint64_t t = zz + (x + cin); // at most 49 bits
            carries = (0 - (t >> 48)) & carry_flags;
            return t & mask48;
        } else {
            constexpr uint64_t top = carries_of(0) >> 1 | carries_of(1) >> 1;
            const uint64_t low = (zz & ~top) + ((x & ~top) + cin);
            const uint64_t differ = zz ^ x;
            const uint64_t out = ((zz & x) | (differ & low)) & top;
            carries = flags_of(out >> (w - 1));
            return low ^ (differ & top);
        }
    }
};

} // namespace

slice::slice(const attributes& attr) : attr_(attr) {
    attr_.validate();
    reset();
    if (attr_.a_input == input_source::cascade) a_port_ = &inputs::acin;
    if (attr_.b_input == input_source::cascade) b_port_ = &inputs::bcin;
    // The detector compares with constants unless C gives the pattern or the mask.
    detector_uses_c_ = attr_.sel_pattern_c || attr_.sel_mask != mask_source::mask;
    pattern_ = attr_.pattern;
    care_ = ~attr_.mask & mask48;
    if (!attr_.use_pattern_detect)
        after_alu_ = attr_.preg ? after_alu::load_p : after_alu::none;
    else if (attr_.preg && !detector_uses_c_ && attr_.autoreset_patdet == autoreset::no_reset)
        after_alu_ = after_alu::detect_load_p;
    else
        after_alu_ = after_alu::detect;
}

namespace {
// The P stage's flags as the power-up value, or an auto-reset, leaves them.
constexpr uint64_t p_flags_reset(simd_mode sm) {
    return uint64_t{carryout_bits(sm)} << flag::carryout_valid | flag::bit(flag::multsignout_valid);
}
} // namespace

void slice::reset() {
    r_ = registers{};
    r_.flags = p_flags_reset(attr_.use_simd);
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
    s.round_now = round_bit(a_mult, b_mult);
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

// The verdict assumes M defined (as it always is with every register transparent: a multiply
// with CARRYINSEL = 010 is rejected first); the clock() path checks its M register itself.
slice::decoded slice::decode(uint8_t op, uint8_t alu, uint8_t inm, uint8_t cis) const {
    const attributes& at = attr_;
    decoded e;
    e.key = key(op, alu, inm, cis);
    e.why = diagnose(op, alu, inm, cis, true);
    const unsigned xs = op & 3, ys = (op >> 2) & 3, zs = (op >> 4) & 7;
    const bool multiply = xs == 1 || ys == 1;
    e.reads_p = xs == 2 || zs == 2 || zs == 4;
    e.macc_extend = zs == 4;
    e.unusual = zs == 5 || zs == 6 || e.macc_extend || cis != carryinsel::carryin;
    e.logic = (alu & 0x4) != 0;
    e.majority = (alu & 0x8) != 0;
    e.a_negate = (inm & inmode::sub) ? ~uint32_t{0} : 0;
    e.z_select = static_cast<uint8_t>(zs);
    e.carryinsel = cis;
    e.carryout_valid = multiply || e.logic ? 0 : carryout_bits(at.use_simd);
    e.carry_keep = e.carryout_valid | flag::bit(flag::carrycascout);
    e.a_keep = (inm & inmode::a_zero) ? 0 : mask(25);
    e.d_keep = (inm & inmode::d_en) ? mask(25) : 0;
    // MACC extend passes the upstream sign on, valid; otherwise the sign of M (unisim), valid
    // with a multiplier whose M is defined.
    const bool multsign_valid =
        e.macc_extend || (at.multiplier() && cis != carryinsel::carrycascin);
    e.flags = uint64_t{e.carryout_valid} << flag::carryout_valid |
              (multsign_valid ? flag::bit(flag::multsignout_valid) : 0);
    // Nothing to compare: both detectors read 1 (both simulation models).
    if (!at.use_pattern_detect) e.flags |= flag::detectors;
    // Subtraction reports NOT borrow.
    if (alu == alumode::subtract) e.flags |= uint64_t{e.carryout_valid} << flag::carryout;
    // The multiplier's two partial products add up to M; X carries it all, Y nothing. Z =
    // PCIN>>17, P>>17 and MACC extend's Y are the unusual ones, done by alu() itself.
    e.x_m = all_if(xs == 1);
    e.x_p = all_if(xs == 2);
    e.x_ab = all_if(xs == 3);
    e.y_c = all_if(ys == 3);
    e.y_ones = all_if(ys == 2 && zs != 4);
    e.z_pcin = all_if(zs == 1);
    e.z_p = all_if(zs == 2 || zs == 4);
    e.z_c = all_if(zs == 3);
    e.z_invert = all_if(alu & 0x1);
    e.p_invert = all_if(alu & 0x2);
    return e;
}

// A cache entry for a tuple: out of line, the first use of a tuple or one that throws.
const slice::decoded& slice::refill(decoded& e, uint8_t op, uint8_t alu, uint8_t inm, uint8_t cis) {
    width(op, 7, "OPMODE");
    width(alu, 4, "ALUMODE");
    width(inm, 5, "INMODE");
    width(cis, 3, "CARRYINSEL");
    decoded n = decode(op, alu, inm, cis);
    if (n.why != fault::none) throw illegal(message(n.why, op, alu, cis));
    const unsigned xs = op & 3, ys = (op >> 2) & 3, zs = (op >> 4) & 7;
    evaluators found{};
    // validate() allows SIMD only without the multiplier.
    switch (attr_.use_simd) {
    case simd_mode::one48:
        if (!attr_.multiplier())
            found = evaluator_for<simd_mode::one48, multiplier::none>(n, xs, ys, zs);
        else if (attr_.use_dport)
            found = evaluator_for<simd_mode::one48, multiplier::preadder>(n, xs, ys, zs);
        else
            found = evaluator_for<simd_mode::one48, multiplier::product>(n, xs, ys, zs);
        break;
    case simd_mode::two24:
        found = evaluator_for<simd_mode::two24, multiplier::none>(n, xs, ys, zs);
        break;
    case simd_mode::four12:
        found = evaluator_for<simd_mode::four12, multiplier::none>(n, xs, ys, zs);
        break;
    }
    n.run = found.one;
    e = n;
    each_[&e - cache_] = found.each;
    return e;
}

uint64_t slice::carry_in(uint8_t cis, bool carryin, bool carrycascin, uint64_t pcin,
                         bool round) const {
    switch (cis) {
    case carryinsel::carryin:
        return carryin;
    case carryinsel::not_pcin47:
        return !((pcin >> 47) & 1);
    case carryinsel::carrycascin:
        return carrycascin;
    case carryinsel::pcin47:
        return (pcin >> 47) & 1;
    case carryinsel::carrycascout:
        return flag::get(r_.flags, flag::carrycascout);
    case carryinsel::not_p47:
        return !((r_.p >> 47) & 1);
    case carryinsel::round_ab:
        return round;
    default:
        return (r_.p >> 47) & 1;
    }
}

// The ALU and MULTSIGNOUT for a legal decoded tuple, X, Y and Z from the decoded masks or
// (Shape) fixed; the pattern detector is the caller's (detect()). Every operand is within 48
// bits, so inverting is an XOR with the all-ones mask.
template <simd_mode SM, class Shape>
inline slice::result slice::alu(const decoded& e, const operands& v) const {
    uint64_t x = 0, y = 0, z = 0;
    bool multsign = (v.m >> 47) & 1; // the sign of M (unisim)
    if constexpr (Shape::any) {
        x = (v.m & e.x_m) | (v.ab & e.x_ab);
        y = (v.c & e.y_c) | e.y_ones;
        z = (v.pcin & e.z_pcin) | (v.c & e.z_c);
        // Branches, not masks, for P: an operation that does not feed P back then need not
        // wait for the last one's P.
        if (e.reads_p) {
            x |= r_.p & e.x_p;
            z |= r_.p & e.z_p;
        }
        if (e.unusual) {
            if (e.z_select == 5) z = shr17(v.pcin);
            if (e.z_select == 6) z = shr17(r_.p);
            // MACC extend: Y is 48 copies of MULTSIGNIN, which MULTSIGNOUT passes on.
            if (e.macc_extend) {
                y = v.multsignin ? mask48 : 0;
                multsign = v.multsignin;
            }
        }
    } else {
        static_assert(Shape::x == source::zero || Shape::y == source::zero);
        const auto pick = [&](source src) -> uint64_t {
            switch (src) {
            case source::m:
                return v.m;
            case source::p:
                return r_.p;
            case source::ab:
                return v.ab;
            case source::c:
                return v.c;
            case source::pcin:
                return v.pcin;
            default:
                return 0;
            }
        };
        x = pick(Shape::x);
        y = pick(Shape::y);
        z = pick(Shape::z);
    }

    result out;
    const uint64_t zz = z ^ e.z_invert; // ALUMODE[0] inverts Z
    if (Shape::any && e.logic) {
        // Bitwise: XOR of X, Y, Z, or (ALUMODE[3]) their majority, which with Y = 0 is AND
        // and with Y = ones is OR; ALUMODE[1] inverts the result. No carry.
        const uint64_t r = e.majority ? (x & y) | (x & zz) | (y & zz) : x ^ y ^ zz;
        out.p = r ^ e.p_invert;
        out.flags = e.flags;
    } else {
        // ALUMODE[1] inverts the sum (NOT, and with ALUMODE[0] the subtraction
        // Z - (X+Y+CIN) = NOT(NOT Z + X + Y + CIN)). Subtraction reports NOT borrow;
        // CARRYOUT only where it is valid.
        uint64_t carries;
        if constexpr (Shape::any)
            out.p = adder<SM>::add(zz, x, y, v.cin, carries) ^ e.p_invert;
        else // every ordinary shape has X or Y zero
            out.p = adder<SM>::add(zz, x | y, v.cin, carries) ^ e.p_invert;
        out.flags = (carries & e.carry_keep) ^ e.flags;
    }
    out.flags |= uint64_t{multsign} << flag::multsignout;
    if (!v.m_defined && !e.macc_extend) out.flags &= ~flag::bit(flag::multsignout_valid);

    return out;
}

namespace {
// PATTERNDETECT and PATTERNBDETECT (flags): P matches the pattern where no compared bit differs,
// its complement where all do.
inline uint64_t detectors(uint64_t p, uint64_t pattern, uint64_t care) {
    const uint64_t differ = (p ^ pattern) & care;
    return uint64_t{differ == 0} << flag::patterndetect | uint64_t{differ == care}
                                                              << flag::patternbdetect;
}
} // namespace

// The detectors for P, with C for SEL_PATTERN/SEL_MASK = C.
inline uint64_t slice::detect(uint64_t p, uint64_t c) const {
    const attributes& at = attr_;
    uint64_t pattern = pattern_, care = care_;
    if (detector_uses_c_) {
        if (at.sel_pattern_c) pattern = c;
        switch (at.sel_mask) {
        case mask_source::c:
            care = ~c & mask48;
            break;
        case mask_source::rounding1:
            care = ~(~c << 1) & mask48;
            break;
        case mask_source::rounding2:
            care = ~(~c << 2) & mask48;
            break;
        case mask_source::mask:
            break;
        }
    }
    return detectors(p, pattern, care);
}

// The tuple at the ALU this cycle decoded, or `illegal` thrown for it (with its M register).
slice::decoded slice::checked(const stage& s) const {
    decoded e = decode(s.opmode, s.alumode, s.inmode, s.carryinsel);
    if (e.why == fault::none && !s.m_defined)
        e.why = diagnose(s.opmode, s.alumode, s.inmode, s.carryinsel, false);
    if (e.why != fault::none) throw illegal(message(e.why, s.opmode, s.alumode, s.carryinsel));
    return e;
}

// The ALU and the detector after the registers, for the legal tuple `e` (checked(), or eval()'s
// cache).
slice::result slice::alu(const stage& s, const inputs& ports, const decoded& e) const {
    operands v;
    v.m = s.m;
    v.ab = ((uint64_t{s.a2} << 18) | s.b2) & mask48;
    v.c = s.c;
    v.pcin = ports.pcin & mask48;
    v.cin = carry_in(s.carryinsel, s.carryin, ports.carrycascin, v.pcin, s.round);
    v.multsignin = ports.multsignin;
    v.m_defined = s.m_defined;
    using any = shape<source::any, source::any, source::any>;
    result r;
    switch (attr_.use_simd) {
    case simd_mode::one48:
        r = alu<simd_mode::one48, any>(e, v);
        break;
    case simd_mode::two24:
        r = alu<simd_mode::two24, any>(e, v);
        break;
    case simd_mode::four12:
        r = alu<simd_mode::four12, any>(e, v);
        break;
    }
    if (attr_.use_pattern_detect) r.flags |= detect(r.p, v.c);
    return r;
}

bool slice::autoreset_due() const {
    // AUTORESET_PATDET clears the P stage on the edge after a match (or after a match ends).
    const bool pd = flag::get(r_.flags, flag::patterndetect);
    const bool pd_past = flag::get(r_.flags, flag::pd_past);
    return (attr_.autoreset_patdet == autoreset::reset_match && pd) ||
           (attr_.autoreset_patdet == autoreset::reset_not_match && pd_past && !pd);
}

inline void slice::load_p(registers& r, const result& o, bool load, bool clear) const {
    if (clear) {
        r.p = 0;
        r.flags = p_flags_reset(attr_.use_simd);
    } else if (load) {
        r.p = o.p;
        r.flags = flag::load(o.flags, r.flags);
    }
}

inline outputs slice::from_p(const registers& r) const {
    outputs o;
    o.p = r.p;
    unpack(o, flag::p_word(r.flags));
    return o;
}

outputs slice::p_reg() const {
    return from_p(r_);
}

outputs slice::out() const {
    const attributes& at = attr_;
    outputs o;
    if (at.preg) {
        o = from_p(r_);
    } else {
        const stage s = front(in, false);
        const result r = alu(s, in, checked(s));
        o.p = r.p;
        unpack(o, r.flags);
    }
    const uint32_t a_src = (at.a_input == input_source::cascade ? in.acin : in.a) & mask(30);
    const uint32_t b_src = (at.b_input == input_source::cascade ? in.bcin : in.b) & mask(18);
    o.acout = at.areg == 0 ? a_src : (at.areg == 2 && at.acascreg == 1) ? r_.a1 : r_.a2;
    o.bcout = at.breg == 0 ? b_src : (at.breg == 2 && at.bcascreg == 1) ? r_.b1 : r_.b2;
    return o;
}

void slice::clock() {
    const attributes& at = attr_;
    const stage s = front(in, false);
    // The tuple from eval()'s cache, whose verdicts assume M defined, or decoded afresh. Either
    // throws for an illegal tuple, before any register changes.
    decoded fresh;
    const decoded* e = &fresh;
    if (s.m_defined) {
        const uint32_t k = key(s.opmode, s.alumode, s.inmode, s.carryinsel);
        decoded& cached = cache_[slot(k)];
        e = cached.key == k ? &cached
                            : &refill(cached, s.opmode, s.alumode, s.inmode, s.carryinsel);
    } else {
        fresh = checked(s);
    }
    const result o = alu(s, in, *e);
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

// eval() after the ALU with the pattern detector: the detectors, and with PREG = 1 the P
// stage (load_p() and from_p() in one), or its auto-reset.
slice::result slice::detected(result n, uint64_t c) {
    n.flags |= detect(n.p, c);
    if (!attr_.preg) return n;
    if (attr_.autoreset_patdet != autoreset::no_reset && autoreset_due()) return cleared();
    return loaded_detected(n);
}

// The P stage after the detectors with PREG = 1: flag::load() and flag::p_word() in one,
// knowing that n has no history.
inline slice::result slice::loaded_detected(result n) {
    const uint64_t last = r_.flags & flag::detectors;
    r_.p = n.p;
    r_.flags = n.flags | last << 1;
    // OVERFLOW (UNDERFLOW): PATTERNDETECT (PATTERNBDETECT) matched the last P, neither this one.
    const uint64_t was = (n.flags & flag::detectors) == 0 ? last : 0;
    static_assert(flag::overflow - flag::patterndetect == 16 && flag::underflow == 63);
    return {n.p, n.flags | was << 16 | (was >> flag::patternbdetect) << flag::underflow};
}

// AUTORESET_PATDET's cleared P stage, as eval() returns it.
slice::result slice::cleared() {
    load_p(r_, {}, false, true);
    return {r_.p, flag::p_word(r_.flags)};
}

// eval() for one class of slice and one shape of operation, without front(): every register
// but P transparent, so A1 = A2 = A, M is this operation's product, and the control tuple is
// decoded once (eval()'s cache). The SIMD mode (the adder's shape), the multiplier and the
// operands are template parameters, so an ordinary operation pays only for what it uses.
template <simd_mode SM, slice::multiplier Mult, class Shape, slice::after_alu After>
slice::result slice::eval_as(slice& s, const decoded& e, const inputs& op) {
    return eval_with<SM, Mult, Shape, After>(s, e, op, op.*s.a_port_, op.*s.b_port_);
}

template <simd_mode SM, slice::multiplier Mult, class Shape, slice::after_alu After>
slice::result slice::eval_with(slice& s, const decoded& e, const inputs& op, uint32_t a_in,
                               uint32_t b_in) {
    const uint32_t a = a_in & mask(30);
    const uint32_t b = b_in & mask(18);
    operands v;
    v.ab = (uint64_t{a} << 18) | b;
    v.c = op.c & mask48;
    v.pcin = op.pcin & mask48;
    v.cin = op.carryin;
    v.multsignin = op.multsignin;
    // The multiplier's A: A[24:0], zeroed by INMODE[1], or the pre-adder's D +/- that.
    uint64_t a_mult = a & e.a_keep;
    if constexpr (Mult != multiplier::none) {
        if constexpr (Mult == multiplier::preadder) {
            const uint64_t d = op.d & e.d_keep;
            // D - A as D + (NOT A + 1): no branch.
            a_mult = (d + ((a_mult ^ e.a_negate) - e.a_negate)) & mask(25);
        }
        v.m = bits(sext(a_mult, 25) * sext(b, 18), 48);
    }
    if (Shape::any && e.carryinsel != carryinsel::carryin)
        v.cin = s.carry_in(e.carryinsel, op.carryin, op.carrycascin, v.pcin, round_bit(a_mult, b));
    const result n = s.alu<SM, Shape>(e, v);
    // Without the detector both detectors read 1 after every load, so the history never
    // shows (OVERFLOW and UNDERFLOW need neither to be set): not kept.
    if constexpr (After == after_alu::load_p) {
        s.r_.p = n.p;
        s.r_.flags = n.flags;
    } else if constexpr (After == after_alu::detect_load_p) {
        return s.loaded_detected({n.p, n.flags | detectors(n.p, s.pattern_, s.care_)});
    } else if constexpr (After == after_alu::detect) {
        return s.detected(n, v.c);
    }
    return n;
}

// eval_as() for each operation of a batch: the loop around the inlined evaluator keeps the
// decoded tuple and the slice's attributes in registers.
template <simd_mode SM, slice::multiplier Mult, class Shape, slice::after_alu After>
slice::result slice::eval_each_as(slice& s, const decoded& e, const inputs& op,
                                  const ab_ports* ports, std::size_t n) {
    result r;
    for (std::size_t k = 0; k < n; ++k)
        r = eval_with<SM, Mult, Shape, After>(s, e, op, ports[k].a, ports[k].b);
    return r;
}

// A plain tuple (an addition or subtraction with CARRYIN, Y = 0 or C, Z no shift and no MACC
// extend) of one of the ordinary shapes gets that shape's evaluator, any other the general one.
template <simd_mode SM, slice::multiplier Mult>
slice::evaluators slice::evaluator_for(const decoded& e, unsigned xs, unsigned ys,
                                       unsigned zs) const {
    using S = source;
    using any = shape<S::any, S::any, S::any>;
    if (e.logic || e.unusual || ys == 2) return evaluator_of<SM, Mult, any>();
    // X and Y: 0, M (both), P, A:B; Y: C. Z: 0, PCIN, P, C.
    const unsigned xy = xs | ys << 2;
    if constexpr (Mult != multiplier::none) {
        if (xy == 0x5) {
            switch (zs) {
            case 0:
                return evaluator_of<SM, Mult, shape<S::m, S::zero, S::zero>>();
            case 1:
                return evaluator_of<SM, Mult, shape<S::m, S::zero, S::pcin>>();
            case 2:
                return evaluator_of<SM, Mult, shape<S::m, S::zero, S::p>>();
            case 3:
                return evaluator_of<SM, Mult, shape<S::m, S::zero, S::c>>();
            }
        }
    }
    if (xy == 0x3 && zs == 0) return evaluator_of<SM, Mult, shape<S::ab, S::zero, S::zero>>();
    if (xy == 0x3 && zs == 3) return evaluator_of<SM, Mult, shape<S::ab, S::zero, S::c>>();
    if (xy == 0x3 && zs == 2) return evaluator_of<SM, Mult, shape<S::ab, S::zero, S::p>>();
    if (xy == 0xC && zs == 2) return evaluator_of<SM, Mult, shape<S::zero, S::c, S::p>>();
    return evaluator_of<SM, Mult, any>();
}

// The evaluator of a shape for this slice's P stage and detector.
template <simd_mode SM, slice::multiplier Mult, class Shape>
slice::evaluators slice::evaluator_of() const {
    switch (after_alu_) {
    case after_alu::none:
        return {&eval_as<SM, Mult, Shape, after_alu::none>,
                &eval_each_as<SM, Mult, Shape, after_alu::none>};
    case after_alu::load_p:
        return {&eval_as<SM, Mult, Shape, after_alu::load_p>,
                &eval_each_as<SM, Mult, Shape, after_alu::load_p>};
    case after_alu::detect_load_p:
        return {&eval_as<SM, Mult, Shape, after_alu::detect_load_p>,
                &eval_each_as<SM, Mult, Shape, after_alu::detect_load_p>};
    case after_alu::detect:
        break;
    }
    return {&eval_as<SM, Mult, Shape, after_alu::detect>,
            &eval_each_as<SM, Mult, Shape, after_alu::detect>};
}

slice::result slice::eval_missed(const inputs& op) {
    static_assert(sizeof(decoded) == 128, "a cache entry is 128 bytes");
    decoded& e = cache_[slot(key(op.opmode, op.alumode, op.inmode, op.carryinsel))];
    // Throws for an illegal tuple.
    const decoded& n = refill(e, op.opmode, op.alumode, op.inmode, op.carryinsel);
    return n.run(*this, n, op);
}

outputs slice::eval_each(const inputs& op, const ab_ports* ports, std::size_t n) {
    // Throws for an illegal tuple, before any operation.
    const decoded& e = lookup(op);
    return outputs_of(each_[&e - cache_](*this, e, op, ports, n), ports[n - 1]);
}

slice::chain slice::plan_chain(const inputs& head, const inputs& op) {
    const decoded& in_cache = lookup(head);
    const decoded h = in_cache; // a copy: the op's lookup may take its cache slot
    const batch_evaluator h_each = each_[&in_cache - cache_];
    const decoded& e = lookup(op);
    return chain(h, h_each, e, each_[&e - cache_]);
}

outputs slice::eval_chain(const chain& c, const inputs& head, const inputs& op,
                          const ab_ports* ports, std::size_t n) {
    result r = c.head_each_(*this, c.head_, head, ports, 1);
    if (n > 1) r = c.op_each_(*this, c.op_, op, ports + 1, n - 1);
    return outputs_of(r, ports[n - 1]);
}

} // namespace lnt::models::dsp48e1
