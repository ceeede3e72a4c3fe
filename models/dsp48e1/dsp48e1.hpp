// DSP48E1 slice (Virtex-6, UG369): a bit- and cycle-accurate register-level model, no SystemC.
//
// `slice` holds every register of the primitive (A1/A2, B1/B2, C, D, AD, M, P and the control
// registers INMODE, OPMODE, ALUMODE, CARRYINSEL, CARRYIN) and is driven the way the hardware is:
// set this cycle's ports (`in`), clock enables (`ce`) and resets (`rst`), read `out()`, call
// `clock()` for the rising edge. Each input therefore reaches P after its own registers (C after
// CREG, A after AREG [+ ADREG] + MREG, OPMODE after OPMODEREG, ...), see `attributes::latency`.
// `eval()` is the functional shortcut: one operation with every register but P transparent.
// `pipeline` (dsp48e1_pipeline.hpp) schedules whole operations onto a slice, one a cycle.
//
// All port values are raw bit patterns in the low bits of an unsigned integer (A 30 bits,
// B 18, C 48, D 25, PCIN 48, P 48); `bits()` and `sext()` convert from and to signed values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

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

// Thrown for an attribute, control or port combination UG369 marks illegal or undefined. The
// message names the attribute and, for a dynamic combination, the OPMODE in effect.
class illegal : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

enum class simd_mode : uint8_t { one48, two24, four12 };                   // USE_SIMD
enum class mult_usage : uint8_t { none, multiply, dynamic };               // USE_MULT
enum class input_source : uint8_t { direct, cascade };                     // A_INPUT, B_INPUT
enum class mask_source : uint8_t { mask, c, rounding1, rounding2 };        // SEL_MASK
enum class autoreset : uint8_t { no_reset, reset_match, reset_not_match }; // AUTORESET_PATDET

constexpr unsigned segments(simd_mode m) {
    return m == simd_mode::one48 ? 1 : m == simd_mode::two24 ? 2 : 4;
}
constexpr unsigned segment_width(simd_mode m) {
    return 48 / segments(m);
}
// CARRYOUT bits that carry a segment's carry: [3]; [3], [1]; or all four.
constexpr uint8_t carryout_bits(simd_mode m) {
    return m == simd_mode::one48 ? 0x8 : m == simd_mode::two24 ? 0xA : 0xF;
}

// OPMODE fields: X = [1:0], Y = [3:2], Z = [6:4]. Combine one of each with `|`.
namespace opmode {
inline constexpr uint8_t x_0 = 0, x_m = 1, x_p = 2, x_ab = 3;
inline constexpr uint8_t y_0 = 0 << 2, y_m = 1 << 2, y_ones = 2 << 2, y_c = 3 << 2;
inline constexpr uint8_t z_0 = 0 << 4, z_pcin = 1 << 4, z_p = 2 << 4, z_c = 3 << 4;
// MACC extend: Z = P, only with X = 0 and Y = 10, which then is 48 copies of MULTSIGNIN.
inline constexpr uint8_t z_p_macc_ext = 4 << 4;
inline constexpr uint8_t z_pcin_shr17 = 5 << 4, z_p_shr17 = 6 << 4;
inline constexpr uint8_t m = x_m | y_m;                       // the multiplier uses X and Y
inline constexpr uint8_t macc_extend = z_p_macc_ext | y_ones; // 1001000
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

// INMODE bits (multiplier input selection and pre-adder).
namespace inmode {
inline constexpr uint8_t a1 = 1 << 0;     // multiplier A from A1 instead of A2 (needs AREG >= 1)
inline constexpr uint8_t a_zero = 1 << 1; // A into the multiplier/pre-adder forced to 0
inline constexpr uint8_t d_en = 1 << 2;   // D into the pre-adder (else 0); USE_DPORT only
inline constexpr uint8_t sub = 1 << 3;    // pre-adder D - A (else D + A); USE_DPORT only
inline constexpr uint8_t b1 = 1 << 4;     // multiplier B from B1 instead of B2 (needs BREG >= 1)
} // namespace inmode

// CARRYINSEL values.
namespace carryinsel {
inline constexpr uint8_t carryin = 0, not_pcin47 = 1, carrycascin = 2, pcin47 = 3;
inline constexpr uint8_t carrycascout = 4, not_p47 = 5, round_ab = 6, p47 = 7;
} // namespace carryinsel

// Paths from an input to P whose register counts differ (attributes::latency).
enum class path : uint8_t {
    a_mult,     // A (or ACIN) into the multiplier through A2: AREG [+ ADREG] + MREG + PREG
    a1_mult,    // the same through A1 (INMODE[0] = 1)
    a_concat,   // A into X as A:B: AREG + PREG
    b_mult,     // B into the multiplier through B2: BREG + MREG + PREG (never through ADREG)
    b1_mult,    // the same through B1 (INMODE[4] = 1)
    b_concat,   // B into X as A:B: BREG + PREG
    c,          // CREG + PREG
    d,          // DREG + ADREG + MREG + PREG
    inmode,     // INMODE[3:0] (A1/A2, A zero, pre-adder): INMODEREG [+ ADREG] + MREG + PREG
    inmode_b,   // INMODE[4] (B1/B2), which selects after ADREG: INMODEREG + MREG + PREG
    opmode,     // OPMODEREG + PREG
    alumode,    // ALUMODEREG + PREG
    carryinsel, // CARRYINSELREG + PREG
    carryin,    // CARRYINREG + PREG
    cascade,    // PCIN, CARRYCASCIN, MULTSIGNIN: PREG
};

// Static attributes of one slice (the HDL generics). IS_*_INVERTED are not attributes here:
// inverting a control is the driver's business.
struct attributes {
    input_source a_input = input_source::direct; // A_INPUT: A or ACIN
    input_source b_input = input_source::direct; // B_INPUT: B or BCIN
    bool use_dport = false;                      // USE_DPORT: pre-adder D +/- A
    mult_usage use_mult = mult_usage::multiply;
    simd_mode use_simd = simd_mode::one48;
    // Pipeline registers: AREG/BREG 0..2 (ACASCREG/BCASCREG: which of them drives ACOUT/BCOUT),
    // the others 0..1.
    unsigned areg = 1, breg = 1, acascreg = 1, bcascreg = 1;
    unsigned creg = 1, dreg = 1, adreg = 1, mreg = 1, preg = 1;
    unsigned inmodereg = 1, opmodereg = 1, alumodereg = 1, carryinreg = 1, carryinselreg = 1;
    bool use_pattern_detect = false; // USE_PATTERN_DETECT = PATDET
    uint64_t pattern = 0;
    uint64_t mask = 0x3fffffffffff; // 1 = bit ignored (UG369 default)
    bool sel_pattern_c = false;     // SEL_PATTERN = C (else the PATTERN attribute)
    mask_source sel_mask = mask_source::mask;
    autoreset autoreset_patdet = autoreset::no_reset;

    bool multiplier() const { return use_mult != mult_usage::none; }
    // Throws `illegal`, naming the attribute, for values or combinations UG369 does not allow.
    void validate() const;
    // Clock edges from presenting an input on `p` to its effect at P (with PREG = 0, at the
    // output in the same cycle as the last register edge).
    unsigned latency(path p) const;
    // The longest path an operation can use: what `pipeline` aligns every input to. With the
    // defaults (AREG = BREG = MREG = PREG = 1) 3, as timing-facts.md "latency from registers".
    unsigned latency() const;
};

// One cycle's data ports and dynamic controls.
struct inputs {
    uint32_t a = 0;    // A[29:0]; A[24:0] to the multiplier/pre-adder, all 30 bits in A:B
    uint32_t b = 0;    // B[17:0]
    uint64_t c = 0;    // C[47:0]
    uint32_t d = 0;    // D[24:0]
    uint64_t pcin = 0; // PCIN[47:0], the upstream slice's PCOUT
    uint32_t acin = 0; // ACIN[29:0] (A_INPUT = CASCADE), the upstream slice's ACOUT
    uint32_t bcin = 0; // BCIN[17:0] (B_INPUT = CASCADE), the upstream slice's BCOUT
    uint8_t opmode = 0;
    uint8_t alumode = 0;
    uint8_t inmode = 0;
    uint8_t carryinsel = 0;
    bool carryin = false;
    bool carrycascin = false; // the upstream slice's CARRYCASCOUT
    bool multsignin = false;  // the upstream slice's MULTSIGNOUT
};

// Clock enables (CEA1 ... CEP); all on by default.
struct clock_enables {
    bool a1 = true, a2 = true, b1 = true, b2 = true, c = true, d = true, ad = true, m = true;
    bool p = true, inmode = true, ctrl = true, alumode = true, carryin = true;
};

// Synchronous resets, each over its enable (RSTA ... RSTP). RSTD clears D and AD, RSTCTRL
// OPMODE and CARRYINSEL, RSTALLCARRYIN the CARRYIN register and the rounding bit beside M.
struct resets {
    bool a = false, b = false, c = false, d = false, m = false, p = false;
    bool inmode = false, ctrl = false, alumode = false, allcarryin = false;
};

struct outputs {
    uint64_t p = 0;             // P[47:0] (= PCOUT)
    uint32_t acout = 0;         // ACOUT[29:0]
    uint32_t bcout = 0;         // BCOUT[17:0]
    uint8_t carryout = 0;       // CARRYOUT[3:0]; bits outside carryout_valid read 0
    uint8_t carryout_valid = 0; // ONE48: bit 3; TWO24: bits 3, 1; FOUR12: all; none with the
                                // multiplier or a logic function (UG369: not defined there)
    bool carrycascout = false;
    bool multsignout = false;
    bool multsignout_valid = false; // false without a multiplier (USE_MULT = NONE) or when M
                                    // is undefined (CARRYINSEL = 010 as it was loaded or used)
    bool patterndetect = false;     // both detectors read 1 with USE_PATTERN_DETECT off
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

    // This cycle's ports, clock enables and resets. They keep their values until changed, as
    // the wires a co-processor's FSM drives.
    inputs in;
    clock_enables ce;
    resets rst;

    // The outputs during this cycle: the output registers, or with PREG = 0 (and ACOUT/BCOUT
    // with AREG/BREG = 0) combinationally from `in`; then it throws `illegal` as clock() does.
    outputs out() const;
    // The rising edge ending this cycle: every register loads by its own enable and reset.
    // Throws `illegal` (and changes nothing) when the combination at the ALU this cycle is one
    // UG369 leaves undefined, whether or not CEP lets its result into P.
    void clock();
    // Functional shortcut: one operation with every register but the P stage transparent;
    // it loads the P stage (P, CARRYCASCOUT, pattern history) as an enabled clock edge would,
    // so the next operation's feedback (accumulate, P>>17, CARRYINSEL from P) sees it. For
    // slices driven by eval() only; it ignores and leaves alone `in`, `ce`, `rst`. Inline (end
    // of this file): co-processor models call it millions of times a frame.
    outputs eval(const inputs& op);
    // The data ports a batch of operations varies (eval_each): A (or ACIN, by A_INPUT) and B
    // (or BCIN).
    struct ab_ports {
        uint32_t a = 0, b = 0;
    };
    // `n` >= 1 operations in order, each with `op`'s controls and other ports and the k-th with
    // A and B from `ports[k]`: what n eval() calls with those ports give, the P stage included,
    // with the control tuple decoded once and the evaluator's loop inline (a co-processor's
    // chain of operations sharing one configuration). Returns the last operation's outputs;
    // throws as eval() would, before any.
    outputs eval_each(const inputs& op, const ab_ports* ports, std::size_t n);
    // A datapath's chain of operations whose first (`head`) loads P and the others (`op`)
    // accumulate: both control tuples decoded and checked once, for eval_chain().
    class chain;
    // Throws `illegal` as eval() of `head` and then of `op` would.
    chain plan_chain(const inputs& head, const inputs& op);
    // `head` with A and B from ports[0], then n - 1 operations with `op`'s controls and other
    // ports and A and B from ports[1 ..], `head` and `op` having the controls `c` was planned
    // for: eval() of the first and eval_each() of the others, in one call without looking
    // the tuples up. Returns the last operation's outputs.
    outputs eval_chain(const chain& c, const inputs& head, const inputs& op, const ab_ports* ports,
                       std::size_t n);
    // Why eval(op) would throw `illegal`, or empty when it would not.
    std::string check(const inputs& op) const;

    // The output registers as the last edge (or eval) left them.
    outputs p_reg() const;
    // Every register to its power-up value, 0 (GSR).
    void reset();
    const attributes& attr() const { return attr_; }

  private:
    struct registers {
        uint32_t a1 = 0, a2 = 0, b1 = 0, b2 = 0, d = 0, ad = 0;
        uint64_t c = 0;
        uint64_t m = 0;        // the product, sign-extended to 48 bits
        bool m_defined = true; // false when loaded while CARRYINSEL was 010
        bool round = false;    // A24 XNOR B17 beside M (CARRYINSEL = 110)
        uint8_t inmode = 0, opmode = 0, alumode = 0, carryinsel = 0;
        bool carryin = false;
        // P stage: P, and CARRYOUT ... PATTERNBDETECT packed in one word at the bytes where
        // `outputs` has them, with the detectors one P earlier (dsp48e1.cpp, namespace flag):
        // eval() loads and stores the P stage as two words.
        uint64_t p = 0;
        uint64_t flags = 0;
    };
    struct stage; // one cycle's values after the input and control registers
    static constexpr unsigned cache_bits = 4; // eval()'s cache: 16 control tuples
    // Why UG369 rejects an operation; the message is built only when it is thrown (message()).
    enum class fault : uint8_t {
        none,
        multiply_not_xy,
        multiply_without_multiplier,
        multiply_carrycascin,
        multiply_m_undefined,
        ab_needs_registers,
        z_111,
        macc_extend_opmode,
        p_feedback_preg,
        carryinsel_feedback_preg,
        alumode_undefined,
        logic_y,
        logic_macc_extend,
        a1_without_areg,
        b1_without_breg,
    };
    // What the ALU makes, and what eval()'s evaluators return (in two registers, for eval()
    // to make `outputs` of inline): P and the flags (dsp48e1.cpp, namespace flag), CARRYOUT ...
    // OVERFLOW at the bytes where `outputs` has them and UNDERFLOW in bit 63.
    struct result {
        uint64_t p = 0, flags = 0;
    };
    // One control tuple (OPMODE, ALUMODE, INMODE, CARRYINSEL) decoded for this slice's
    // attributes: its verdict, the X/Y/Z multiplexers as masks (all ones or 0, so the ALU ANDs
    // and ORs instead of branching on OPMODE fields), and the output flags that follow from the
    // tuple alone. 128 bytes, so that the cache index scales by a shift.
    struct decoded {
        uint32_t key = ~uint32_t{0}; // key(); all ones is no legal tuple (OPMODE 0xFF)
        fault why = fault::none;
        bool reads_p = false;     // X or Z is P: wait for the last P only then
        bool unusual = false;     // Z = PCIN>>17 or P>>17, MACC extend, CARRYINSEL not 000
        bool logic = false;       // ALUMODE[2]: bitwise function, no carries
        bool majority = false;    // ALUMODE[3] of a logic function: AND/OR, else XOR
        bool macc_extend = false; // Z = 100: Y and MULTSIGNOUT from MULTSIGNIN
        uint8_t z_select = 0;     // OPMODE[6:4]
        uint8_t carryinsel = 0;
        uint8_t carryout_valid = 0; // none with the multiplier or a logic function
        uint32_t a_keep = 0;        // INMODE[1] = 0: A[24:0] into the multiplier, else 0
        uint32_t d_keep = 0;        // INMODE[2] = 1: D[24:0] into the pre-adder, else 0
        uint32_t a_negate = 0;      // INMODE[3] = 1: all ones, the pre-adder's D - A
        uint32_t carry_keep = 0;    // flags: CARRYOUT_VALID's bits and CARRYCASCOUT
        // Flags (namespace flag) that follow from the tuple: CARRYOUT_VALID, MULTSIGNOUT_VALID
        // (M defined), both detectors' 1 without the detector; and for a subtraction CARRYOUT
        // inverted (NOT borrow), so that the carries go in with one AND and one XOR.
        uint64_t flags = 0;
        uint64_t x_m = 0, x_ab = 0, x_p = 0;
        uint64_t y_c = 0, y_ones = 0;
        uint64_t z_pcin = 0, z_c = 0, z_p = 0;
        uint64_t z_invert = 0, p_invert = 0; // ALUMODE[0], ALUMODE[1]
        // eval() for this tuple on this slice (evaluator_for()).
        result (*run)(slice& s, const decoded& e, const inputs& op) = nullptr;
    };
    // The ALU's operands besides the P-stage registers.
    struct operands {
        uint64_t m = 0, ab = 0, c = 0, pcin = 0, cin = 0;
        bool multsignin = false, m_defined = true;
    };
    // eval() for one class of slice and one shape of operation (evaluator_for()), and
    // eval_each() for the same (returning the last operation's result).
    using evaluator = result (*)(slice& s, const decoded& e, const inputs& op);
    using batch_evaluator = result (*)(slice& s, const decoded& e, const inputs& op,
                                       const ab_ports* ports, std::size_t n);
    struct evaluators {
        evaluator one;
        batch_evaluator each;
    };
    result eval_missed(const inputs& op);
    // The cached decoded tuple of `op`'s controls (refilled on a miss; throws for an illegal one).
    const decoded& lookup(const inputs& op);
    static void unpack(outputs& o, uint64_t flags);
    // The outputs of an evaluation whose (last) operation had A and B `last`: ACOUT and BCOUT
    // are them, the A and B registers being transparent.
    static outputs outputs_of(const result& r, const ab_ports& last);
    // The cache key of a control tuple: the four control bytes side by side, unmasked, so a
    // control wider than its port never matches a (legal) cached tuple; and its cache slot.
    static uint32_t key(uint8_t op, uint8_t alu, uint8_t inmode, uint8_t cis) {
        return uint32_t{op} | uint32_t{alu} << 8 | uint32_t{inmode} << 16 | uint32_t{cis} << 24;
    }
    static uint32_t slot(uint32_t key) { return (key * 0x9E3779B1u) >> (32 - cache_bits); }

    stage front(const inputs& ports, bool transparent) const;
    fault diagnose(uint8_t op, uint8_t alu, uint8_t inmode, uint8_t cis, bool m_defined) const;
    static std::string message(fault f, uint8_t op, uint8_t alu, uint8_t cis);
    std::string reason(const stage& s) const;
    decoded decode(uint8_t op, uint8_t alu, uint8_t inmode, uint8_t cis) const;
    const decoded& refill(decoded& e, uint8_t op, uint8_t alu, uint8_t inmode, uint8_t cis);
    decoded checked(const stage& s) const;
    uint64_t carry_in(uint8_t cis, bool carryin, bool carrycascin, uint64_t pcin, bool round) const;
    result alu(const stage& s, const inputs& ports, const decoded& e) const;
    // The X, Y and Z sources of an ordinary operation, as eval_as() and alu() take them at
    // compile time; `any`: the decoded tuple's, for every operation.
    enum class source : uint8_t { any, zero, m, p, ab, c, pcin };
    template <source X, source Y, source Z>
    struct shape {
        static constexpr source x = X, y = Y, z = Z;
        static constexpr bool any = X == source::any;
    };
    template <simd_mode SM, class Shape>
    result alu(const decoded& e, const operands& v) const;
    // What eval() does after the ALU: nothing (PREG = 0); load P; the pattern detector with a
    // constant PATTERN and MASK, load P and the detector's history (PREG = 1, no auto-reset);
    // or (out of line, detected()) any other use of the detector.
    enum class after_alu : uint8_t { none, load_p, detect_load_p, detect };
    // The multiplier eval() computes M with: none (USE_MULT = NONE), A * B, (D +/- A) * B.
    enum class multiplier : uint8_t { none, product, preadder };
    template <simd_mode SM, multiplier Mult, class Shape, after_alu After>
    static result eval_as(slice& s, const decoded& e, const inputs& op);
    // eval_as() with A (or ACIN) and B (or BCIN) given apart from `op`.
    template <simd_mode SM, multiplier Mult, class Shape, after_alu After>
    static result eval_with(slice& s, const decoded& e, const inputs& op, uint32_t a_in,
                            uint32_t b_in);
    template <simd_mode SM, multiplier Mult, class Shape, after_alu After>
    static result eval_each_as(slice& s, const decoded& e, const inputs& op, const ab_ports* ports,
                               std::size_t n);
    template <simd_mode SM, multiplier Mult>
    evaluators evaluator_for(const decoded& e, unsigned xs, unsigned ys, unsigned zs) const;
    template <simd_mode SM, multiplier Mult, class Shape>
    evaluators evaluator_of() const;
    uint64_t detect(uint64_t p, uint64_t c) const;
    result detected(result n, uint64_t c);
    result loaded_detected(result n);
    result cleared();
    bool autoreset_due() const;
    void load_p(registers& r, const result& o, bool load, bool clear) const;
    outputs from_p(const registers& r) const;

    attributes attr_;
    registers r_;
    // A (or ACIN) and B (or BCIN): A_INPUT and B_INPUT as the port eval() reads.
    uint32_t inputs::*a_port_ = &inputs::a;
    uint32_t inputs::*b_port_ = &inputs::b;
    after_alu after_alu_ = after_alu::load_p;
    // The pattern detector's PATTERN and its bits compared (NOT MASK), unless C gives either.
    uint64_t pattern_ = 0, care_ = 0;
    bool detector_uses_c_ = false;
    // eval()'s (and clock()'s) decoded control tuples, direct-mapped by a hash of the tuple. Only
    // legal tuples are stored, so a hit also means every control is within its port width.
    decoded cache_[1u << cache_bits];
    // eval_each()'s evaluator of each cached tuple, by the same slot (beside the cache: an
    // entry is 128 bytes without it).
    batch_evaluator each_[1u << cache_bits] = {};
};

class slice::chain {
    friend class slice;
    chain(const decoded& head, batch_evaluator head_each, const decoded& op,
          batch_evaluator op_each)
        : head_(head), op_(op), head_each_(head_each), op_each_(op_each) {}
    decoded head_, op_; // copies: a tuple's decoding depends only on it and the attributes
    batch_evaluator head_each_, op_each_;
};

// The flags word of a `result` into the outputs: CARRYOUT ... OVERFLOW are consecutive bytes of
// `outputs`, so the word (little-endian) is one 8-byte copy, which the compiler drops with the
// fields a caller does not read.
inline void slice::unpack(outputs& o, uint64_t flags) {
    static_assert(offsetof(outputs, carryout_valid) == offsetof(outputs, carryout) + 1 &&
                      offsetof(outputs, carrycascout) == offsetof(outputs, carryout) + 2 &&
                      offsetof(outputs, multsignout) == offsetof(outputs, carryout) + 3 &&
                      offsetof(outputs, multsignout_valid) == offsetof(outputs, carryout) + 4 &&
                      offsetof(outputs, patterndetect) == offsetof(outputs, carryout) + 5 &&
                      offsetof(outputs, patternbdetect) == offsetof(outputs, carryout) + 6 &&
                      offsetof(outputs, overflow) == offsetof(outputs, carryout) + 7 &&
                      sizeof(bool) == 1,
                  "the flags word mirrors `outputs`");
    o.underflow = (flags >> 63) & 1;
    flags &= ~(uint64_t{1} << 63);
    if constexpr (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__) {
        std::memcpy(reinterpret_cast<unsigned char*>(&o) + offsetof(outputs, carryout), &flags,
                    sizeof flags);
    } else {
        o.carryout = static_cast<uint8_t>(flags);
        o.carryout_valid = static_cast<uint8_t>(flags >> 8);
        o.carrycascout = (flags >> 16) & 1;
        o.multsignout = (flags >> 24) & 1;
        o.multsignout_valid = (flags >> 32) & 1;
        o.patterndetect = (flags >> 40) & 1;
        o.patternbdetect = (flags >> 48) & 1;
        o.overflow = (flags >> 56) & 1;
    }
}

inline outputs slice::outputs_of(const result& r, const ab_ports& last) {
    outputs o;
    o.p = r.p;
    o.acout = last.a & 0x3FFFFFFF;
    o.bcout = last.b & 0x3FFFF;
    unpack(o, r.flags);
    return o;
}

inline const slice::decoded& slice::lookup(const inputs& op) {
    const uint32_t k = key(op.opmode, op.alumode, op.inmode, op.carryinsel);
    decoded& cached = cache_[slot(k)];
    return cached.key == k ? cached
                           : refill(cached, op.opmode, op.alumode, op.inmode, op.carryinsel);
}

// A cache hit costs a hash, a compare and a call of the tuple's evaluator; a miss (the first
// eval() of a tuple, or an illegal one) goes out of line. The evaluator returns P and the flags
// in registers; the outputs are made here, so a caller pays only for the fields it reads.
inline outputs slice::eval(const inputs& op) {
    const uint32_t k = key(op.opmode, op.alumode, op.inmode, op.carryinsel);
    const decoded& e = cache_[slot(k)];
    const result r = e.key == k ? e.run(*this, e, op) : eval_missed(op);
    return outputs_of(r, {op.*a_port_, op.*b_port_});
}

} // namespace lnt::models::dsp48e1
