// DSP48E1's function (eval) against reference arithmetic written here in plain int64 maths (per
// UG369's function definitions, not the model's implementation), plus pipeline latency and
// initiation interval. test_dsp48e1_cycle.cpp drives the slice cycle by cycle.
#include "models/dsp48e1/dsp48e1.hpp"
#include "models/dsp48e1/dsp48e1_pipeline.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace d = lnt::models::dsp48e1;
using d::simd_mode;

// Readable parameter values in test names and messages.
namespace lnt::models::dsp48e1 {
void PrintTo(simd_mode m, std::ostream* os) {
    *os << (m == simd_mode::one48 ? "ONE48" : m == simd_mode::two24 ? "TWO24" : "FOUR12");
}
} // namespace lnt::models::dsp48e1

namespace {

constexpr int kRandomCases = 4000;

uint64_t low(uint64_t v, unsigned w) {
    return w >= 64 ? v : v & ((uint64_t{1} << w) - 1);
}

// Random w-bit pattern biased to the edges that overflow: 0, all ones, the sign bit, random.
uint64_t edgy(std::mt19937_64& rng, unsigned w) {
    const uint64_t top = uint64_t{1} << (w - 1);
    switch (rng() % 6) {
    case 0:
        return 0;
    case 1:
        return low(~uint64_t{0}, w);
    case 2:
        return top;
    case 3:
        return top - 1;
    default:
        return low(rng(), w);
    }
}

// Builds a 48-bit word from per-segment values.
uint64_t join(const std::vector<uint64_t>& seg, unsigned w) {
    uint64_t v = 0;
    for (size_t i = 0; i < seg.size(); ++i) v |= low(seg[i], w) << (i * w);
    return v;
}

// Splits a 48-bit A:B operand into the A (30) and B (18) ports.
void set_ab(d::inputs& in, uint64_t ab) {
    in.a = static_cast<uint32_t>(ab >> 18);
    in.b = static_cast<uint32_t>(ab & 0x3FFFF);
}

d::attributes alu_only(simd_mode m) {
    d::attributes at;
    at.use_mult = d::mult_usage::none;
    at.mreg = 0;
    at.use_simd = m;
    return at;
}

std::string mode_name(simd_mode m) {
    return m == simd_mode::one48 ? "one48" : m == simd_mode::two24 ? "two24" : "four12";
}

class simd : public ::testing::TestWithParam<simd_mode> {};

TEST_P(simd, add_wraps_per_segment_with_carry_out) {
    const simd_mode mode = GetParam();
    const unsigned n = d::segments(mode), w = 48 / n;
    d::slice s(alu_only(mode));
    std::mt19937_64 rng(11);
    for (int k = 0; k < kRandomCases; ++k) {
        std::vector<uint64_t> x(n), z(n);
        for (unsigned i = 0; i < n; ++i) x[i] = edgy(rng, w), z[i] = edgy(rng, w);
        const uint64_t cin = rng() & 1;
        d::inputs in;
        set_ab(in, join(x, w));
        in.c = join(z, w);
        in.carryin = cin;
        in.opmode = d::opmode::x_ab | d::opmode::y_0 | d::opmode::z_c;
        in.alumode = d::alumode::add;
        const d::outputs out = s.eval(in);
        for (unsigned i = 0; i < n; ++i) {
            const uint64_t exact = x[i] + z[i] + (i == 0 ? cin : 0);
            ASSERT_EQ(out.segment(mode, i), low(exact, w)) << "case " << k << " segment " << i;
            ASSERT_EQ(out.segment_carry(mode, i), exact >> w) << "case " << k << " seg " << i;
        }
    }
}

TEST_P(simd, subtract_wraps_and_carry_is_not_borrow) {
    const simd_mode mode = GetParam();
    const unsigned n = d::segments(mode), w = 48 / n;
    d::slice s(alu_only(mode));
    std::mt19937_64 rng(12);
    for (int k = 0; k < kRandomCases; ++k) {
        std::vector<uint64_t> x(n), z(n);
        for (unsigned i = 0; i < n; ++i) x[i] = edgy(rng, w), z[i] = edgy(rng, w);
        const uint64_t cin = rng() & 1;
        d::inputs in;
        set_ab(in, join(x, w));
        in.c = join(z, w);
        in.carryin = cin;
        in.opmode = d::opmode::x_ab | d::opmode::z_c;
        in.alumode = d::alumode::subtract;
        const d::outputs out = s.eval(in);
        for (unsigned i = 0; i < n; ++i) {
            const uint64_t sub = x[i] + (i == 0 ? cin : 0);
            const int64_t diff = static_cast<int64_t>(z[i]) - static_cast<int64_t>(sub);
            ASSERT_EQ(out.segment(mode, i), low(static_cast<uint64_t>(diff), w)) << "case " << k;
            ASSERT_EQ(out.segment_carry(mode, i), z[i] >= sub) << "case " << k << " seg " << i;
        }
    }
}

TEST_P(simd, three_input_and_inverting_functions) {
    const simd_mode mode = GetParam();
    const unsigned n = d::segments(mode), w = 48 / n;
    d::slice s(alu_only(mode));
    std::mt19937_64 rng(13);
    for (int k = 0; k < kRandomCases; ++k) {
        std::vector<uint64_t> x(n), y(n), z(n);
        for (unsigned i = 0; i < n; ++i)
            x[i] = edgy(rng, w), y[i] = edgy(rng, w), z[i] = edgy(rng, w);
        const uint64_t cin = rng() & 1;
        d::inputs in;
        set_ab(in, join(x, w));
        in.c = join(y, w);
        in.pcin = join(z, w);
        in.carryin = cin;
        in.opmode = d::opmode::x_ab | d::opmode::y_c | d::opmode::z_pcin;
        for (uint8_t alu : {d::alumode::add, d::alumode::minus_z_minus1, d::alumode::not_sum,
                            d::alumode::subtract}) {
            in.alumode = alu;
            const d::outputs out = s.eval(in);
            for (unsigned i = 0; i < n; ++i) {
                const int64_t xyc = static_cast<int64_t>(x[i] + y[i] + (i == 0 ? cin : 0));
                const int64_t zi = static_cast<int64_t>(z[i]);
                int64_t expect = 0;
                switch (alu) {
                case d::alumode::add:
                    expect = zi + xyc;
                    break;
                case d::alumode::minus_z_minus1:
                    expect = -zi + xyc - 1;
                    break;
                case d::alumode::not_sum:
                    expect = -(zi + xyc) - 1;
                    break;
                default:
                    expect = zi - xyc;
                    break;
                }
                ASSERT_EQ(out.segment(mode, i), low(static_cast<uint64_t>(expect), w))
                    << "case " << k << " alumode " << int(alu) << " segment " << i;
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(modes, simd,
                         ::testing::Values(simd_mode::one48, simd_mode::two24, simd_mode::four12),
                         [](const auto& p) { return mode_name(p.param); });

TEST(simd_carry, chain_breaks_only_at_segment_edges) {
    // 0xFFF + 1 in the lowest 12 bits: carries into bit 12 in ONE48/TWO24, not in FOUR12.
    for (simd_mode mode : {simd_mode::one48, simd_mode::two24, simd_mode::four12}) {
        d::slice s(alu_only(mode));
        d::inputs in;
        in.c = 0xFFF;
        in.carryin = true;
        in.opmode = d::opmode::z_c;
        const uint64_t p = s.eval(in).p;
        EXPECT_EQ(p, mode == simd_mode::four12 ? 0u : 0x1000u);
    }
    // Carry-in reaches only the lowest segment.
    d::slice s(alu_only(simd_mode::four12));
    d::inputs in;
    in.carryin = true;
    in.opmode = d::opmode::z_c;
    EXPECT_EQ(s.eval(in).p, 1u);
}

TEST(multiply, sign_extremes_and_random) {
    d::slice s;
    const int64_t as[] = {-(1 << 24), (1 << 24) - 1, -1, 0, 1};
    const int64_t bs[] = {-(1 << 17), (1 << 17) - 1, -1, 0, 1};
    d::inputs in;
    in.opmode = d::opmode::m;
    for (int64_t a : as)
        for (int64_t b : bs) {
            in.a = static_cast<uint32_t>(d::bits(a, 30));
            in.b = static_cast<uint32_t>(d::bits(b, 18));
            const d::outputs out = s.eval(in);
            EXPECT_EQ(out.p_signed(), a * b) << a << " * " << b;
            EXPECT_EQ(out.multsignout, a * b < 0) << a << " * " << b;
        }
    // A[29:25] do not reach the multiplier.
    in.a = (0x1Fu << 25) | 3;
    in.b = 5;
    EXPECT_EQ(s.eval(in).p_signed(), 15);

    std::mt19937_64 rng(21);
    in.opmode = d::opmode::m | d::opmode::z_c;
    for (int k = 0; k < kRandomCases; ++k) {
        const int64_t a = static_cast<int64_t>(rng() % (1 << 25)) - (1 << 24);
        const int64_t b = static_cast<int64_t>(rng() % (1 << 18)) - (1 << 17);
        const int64_t c = static_cast<int64_t>(rng() >> 16) - (int64_t{1} << 47);
        in.a = static_cast<uint32_t>(d::bits(a, 30));
        in.b = static_cast<uint32_t>(d::bits(b, 18));
        in.c = d::bits(c, 48);
        in.alumode = (k & 1) ? d::alumode::subtract : d::alumode::add;
        const int64_t exact = (k & 1) ? c - a * b : c + a * b;
        ASSERT_EQ(s.eval(in).p, d::bits(exact, 48)) << "case " << k;
    }
}

TEST(multiply, accumulate_wraps_at_48_bits) {
    d::slice s;
    d::inputs in;
    in.opmode = d::opmode::m | d::opmode::z_p; // P = P + A*B
    in.a = static_cast<uint32_t>(d::bits(-(1 << 24), 30));
    in.b = static_cast<uint32_t>(d::bits(-(1 << 17), 18));
    int64_t acc = 0;
    for (int k = 0; k < 200; ++k) { // 200 * 2^41 overflows 48 bits
        acc += int64_t{1} << 41;
        ASSERT_EQ(s.eval(in).p, d::bits(acc, 48)) << "step " << k;
    }
    EXPECT_NE(s.p_reg().p_signed(), acc); // it did wrap
    s.reset();
    EXPECT_EQ(s.p_reg().p, 0u);
}

TEST(pre_adder, d_plus_and_minus_a_wrap_at_25_bits) {
    d::attributes at;
    at.use_dport = true;
    d::slice s(at);
    std::mt19937_64 rng(31);
    d::inputs in;
    in.opmode = d::opmode::m;
    for (int k = 0; k < kRandomCases; ++k) {
        const int64_t a = static_cast<int64_t>(edgy(rng, 25)),
                      dd = static_cast<int64_t>(edgy(rng, 25));
        const int64_t b = d::sext(edgy(rng, 18), 18);
        in.a = static_cast<uint32_t>(a);
        in.d = static_cast<uint32_t>(dd);
        in.b = static_cast<uint32_t>(d::bits(b, 18));
        const int64_t as = d::sext(a, 25), ds = d::sext(dd, 25);
        struct {
            uint8_t mode;
            int64_t ad;
        } cases[] = {
            {d::inmode::d_en, ds + as},
            {d::inmode::d_en | d::inmode::sub, ds - as},
            {d::inmode::d_en | d::inmode::a_zero, ds},
            {d::inmode::sub, -as},
            {0, as},
        };
        for (const auto& c : cases) {
            in.inmode = c.mode;
            const int64_t ad25 = d::sext(static_cast<uint64_t>(c.ad), 25); // 25-bit wrap
            ASSERT_EQ(s.eval(in).p_signed(), ad25 * b) << "case " << k << " inmode " << int(c.mode);
        }
    }
}

TEST(adder, p_plus_c_and_shifted_cascade) {
    d::slice up, down;
    d::inputs in;
    in.opmode = d::opmode::z_c; // P = C
    in.c = d::bits(-1000, 48);
    up.eval(in);
    in.opmode = d::opmode::z_p | d::opmode::y_c; // P = P + C
    in.c = 300;
    EXPECT_EQ(up.eval(in).p_signed(), -700);
    EXPECT_EQ(up.eval(in).p_signed(), -400);

    // Cascade: downstream P = PCIN + A*B, then (PCIN >> 17) + A*B, arithmetic shift.
    in = {};
    in.opmode = d::opmode::z_c;
    in.c = d::bits(-(int64_t{5} << 30), 48);
    const uint64_t pcout = up.eval(in).p;
    d::inputs dn;
    dn.pcin = pcout;
    dn.a = 7;
    dn.b = static_cast<uint32_t>(d::bits(-3, 18));
    dn.opmode = d::opmode::m | d::opmode::z_pcin;
    EXPECT_EQ(down.eval(dn).p_signed(), -(int64_t{5} << 30) - 21);
    dn.opmode = d::opmode::m | d::opmode::z_pcin_shr17;
    EXPECT_EQ(down.eval(dn).p_signed(), -(int64_t{5} << 13) - 21);
    // P >> 17 feedback (wide accumulation).
    in = {};
    in.opmode = d::opmode::z_c;
    in.c = d::bits(-(int64_t{1} << 40), 48);
    up.eval(in);
    in.opmode = d::opmode::z_p_shr17;
    EXPECT_EQ(up.eval(in).p_signed(), -(int64_t{1} << 23));
}

TEST(adder, carry_in_selection) {
    d::slice s;
    d::inputs in;
    in.opmode = d::opmode::z_c;
    in.c = 10;
    in.pcin = uint64_t{1} << 47; // negative PCIN
    in.carryinsel = d::carryinsel::pcin47;
    EXPECT_EQ(s.eval(in).p, 11u);
    in.carryinsel = d::carryinsel::not_pcin47;
    EXPECT_EQ(s.eval(in).p, 10u);
    in.carryinsel = d::carryinsel::carrycascin;
    in.carrycascin = true;
    EXPECT_EQ(s.eval(in).p, 11u);
    // Rounding with A24 XNOR B17: 1 when the product is positive.
    in.carryinsel = d::carryinsel::round_ab;
    in.a = 3;
    in.b = 2;
    EXPECT_EQ(s.eval(in).p, 11u);
    in.b = static_cast<uint32_t>(d::bits(-2, 18));
    EXPECT_EQ(s.eval(in).p, 10u);
}

TEST(logic, functions_with_y_zero_and_ones) {
    d::slice s(alu_only(simd_mode::one48));
    std::mt19937_64 rng(41);
    const uint64_t m = d::mask48;
    for (int k = 0; k < 500; ++k) {
        const uint64_t x = rng() & m, z = rng() & m;
        d::inputs in;
        set_ab(in, x);
        in.c = z;
        in.carryin = true; // ignored by logic functions
        struct {
            uint8_t alu;
            uint64_t y0, y1; // expected with Y = 0 and Y = ones
        } table[] = {
            {0x4, x ^ z, ~(x ^ z)},    {0x5, ~(x ^ z), x ^ z}, {0x6, ~(x ^ z), x ^ z},
            {0x7, x ^ z, ~(x ^ z)},    {0xC, x & z, x | z},    {0xD, x & ~z, x | ~z},
            {0xE, ~(x & z), ~(x | z)}, {0xF, ~x | z, ~x & z},
        };
        for (const auto& t : table) {
            in.alumode = t.alu;
            in.opmode = d::opmode::x_ab | d::opmode::y_0 | d::opmode::z_c;
            ASSERT_EQ(s.eval(in).p, t.y0 & m) << "alumode " << int(t.alu);
            in.opmode = d::opmode::x_ab | d::opmode::y_ones | d::opmode::z_c;
            ASSERT_EQ(s.eval(in).p, t.y1 & m) << "alumode " << int(t.alu) << " Y=ones";
        }
    }
}

TEST(pattern, detect_and_overflow) {
    d::attributes at = alu_only(simd_mode::one48);
    at.use_pattern_detect = true;
    at.pattern = 0;
    at.mask = 0x3FFF; // compare bits 47:14: P below 2^14 and non-negative matches
    d::slice s(at);
    d::inputs in;
    in.opmode = d::opmode::z_p | d::opmode::y_c; // count up by C
    in.c = 0x1000;
    EXPECT_TRUE(s.eval(in).patterndetect); // 0x1000
    EXPECT_TRUE(s.eval(in).patterndetect); // 0x2000
    EXPECT_TRUE(s.eval(in).patterndetect); // 0x3000
    const d::outputs out = s.eval(in);     // 0x4000: left the range
    EXPECT_FALSE(out.patterndetect);
    EXPECT_TRUE(out.overflow);
    EXPECT_FALSE(s.eval(in).overflow); // only on the crossing
}

d::attributes regs(unsigned ab, unsigned m, unsigned p) {
    d::attributes at;
    at.areg = at.breg = at.acascreg = at.bcascreg = ab;
    at.creg = 0;
    at.mreg = m;
    at.preg = p;
    at.inmodereg = at.opmodereg = at.alumodereg = at.carryinreg = at.carryinselreg = 0;
    return at;
}

TEST(pipeline, latency_per_register_configuration) {
    // timing-facts.md DSP48E1 "latency from registers".
    EXPECT_EQ(regs(0, 0, 0).latency(), 0u);
    EXPECT_EQ(regs(0, 1, 0).latency(), 1u);
    EXPECT_EQ(regs(1, 1, 0).latency(), 2u);
    EXPECT_EQ(regs(0, 1, 1).latency(), 2u);
    EXPECT_EQ(regs(1, 1, 1).latency(), 3u);
    EXPECT_EQ(regs(2, 1, 1).latency(), 4u);
    EXPECT_EQ(d::attributes{}.latency(), 3u); // the default
}

TEST(pipeline, n_ops_take_n_plus_latency_minus_one_cycles) {
    constexpr unsigned n = 10;
    for (d::attributes at :
         {regs(0, 0, 0), regs(0, 1, 0), regs(1, 1, 0), regs(1, 1, 1), regs(2, 1, 1)}) {
        d::pipeline pipe(at);
        const unsigned lat = pipe.latency();
        std::vector<int64_t> got;
        uint64_t last_edge = 0;
        for (unsigned i = 0; i < n || pipe.in_flight(); ++i) {
            if (i < n) {
                d::inputs in;
                in.a = i + 1;
                in.b = 3;
                in.opmode = d::opmode::m;
                if (auto r = pipe.issue(in)) got.push_back(r->p_signed()), last_edge = pipe.cycle();
            }
            if (got.size() == n) break;
            if (auto r = pipe.clock()) got.push_back(r->p_signed()), last_edge = pipe.cycle();
        }
        ASSERT_EQ(got.size(), n) << "latency " << lat;
        for (unsigned i = 0; i < n; ++i) EXPECT_EQ(got[i], 3 * (i + 1)) << "latency " << lat;
        EXPECT_EQ(last_edge, n + lat - 1) << "latency " << lat;
        EXPECT_EQ(pipe.cycles_for(n), n + lat - 1);
        EXPECT_EQ(pipe.stats().ops, n);
    }
}

TEST(pipeline, first_result_after_latency_edges_and_ii_is_one) {
    d::pipeline pipe; // default latency 3
    d::inputs in;
    in.opmode = d::opmode::m;
    in.a = 2;
    in.b = 21;
    EXPECT_FALSE(pipe.issue(in));
    EXPECT_THROW(pipe.issue(in), std::logic_error); // a second op in the same cycle
    EXPECT_FALSE(pipe.clock());
    EXPECT_FALSE(pipe.clock());
    const auto r = pipe.clock();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->p_signed(), 42);
    EXPECT_EQ(pipe.stats().busy_cycles, 3u);
}

TEST(pipeline, accumulate_through_the_pipeline) {
    d::pipeline pipe;
    d::inputs in;
    in.opmode = d::opmode::m | d::opmode::z_p;
    int64_t out = 0;
    for (int i = 1; i <= 5; ++i) {
        in.a = static_cast<uint32_t>(i);
        in.b = static_cast<uint32_t>(i);
        pipe.issue(in);
        if (auto r = pipe.clock()) out = r->p_signed();
    }
    while (pipe.in_flight())
        if (auto r = pipe.clock()) out = r->p_signed();
    EXPECT_EQ(out, 1 + 4 + 9 + 16 + 25);
}

TEST(params, registers_from_scope) {
    lnt::config::registry reg;
    reg.set("cp.dsp.areg", "2", "test");
    const d::attributes at = d::registers_from(lnt::config::scope(reg, "cp.dsp"));
    EXPECT_EQ(at.latency(), 4u);
    reg.check_all_used();
}

} // namespace
