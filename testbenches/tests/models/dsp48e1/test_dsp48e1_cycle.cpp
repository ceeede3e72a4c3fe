// DSP48E1 driven cycle by cycle: each input's own latency, clock enables and resets, the
// cascades (ACOUT/BCOUT, PCIN>>17, CARRYCASCIN, MULTSIGNIN), the pattern detector's C-driven and
// auto-reset modes that yosys's model lacks, the illegal combinations, and `pipeline` against
// the functional eval(). Expected values come from the register timing and arithmetic written
// out here (UG369), not from the model.
#include "models/dsp48e1/dsp48e1.hpp"
#include "models/dsp48e1/dsp48e1_pipeline.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <vector>

namespace d = lnt::models::dsp48e1;
using d::path;

namespace {

__extension__ typedef __int128 int128; // GCC's, for 96-bit references
__extension__ typedef unsigned __int128 uint128;

// Every register off; tests switch on the ones they are about.
d::attributes no_registers(d::mult_usage mult = d::mult_usage::multiply) {
    d::attributes at;
    at.use_mult = mult;
    at.areg = at.breg = at.acascreg = at.bcascreg = 0;
    at.creg = at.dreg = at.adreg = at.mreg = at.preg = 0;
    at.inmodereg = at.opmodereg = at.alumodereg = at.carryinreg = at.carryinselreg = 0;
    return at;
}

int64_t random_signed(std::mt19937_64& rng, unsigned w) {
    return d::sext(rng(), w);
}

// Value k of a stimulus, 0 before the first cycle.
template <typename T>
T before(const std::vector<T>& v, int64_t k) {
    return k < 0 ? T{} : v[static_cast<size_t>(k)];
}

TEST(inmode, a_zero_without_the_d_port_zeroes_the_multiplier_input) {
    d::slice s; // USE_DPORT = FALSE
    d::inputs in;
    in.opmode = d::opmode::m | d::opmode::z_c;
    in.a = static_cast<uint32_t>(d::bits(-3, 30));
    in.b = 5;
    in.c = 7;
    EXPECT_EQ(s.eval(in).p_signed(), 7 - 15);
    EXPECT_TRUE(s.eval(in).multsignout);
    in.inmode = d::inmode::a_zero;
    EXPECT_EQ(s.eval(in).p_signed(), 7);
    EXPECT_FALSE(s.eval(in).multsignout);
    // INMODE[3:2] need the D port: without it D is not added and A not negated.
    in.inmode = d::inmode::d_en | d::inmode::sub;
    in.d = 100;
    EXPECT_EQ(s.eval(in).p_signed(), 7 - 15);
    // The rounding bit (CARRYINSEL = 110) is A24 XNOR B17 of the multiplier's (gated) inputs.
    in.opmode = d::opmode::z_c;
    in.carryinsel = d::carryinsel::round_ab;
    in.b = static_cast<uint32_t>(d::bits(-5, 18));
    in.inmode = 0;
    EXPECT_EQ(s.eval(in).p, 8u); // -3 * -5: signs equal, +1
    in.inmode = d::inmode::a_zero;
    EXPECT_EQ(s.eval(in).p, 7u); // 0 * -5: A24 = 0, B17 = 1
}

TEST(latency, each_input_has_its_own_path) {
    d::attributes at; // UG369 defaults
    EXPECT_EQ(at.latency(path::a_mult), 3u);
    EXPECT_EQ(at.latency(path::b_mult), 3u);
    EXPECT_EQ(at.latency(path::a_concat), 2u);
    EXPECT_EQ(at.latency(path::c), 2u);
    EXPECT_EQ(at.latency(path::opmode), 2u);
    EXPECT_EQ(at.latency(path::alumode), 2u);
    EXPECT_EQ(at.latency(path::carryinsel), 2u);
    EXPECT_EQ(at.latency(path::carryin), 2u);
    EXPECT_EQ(at.latency(path::inmode), 3u);
    EXPECT_EQ(at.latency(path::cascade), 1u);
    EXPECT_EQ(at.latency(), 3u);
    at.use_dport = true; // A and D through ADREG; B does not pass it
    EXPECT_EQ(at.latency(path::a_mult), 4u);
    EXPECT_EQ(at.latency(path::d), 4u);
    EXPECT_EQ(at.latency(path::b_mult), 3u);
    EXPECT_EQ(at.latency(path::inmode), 4u);
    EXPECT_EQ(at.latency(path::inmode_b), 3u);
    EXPECT_EQ(at.latency(), 4u);
    d::attributes two;
    two.areg = two.acascreg = 2;
    EXPECT_EQ(two.latency(path::a_mult), 4u);
    EXPECT_EQ(two.latency(path::a1_mult), 3u); // INMODE[0]: A1 skips A2
    EXPECT_EQ(two.latency(path::a_concat), 3u);
}

TEST(cycle, c_meets_the_product_one_edge_after_a_and_b) {
    // Defaults: P(n) = A(n-3) * B(n-3) + C(n-2) (AREG + MREG + PREG against CREG + PREG).
    d::slice s;
    s.in.opmode = d::opmode::m | d::opmode::z_c;
    std::mt19937_64 rng(5);
    std::vector<int64_t> a, b;
    std::vector<uint64_t> c, p;
    for (int n = 0; n < 300; ++n) {
        a.push_back(random_signed(rng, 25));
        b.push_back(random_signed(rng, 18));
        c.push_back(rng() & d::mask48);
        s.in.a = static_cast<uint32_t>(d::bits(a.back(), 30));
        s.in.b = static_cast<uint32_t>(d::bits(b.back(), 18));
        s.in.c = c.back();
        p.push_back(s.out().p);
        s.clock();
    }
    for (int n = 2; n < 300; ++n)
        ASSERT_EQ(p[n],
                  d::bits(before(a, n - 3) * before(b, n - 3) + int64_t(before(c, n - 2)), 48))
            << "cycle " << n;
}

TEST(cycle, opmode_and_alumode_change_every_cycle_after_their_registers) {
    // Defaults: the ALU in cycle k sees OPMODE/ALUMODE/C of k-1 and M = A*B of k-2; P(k+1) is
    // its result.
    d::slice s;
    std::mt19937_64 rng(6);
    const uint8_t ops[] = {d::opmode::m | d::opmode::z_c,
                           d::opmode::m,
                           d::opmode::z_c,
                           d::opmode::m | d::opmode::z_p,
                           d::opmode::x_p | d::opmode::y_c,
                           d::opmode::m | d::opmode::z_p_shr17};
    std::vector<int64_t> a, b;
    std::vector<uint64_t> c, p;
    std::vector<uint8_t> op, alu;
    for (int n = 0; n < 400; ++n) {
        a.push_back(random_signed(rng, 25));
        b.push_back(random_signed(rng, 18));
        c.push_back(rng() & d::mask48);
        op.push_back(ops[rng() % 6]);
        alu.push_back(rng() % 2 ? d::alumode::subtract : d::alumode::add);
        s.in.a = static_cast<uint32_t>(d::bits(a.back(), 30));
        s.in.b = static_cast<uint32_t>(d::bits(b.back(), 18));
        s.in.c = c.back();
        s.in.opmode = op.back();
        s.in.alumode = alu.back();
        p.push_back(s.out().p);
        s.clock();
    }
    uint64_t expect = 0; // P(0)
    for (int k = 0; k + 1 < 400; ++k) {
        const uint8_t o = before(op, k - 1);
        const uint64_t m = d::bits(before(a, k - 2) * before(b, k - 2), 48);
        const uint64_t cc = before(c, k - 1);
        const unsigned xs = o & 3, ys = (o >> 2) & 3, zs = (o >> 4) & 7;
        const uint64_t x = xs == 1 ? m : xs == 2 ? expect : 0;
        const uint64_t y = ys == 3 ? cc : 0;
        const uint64_t z = zs == 3   ? cc
                           : zs == 2 ? expect
                           : zs == 6 ? d::bits(d::sext(expect, 48) >> 17, 48)
                                     : 0;
        expect = d::bits(before(alu, k - 1) == d::alumode::subtract ? int64_t(z) - int64_t(x + y)
                                                                    : int64_t(z + x + y),
                         48);
        ASSERT_EQ(p[k + 1], expect) << "cycle " << k + 1;
    }
}

TEST(cycle, clock_enable_holds_and_reset_clears_p) {
    d::attributes at = no_registers();
    at.preg = 1;
    d::slice s(at);
    s.in.opmode = d::opmode::z_c;
    s.in.c = 5;
    s.clock();
    EXPECT_EQ(s.out().p, 5u);
    s.ce.p = false;
    s.in.c = 9;
    s.clock();
    EXPECT_EQ(s.out().p, 5u);
    s.ce.p = true;
    s.clock();
    EXPECT_EQ(s.out().p, 9u);
    s.rst.p = true; // over the enable
    s.clock();
    EXPECT_EQ(s.out().p, 0u);
}

TEST(cycle, a_register_enable_and_reset) {
    d::slice s; // AREG = 1: A:B reaches P after AREG + PREG
    s.in.opmode = d::opmode::x_ab;
    std::vector<uint64_t> p;
    const auto step = [&](uint32_t a, bool ce, bool rst) {
        s.in.a = a;
        s.ce.a2 = ce;
        s.rst.a = rst;
        s.clock();
        p.push_back(s.out().p >> 18);
    };
    step(1, true, false);  // P(1): OPMODE not yet registered
    step(2, false, false); // A2 keeps 1
    step(3, true, false);
    step(4, true, true); // reset wins
    step(5, true, false);
    step(6, true, false);
    EXPECT_EQ(p, (std::vector<uint64_t>{0, 1, 1, 3, 0, 5}));
}

TEST(cycle, rstm_clears_m_and_rstallcarryin_the_rounding_bit_beside_it) {
    d::attributes at = no_registers();
    at.mreg = at.preg = 1;
    d::slice s(at);
    s.in.opmode = d::opmode::m;
    s.in.a = static_cast<uint32_t>(d::bits(-3, 30));
    s.in.b = static_cast<uint32_t>(d::bits(-5, 18));
    s.in.carryinsel = d::carryinsel::round_ab; // + (A24 XNOR B17) = +1 here
    std::vector<int64_t> p;
    const auto step = [&](bool rstm, bool rstcarry) {
        s.rst.m = rstm;
        s.rst.allcarryin = rstcarry;
        s.clock();
        p.push_back(s.out().p_signed());
    };
    step(false, false); // M and the rounding bit load; P = 0 (both were 0)
    step(true, false);  // P = 15 + 1; M cleared
    step(false, true);  // P = 0 + 1; rounding bit cleared, M loads
    step(false, false); // P = 15 + 0
    step(false, false); // P = 15 + 1
    EXPECT_EQ(p, (std::vector<int64_t>{0, 16, 1, 15, 16}));
}

TEST(cycle, rstctrl_clears_opmode_and_cec_holds_c) {
    d::slice s; // CREG = OPMODEREG = PREG = 1
    std::vector<uint64_t> p;
    const auto step = [&](uint64_t c, bool cec, bool rstctrl) {
        s.in.opmode = d::opmode::z_c;
        s.in.c = c;
        s.ce.c = cec;
        s.rst.ctrl = rstctrl;
        s.clock();
        p.push_back(s.out().p);
    };
    step(7, true, false);  // P(1) = 0: OPMODE register still 0
    step(9, false, false); // P(2) = C(0) = 7; C register keeps 7
    step(11, true, false); // P(3) = 7 (held)
    step(13, true, true);  // P(4) = 11; OPMODE register cleared
    step(15, true, false); // P(5) = 0 (OPMODE 0)
    step(17, true, false); // P(6) = 15
    EXPECT_EQ(p, (std::vector<uint64_t>{0, 7, 7, 11, 0, 15}));
}

TEST(cascade, acout_and_bcout_follow_acascreg_and_bcascreg) {
    d::attributes at;
    at.areg = at.breg = 2;
    at.acascreg = 1; // ACOUT from A1: one register
    at.bcascreg = 2; // BCOUT from B2: two
    d::slice s(at);
    std::vector<uint32_t> acout, bcout;
    for (uint32_t n = 0; n < 6; ++n) {
        s.in.a = n + 1;
        s.in.b = n + 100;
        acout.push_back(s.out().acout);
        bcout.push_back(s.out().bcout);
        s.clock();
    }
    EXPECT_EQ(acout, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(bcout, (std::vector<uint32_t>{0, 0, 100, 101, 102, 103}));
    // A_INPUT = CASCADE: the registers take ACIN; with AREG = 0 ACOUT is the input itself.
    d::attributes casc = no_registers();
    casc.a_input = d::input_source::cascade;
    d::slice c(casc);
    c.in.a = 1;
    c.in.acin = 42;
    EXPECT_EQ(c.out().acout, 42u);
}

TEST(cascade, wide_multiply_through_bcin_and_pcin_shift) {
    // 35 x 18 signed: lo = A[16:0] (unsigned) * B, hi = A[34:17] * B + (lo >> 17), hi's A one
    // register later (AREG = 2) and its B from lo's BCOUT, so both meet lo's P on PCIN.
    d::slice lo; // defaults: latency 3
    d::attributes hat;
    hat.areg = hat.acascreg = 2;
    hat.b_input = d::input_source::cascade;
    d::slice hi(hat);
    lo.in.opmode = d::opmode::m;
    hi.in.opmode = d::opmode::m | d::opmode::z_pcin_shr17;
    std::mt19937_64 rng(8);
    std::vector<int64_t> a, b;
    std::vector<uint64_t> lo_p, hi_p;
    for (int n = 0; n < 300; ++n) {
        a.push_back(random_signed(rng, 35));
        b.push_back(random_signed(rng, 18));
        lo.in.a = static_cast<uint32_t>(a.back() & 0x1FFFF);
        lo.in.b = static_cast<uint32_t>(d::bits(b.back(), 18));
        hi.in.a = static_cast<uint32_t>(d::bits(a.back() >> 17, 30));
        const d::outputs lo_out = lo.out();
        hi.in.bcin = lo_out.bcout;
        hi.in.pcin = lo_out.p;
        lo_p.push_back(lo_out.p);
        hi_p.push_back(hi.out().p);
        lo.clock();
        hi.clock();
    }
    // Operation n: lo's part at P in cycle n + 3, hi's in n + 4.
    for (int n = 0; n + 4 < 300; ++n) {
        const int64_t product = d::sext(hi_p[n + 4], 48) * (int64_t{1} << 17) +
                                static_cast<int64_t>(lo_p[n + 3] & 0x1FFFF);
        ASSERT_EQ(product, a[n] * b[n]) << "operation " << n;
    }
}

TEST(cascade, macc96_with_carrycascin_and_multsignin) {
    // 96-bit multiply-accumulate: lo P += A*B, hi (one cycle behind) P += sign extension of the
    // product (MULTSIGNIN) + lo's carry (CARRYCASCIN) with OPMODE 1001000.
    d::attributes lat = no_registers();
    lat.preg = 1;
    d::attributes hat = no_registers(d::mult_usage::none);
    hat.preg = 1;
    d::slice lo(lat), hi(hat);
    lo.in.opmode = d::opmode::m | d::opmode::z_p;
    hi.in.opmode = d::opmode::macc_extend;
    hi.in.carryinsel = d::carryinsel::carrycascin;
    std::mt19937_64 rng(9);
    int128 sum = 0;
    const int n = 3000;
    bool last_sign = false;
    for (int k = 0; k <= n; ++k) {
        // Large products of both signs, so both the carry and the sign matter.
        const int64_t a = k % 3 ? d::sext(uint64_t{1} << 24, 25) : random_signed(rng, 25);
        const int64_t b = k % 5 ? random_signed(rng, 18) : d::sext(uint64_t{1} << 17, 18);
        if (k < n) {
            lo.in.a = static_cast<uint32_t>(d::bits(a, 30));
            lo.in.b = static_cast<uint32_t>(d::bits(b, 18));
            sum += static_cast<int128>(a) * b;
        } else {
            lo.ce.p = false; // the last cycle only finishes the high half
        }
        const d::outputs lo_out = lo.out();
        hi.in.carrycascin = lo_out.carrycascout;
        hi.in.multsignin = lo_out.multsignout;
        if (k > 0) {
            ASSERT_EQ(hi.out().multsignout, last_sign) << "MACC extend passes it on";
        }
        last_sign = lo_out.multsignout;
        lo.clock();
        hi.clock();
    }
    const uint128 mask96 = (uint128{1} << 96) - 1;
    const uint128 got = (uint128{hi.out().p} << 48) | lo.out().p;
    EXPECT_TRUE(got == (static_cast<uint128>(sum) & mask96)); // gtest cannot print 128 bits
}

TEST(pattern, sel_pattern_and_sel_mask_take_c) {
    d::attributes at = no_registers(d::mult_usage::none);
    at.use_pattern_detect = true;
    at.sel_pattern_c = true;
    at.mask = 0;
    d::slice s(at);
    d::inputs in;
    in.opmode = d::opmode::x_ab | d::opmode::z_c; // P = C + A:B
    in.c = 0x123456789;
    EXPECT_TRUE(s.eval(in).patterndetect); // P == C
    in.b = 1;
    EXPECT_FALSE(s.eval(in).patterndetect);

    d::attributes m = no_registers(d::mult_usage::none);
    m.use_pattern_detect = true;
    m.pattern = 0xABC;
    m.sel_mask = d::mask_source::c; // C's ones are ignored
    d::slice sm(m);
    in = {};
    in.opmode = d::opmode::x_ab | d::opmode::y_c; // P = A:B + C
    in.a = 0;
    in.b = 0xAB0;
    in.c = 0x00C; // P = 0xABC, and bits 3:2 are ignored
    EXPECT_TRUE(sm.eval(in).patterndetect);
    in.b = 0xAB3; // P = 0xABF: bits 1:0 differ, and they are compared
    EXPECT_FALSE(sm.eval(in).patterndetect);
    in.b = 0xAB4; // P = 0xAC0
    EXPECT_FALSE(sm.eval(in).patterndetect);

    // ROUNDING_MODE1/2: the mask is NOT C shifted left by 1 or 2, so with C = 2^k - 1 (as for
    // rounding k bits) the detector looks at P[k:0] (mode 1) or P[k+1:0] (mode 2).
    for (auto [mode, shift] :
         {std::pair{d::mask_source::rounding1, 1u}, std::pair{d::mask_source::rounding2, 2u}}) {
        d::attributes r = no_registers(d::mult_usage::none);
        r.use_pattern_detect = true;
        r.pattern = 0;
        r.sel_mask = mode;
        d::slice sr(r);
        in = {};
        in.opmode = d::opmode::x_ab | d::opmode::y_c;
        in.c = 0x7; // k = 3
        const uint64_t care = (uint64_t{1} << (3 + shift)) - 1;
        std::mt19937_64 rng(10);
        for (int t = 0; t < 200; ++t) {
            in.b = static_cast<uint32_t>(rng() & 0x3FFFF);
            const uint64_t p = (in.b + in.c) & d::mask48;
            ASSERT_EQ(sr.eval(in).patterndetect, (p & care) == 0) << "P " << p;
        }
    }
}

TEST(pattern, autoreset_on_match_and_on_match_ending) {
    // A counter P += 1: RESET_MATCH with PATTERN 5 clears P the edge after it reads 5;
    // RESET_NOT_MATCH with P < 4 matching clears it the edge after it leaves that range.
    for (auto [mode, period] :
         {std::pair{d::autoreset::reset_match, 6u}, std::pair{d::autoreset::reset_not_match, 5u}}) {
        d::attributes at = no_registers(d::mult_usage::none);
        at.preg = 1;
        at.use_pattern_detect = true;
        at.autoreset_patdet = mode;
        at.pattern = mode == d::autoreset::reset_match ? 5 : 0;
        at.mask = mode == d::autoreset::reset_match ? 0 : 0x3;
        d::slice s(at);
        s.in.opmode = d::opmode::z_p | d::opmode::y_c;
        s.in.c = 1;
        for (unsigned n = 0; n < 40; ++n) {
            ASSERT_EQ(s.out().p, n % period) << "cycle " << n;
            s.clock();
        }
    }
}

TEST(pattern, without_the_detector_both_outputs_read_one) {
    d::slice s;
    d::inputs in;
    in.opmode = d::opmode::z_c;
    in.c = 12345;
    const d::outputs o = s.eval(in);
    EXPECT_TRUE(o.patterndetect);
    EXPECT_TRUE(o.patternbdetect);
    EXPECT_FALSE(o.overflow);
}

// Expects `what` to throw `illegal` with every one of `words` in its message.
void expect_illegal(const std::function<void()>& what, std::vector<std::string> words) {
    try {
        what();
        ADD_FAILURE() << "no exception; expected one naming " << words.front();
    } catch (const d::illegal& e) {
        const std::string msg = e.what();
        for (const std::string& w : words)
            EXPECT_NE(msg.find(w), std::string::npos) << "'" << msg << "' lacks '" << w << "'";
    }
}

TEST(illegal, dynamic_combinations_name_the_attribute_and_the_opmode) {
    const auto eval = [](d::attributes at, uint8_t opmode, uint8_t alumode, uint8_t cis,
                         uint8_t inmode = 0) {
        return [=] {
            d::slice s(at);
            d::inputs in;
            in.opmode = opmode;
            in.alumode = alumode;
            in.carryinsel = cis;
            in.inmode = inmode;
            s.eval(in);
        };
    };
    const d::attributes def;
    d::attributes nop;
    nop.preg = 0;
    expect_illegal(eval(def, d::opmode::m, 0, d::carryinsel::carrycascin),
                   {"CARRYINSEL = 010", "OPMODE 0000101"});
    expect_illegal(eval(def, d::opmode::x_m, 0, 0), {"OPMODE 0000001", "X and Y"});
    expect_illegal(eval(no_registers(d::mult_usage::none), d::opmode::m, 0, 0),
                   {"USE_MULT = NONE", "OPMODE 0000101"});
    expect_illegal(eval(no_registers(), d::opmode::x_ab, 0, 0),
                   {"USE_MULT = MULTIPLY", "OPMODE 0000011"});
    expect_illegal(eval(def, 0x70, 0, 0), {"Z = 111", "OPMODE 1110000"});
    expect_illegal(eval(def, d::opmode::z_p_macc_ext, 0, 0), {"MACC extend", "OPMODE 1000000"});
    expect_illegal(eval(nop, d::opmode::z_p, 0, 0), {"PREG = 1", "OPMODE 0100000"});
    expect_illegal(eval(nop, d::opmode::z_c, 0, d::carryinsel::p47),
                   {"CARRYINSEL = 111", "PREG = 1", "OPMODE 0110000"});
    expect_illegal(eval(def, d::opmode::z_c, 0x9, 0), {"ALUMODE = 1001", "OPMODE 0110000"});
    expect_illegal(eval(def, d::opmode::z_c | d::opmode::y_c, d::alumode::x_xor_z, 0),
                   {"ALUMODE = 0100", "OPMODE[3:2]", "OPMODE 0111100"});
    expect_illegal(eval(def, d::opmode::macc_extend, d::alumode::x_xor_z, 0),
                   {"MACC extend", "OPMODE 1001000"});
    expect_illegal(eval(no_registers(), d::opmode::m, 0, 0, d::inmode::a1),
                   {"INMODE[0]", "AREG", "OPMODE 0000101"});
    expect_illegal(eval(no_registers(), d::opmode::m, 0, 0, d::inmode::b1),
                   {"INMODE[4]", "BREG", "OPMODE 0000101"});
    // USE_MULT = DYNAMIC allows A:B without registers.
    EXPECT_NO_THROW(eval(no_registers(d::mult_usage::dynamic), d::opmode::x_ab, 0, 0)());
    // The same reasons without throwing.
    d::slice s;
    d::inputs in;
    in.opmode = d::opmode::m;
    in.carryinsel = d::carryinsel::carrycascin;
    EXPECT_NE(s.check(in).find("CARRYINSEL = 010"), std::string::npos);
    in.carryinsel = 0;
    EXPECT_EQ(s.check(in), "");
}

TEST(illegal, m_loaded_while_carryinsel_was_010_is_undefined) {
    // Both simulation models make M unknown when the CARRYINSEL port reads 010 as M loads,
    // whatever operation that is for: a multiply of it is illegal, MULTSIGNOUT from it invalid.
    d::attributes at = no_registers();
    at.mreg = at.preg = 1;
    d::slice s(at);
    s.in.a = 3;
    s.in.b = 4;
    s.in.opmode = d::opmode::z_c; // an add with CARRYCASCIN: legal, but M loads undefined
    s.in.carryinsel = d::carryinsel::carrycascin;
    s.clock();
    s.in.carryinsel = d::carryinsel::carryin;
    s.in.opmode = d::opmode::m;
    expect_illegal([&] { s.clock(); }, {"CARRYINSEL was 010", "OPMODE 0000101"});
    s.in.opmode = d::opmode::z_c; // the failed edge changed nothing; this one reloads M
    EXPECT_NO_THROW(s.clock());
    EXPECT_FALSE(s.out().multsignout_valid);
    s.in.opmode = d::opmode::m;
    EXPECT_NO_THROW(s.clock());
    EXPECT_TRUE(s.out().multsignout_valid);
    EXPECT_EQ(s.out().p, 12u);
}

TEST(illegal, attributes_are_checked_at_construction) {
    const auto make = [](std::function<void(d::attributes&)> set) {
        return [set] {
            d::attributes at;
            set(at);
            d::slice s(at);
        };
    };
    expect_illegal(make([](auto& a) { a.areg = 3; }), {"AREG"});
    expect_illegal(make([](auto& a) { a.opmodereg = 2; }), {"OPMODEREG"});
    expect_illegal(make([](auto& a) { a.areg = 1, a.acascreg = 0; }), {"ACASCREG"});
    expect_illegal(make([](auto& a) { a.breg = 2, a.bcascreg = 0; }), {"BCASCREG"});
    expect_illegal(make([](auto& a) { a.use_simd = d::simd_mode::two24; }),
                   {"USE_SIMD", "USE_MULT = NONE"});
    expect_illegal(make([](auto& a) { a.use_mult = d::mult_usage::none; }), {"MREG = 0"});
    expect_illegal(
        make([](auto& a) { a.use_mult = d::mult_usage::none, a.mreg = 0, a.use_dport = true; }),
        {"USE_DPORT"});
    expect_illegal(make([](auto& a) { a.autoreset_patdet = d::autoreset::reset_match; }),
                   {"AUTORESET_PATDET", "USE_PATTERN_DETECT"});
    // Controls wider than their ports.
    expect_illegal(
        [] {
            d::slice s;
            d::inputs in;
            in.opmode = 0x80;
            s.eval(in);
        },
        {"OPMODE is 7 bits"});
}

TEST(validity, carryout_and_multsignout_where_ug369_defines_them) {
    d::slice s;
    d::inputs in;
    in.opmode = d::opmode::m;
    EXPECT_EQ(s.eval(in).carryout_valid, 0u); // multiply
    EXPECT_TRUE(s.eval(in).multsignout_valid);
    in.opmode = d::opmode::z_c;
    EXPECT_EQ(s.eval(in).carryout_valid, 0x8u);
    in.alumode = d::alumode::x_xor_z;
    EXPECT_EQ(s.eval(in).carryout_valid, 0u); // logic
    for (auto [mode, bits] :
         {std::pair{d::simd_mode::two24, 0xAu}, std::pair{d::simd_mode::four12, 0xFu}}) {
        d::attributes at = no_registers(d::mult_usage::none);
        at.use_simd = mode;
        d::slice alu(at);
        in.alumode = d::alumode::add;
        const d::outputs o = alu.eval(in);
        EXPECT_EQ(o.carryout_valid, bits);
        EXPECT_FALSE(o.multsignout_valid); // no multiplier
    }
}

// Random operations whose check() passes, without CARRYINSEL = 010 (which makes the M of the
// neighbouring operation undefined when CARRYINSELREG and MREG differ).
d::inputs random_op(std::mt19937_64& rng, const d::slice& probe) {
    for (;;) {
        d::inputs op;
        op.a = static_cast<uint32_t>(rng() & 0x3FFFFFFF);
        op.b = static_cast<uint32_t>(rng() & 0x3FFFF);
        op.c = rng() & d::mask48;
        op.d = static_cast<uint32_t>(rng() & 0x1FFFFFF);
        op.pcin = rng() & d::mask48;
        op.carryin = rng() & 1;
        op.multsignin = rng() & 1;
        op.opmode = static_cast<uint8_t>(rng() % 128);
        if (rng() % 3 == 0) op.opmode = static_cast<uint8_t>((op.opmode & 0x70) | d::opmode::m);
        op.alumode = static_cast<uint8_t>(rng() % 16);
        op.inmode = static_cast<uint8_t>(rng() % 32);
        op.carryinsel = static_cast<uint8_t>(rng() % 8);
        if (op.carryinsel == d::carryinsel::carrycascin) continue;
        if (probe.check(op).empty()) return op;
    }
}

TEST(pipeline, results_equal_eval_on_random_streams_with_gaps) {
    std::vector<d::attributes> cases(6);
    cases[1].use_dport = true;
    cases[2].areg = cases[2].breg = 2;
    cases[2].creg = cases[2].opmodereg = cases[2].carryinreg = 0;
    cases[3].use_dport = true;
    cases[3].areg = cases[3].acascreg = 2;
    cases[3].dreg = 0;
    cases[3].inmodereg = 0;
    cases[4] = no_registers(d::mult_usage::dynamic);
    cases[4].mreg = cases[4].preg = 1;
    cases[4].alumodereg = 1;
    cases[5] = no_registers();
    cases[5].use_pattern_detect = true;
    cases[5].sel_mask = d::mask_source::rounding1;
    std::mt19937_64 rng(11);
    for (size_t c = 0; c < cases.size(); ++c) {
        d::pipeline pipe(cases[c]);
        d::slice ref(cases[c]);
        std::vector<d::outputs> want, got;
        std::vector<uint8_t> ops;
        int conflicts = 0;
        for (int n = 0; n < 3000; ++n) {
            if (rng() % 4 != 0) {
                const d::inputs op = random_op(rng, ref);
                try {
                    std::optional<d::outputs> now = pipe.issue(op);
                    want.push_back(ref.eval(op));
                    ops.push_back(op.opmode);
                    if (now) got.push_back(*now);
                } catch (const std::logic_error&) {
                    ++conflicts; // needs a port an earlier operation holds this cycle
                }
            }
            if (auto r = pipe.clock()) got.push_back(*r);
        }
        while (pipe.in_flight())
            if (auto r = pipe.clock()) got.push_back(*r);
        ASSERT_EQ(got.size(), want.size()) << "case " << c;
        EXPECT_GT(want.size(), 2000u) << "case " << c;
        EXPECT_LT(conflicts, static_cast<int>(want.size() / 5)) << "case " << c;
        for (size_t i = 0; i < want.size(); ++i) {
            const d::outputs &w = want[i], &g = got[i];
            ASSERT_EQ(g.p, w.p) << "case " << c << " operation " << i;
            ASSERT_EQ(g.carryout_valid, w.carryout_valid) << "case " << c << " operation " << i;
            ASSERT_EQ(g.carryout, w.carryout) << "case " << c << " operation " << i;
            ASSERT_EQ(g.carrycascout, w.carrycascout) << "case " << c << " operation " << i;
            // MULTSIGNOUT means something for multiplies and MACC extend; for other operations
            // the pipeline leaves M with what it held.
            const uint8_t o = ops[i];
            if ((o & 0xF) == d::opmode::m || (o >> 4) == 4) {
                ASSERT_EQ(g.multsignout, w.multsignout) << "case " << c << " operation " << i;
            }
            ASSERT_EQ(g.patterndetect, w.patterndetect) << "case " << c << " operation " << i;
            ASSERT_EQ(g.overflow, w.overflow) << "case " << c << " operation " << i;
        }
    }
}

TEST(pipeline, a_multiply_right_after_ab_needs_port_a_twice) {
    d::attributes at;
    at.use_mult = d::mult_usage::dynamic; // A:B and multiplies in one slice
    d::pipeline pipe(at);
    d::inputs ab, mul;
    ab.opmode = d::opmode::x_ab;
    ab.a = 1;
    mul.opmode = d::opmode::m;
    mul.a = 2;
    pipe.issue(ab);
    pipe.clock();
    EXPECT_THROW(pipe.issue(mul), std::logic_error);
    EXPECT_EQ(pipe.in_flight(), 1u); // nothing was issued
    mul.a = 1;                       // the same A serves both
    EXPECT_NO_THROW(pipe.issue(mul));
}

TEST(params, registers_from_scope_reads_the_control_registers) {
    lnt::config::registry reg;
    reg.set("cp.dsp.opmodereg", "0", "test");
    reg.set("cp.dsp.creg", "0", "test");
    const d::attributes at = d::registers_from(lnt::config::scope(reg, "cp.dsp"));
    EXPECT_EQ(at.latency(path::opmode), 1u);
    EXPECT_EQ(at.latency(path::c), 1u);
    reg.check_all_used();
}

} // namespace
