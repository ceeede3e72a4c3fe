// The functional shortcut eval() against the register-level path: a slice with every register but
// P transparent (AREG = BREG = ... = 0, PREG = 1 or 0), driven through `in` and clock(), must
// give bit for bit what eval() gives for the same operation, and reject the same operations with
// the same message. clock() is what test_dsp48e1_diff.cpp compares with yosys, so this carries
// that check over to eval() and whatever eval() caches (decoded controls, validity verdicts).
//
// Random operations over many control tuples (OPMODE, ALUMODE, INMODE, CARRYINSEL), mostly
// legal ones drawn from a small working set that changes now and then (as a co-processor's
// schedule uses a few operations repeatedly), some fully random (mostly illegal, some wider than
// their port), with data biased to carry and overflow edges and with bits above the port widths.
#include "models/dsp48e1/dsp48e1.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace d = lnt::models::dsp48e1;

namespace {

d::attributes transparent(d::attributes at, unsigned preg) {
    at.areg = at.breg = at.acascreg = at.bcascreg = 0;
    at.creg = at.dreg = at.adreg = at.mreg = 0;
    at.inmodereg = at.opmodereg = at.alumodereg = at.carryinreg = at.carryinselreg = 0;
    at.preg = preg;
    if (preg == 0) at.autoreset_patdet = d::autoreset::no_reset;
    return at;
}

struct named {
    std::string name;
    d::attributes attr; // as a design would set it; the test makes it transparent
};

std::vector<named> configurations() {
    std::vector<named> out;
    const auto alu_only = [](d::simd_mode m) {
        d::attributes at;
        at.use_mult = d::mult_usage::none;
        at.mreg = 0;
        at.use_simd = m;
        return at;
    };
    out.push_back({"one48_no_mult", alu_only(d::simd_mode::one48)});
    out.push_back({"two24", alu_only(d::simd_mode::two24)});
    out.push_back({"four12", alu_only(d::simd_mode::four12)});
    out.push_back({"multiply", d::attributes{}});
    d::attributes dyn;
    dyn.use_mult = d::mult_usage::dynamic;
    out.push_back({"dynamic", dyn});
    d::attributes pre;
    pre.use_dport = true;
    out.push_back({"preadder", pre});
    d::attributes casc;
    casc.a_input = casc.b_input = d::input_source::cascade;
    casc.use_dport = true;
    casc.use_mult = d::mult_usage::dynamic;
    out.push_back({"cascade_inputs", casc});
    d::attributes pd;
    pd.use_pattern_detect = true;
    pd.pattern = 0x000000001234;
    pd.mask = 0xFFFFFFFF0000;
    out.push_back({"patdet_mask", pd});
    d::attributes pdc = pd;
    pdc.sel_pattern_c = true;
    pdc.sel_mask = d::mask_source::c;
    pdc.use_mult = d::mult_usage::dynamic;
    out.push_back({"patdet_c_c", pdc});
    for (auto [name, src] : {std::pair{"patdet_round1", d::mask_source::rounding1},
                             std::pair{"patdet_round2", d::mask_source::rounding2}}) {
        d::attributes r = pd;
        r.sel_mask = src;
        r.pattern = 0;
        out.push_back({name, r});
    }
    d::attributes ar = alu_only(d::simd_mode::one48);
    ar.use_pattern_detect = true;
    ar.pattern = 0x10;
    ar.mask = 0xFFFFFFFFFF00;
    ar.autoreset_patdet = d::autoreset::reset_match;
    out.push_back({"autoreset_match", ar});
    ar.autoreset_patdet = d::autoreset::reset_not_match;
    ar.mask = 0xFFFFFFFFFFF0;
    ar.pattern = 0;
    out.push_back({"autoreset_not_match", ar});
    d::attributes simd_pd = alu_only(d::simd_mode::four12);
    simd_pd.use_pattern_detect = true;
    simd_pd.sel_pattern_c = true;
    simd_pd.mask = 0;
    out.push_back({"four12_patdet", simd_pd});
    return out;
}

uint64_t edgy(std::mt19937_64& rng, unsigned w) {
    const uint64_t all = (uint64_t{1} << w) - 1, top = uint64_t{1} << (w - 1);
    switch (rng() % 10) {
    case 0:
        return 0;
    case 1:
        return all;
    case 2:
        return top;
    case 3:
        return top - 1;
    case 4:
        return rng() & 0xF;
    case 5:
        return (all - (rng() & 0xF)) & all;
    case 6:
        return rng(); // bits above the port: the slice must ignore them
    default:
        return rng() & all;
    }
}

// Operand ports at random; controls from `op`.
d::inputs with_data(std::mt19937_64& rng, d::inputs op) {
    op.a = static_cast<uint32_t>(edgy(rng, 30));
    op.b = static_cast<uint32_t>(edgy(rng, 18));
    op.c = edgy(rng, 48);
    op.d = static_cast<uint32_t>(edgy(rng, 25));
    op.pcin = edgy(rng, 48);
    op.acin = static_cast<uint32_t>(edgy(rng, 30));
    op.bcin = static_cast<uint32_t>(edgy(rng, 18));
    op.carryin = rng() & 1;
    op.carrycascin = rng() & 1;
    op.multsignin = rng() & 1;
    return op;
}

d::inputs controls(uint8_t opmode, uint8_t alumode, uint8_t inmode, uint8_t cis) {
    d::inputs in;
    in.opmode = opmode;
    in.alumode = alumode;
    in.inmode = inmode;
    in.carryinsel = cis;
    return in;
}

// Every (OPMODE, ALUMODE, CARRYINSEL, INMODE) the slice accepts. check() is what is tested
// here too, but only to bias the draw: every operation's verdict is compared below.
std::vector<d::inputs> legal_controls(const d::slice& s) {
    std::vector<d::inputs> out;
    for (unsigned op = 0; op < 128; ++op)
        for (unsigned alu = 0; alu < 16; ++alu)
            for (unsigned cis = 0; cis < 8; ++cis)
                for (unsigned inm = 0; inm < 32; ++inm) {
                    const d::inputs in =
                        controls(static_cast<uint8_t>(op), static_cast<uint8_t>(alu),
                                 static_cast<uint8_t>(inm), static_cast<uint8_t>(cis));
                    // INMODE only matters for the multiplier: keep the tuples without one few.
                    if ((op & 0xF) != 0x5 && inm != 0 && (op * 7 + inm + alu) % 13 != 0) continue;
                    if (s.check(in).empty()) out.push_back(in);
                }
    return out;
}

// The legal ones of the tuples co-processors use most (and eval() may treat specially):
// additions and subtractions with CARRYIN of C, P, A:B and M.
std::vector<d::inputs> ordinary_controls(const d::slice& s) {
    namespace o = d::opmode;
    std::vector<d::inputs> out;
    const unsigned ops[] = {o::x_ab | o::z_c, o::x_ab | o::z_p, o::y_c | o::z_p,    o::m,
                            o::m | o::z_p,    o::m | o::z_c,    o::m | o::z_pcin,   o::y_c | o::z_c,
                            o::x_ab | o::y_c, o::x_p | o::z_c,  o::x_ab | o::z_pcin};
    for (const unsigned op : ops)
        for (uint8_t alu = 0; alu < 4; ++alu)
            for (uint8_t inm = 0; inm < 32; ++inm) {
                const d::inputs in = controls(static_cast<uint8_t>(op), alu, inm, 0);
                if (s.check(in).empty()) out.push_back(in);
            }
    return out;
}

std::string text(const d::outputs& o) {
    return "P=" + std::to_string(o.p) + " CARRYOUT=" + std::to_string(o.carryout) + "/" +
           std::to_string(o.carryout_valid) + " CCOUT=" + std::to_string(o.carrycascout) +
           " MSOUT=" + std::to_string(o.multsignout) + "/" + std::to_string(o.multsignout_valid) +
           " PD=" + std::to_string(o.patterndetect) + std::to_string(o.patternbdetect) +
           " OF/UF=" + std::to_string(o.overflow) + std::to_string(o.underflow) +
           " ACOUT=" + std::to_string(o.acout) + " BCOUT=" + std::to_string(o.bcout);
}

bool same(const d::outputs& x, const d::outputs& y) {
    return text(x) == text(y);
}

std::string describe(const d::inputs& in) {
    return "OPMODE=" + std::to_string(in.opmode) + " ALUMODE=" + std::to_string(in.alumode) +
           " INMODE=" + std::to_string(in.inmode) + " CARRYINSEL=" + std::to_string(in.carryinsel) +
           " A=" + std::to_string(in.a) + " B=" + std::to_string(in.b) +
           " C=" + std::to_string(in.c) + " D=" + std::to_string(in.d) +
           " PCIN=" + std::to_string(in.pcin);
}

// Runs `what`, returning its outputs, or the `illegal` message in `why`.
template <typename F>
d::outputs attempt(F what, std::string& why) {
    why.clear();
    try {
        return what();
    } catch (const d::illegal& e) {
        why = e.what();
        return {};
    }
}

class eval_vs_clock : public ::testing::TestWithParam<unsigned> {}; // PREG

TEST_P(eval_vs_clock, bit_identical_on_random_operations) {
    const unsigned preg = GetParam();
    std::mt19937_64 rng(20240 + preg);
    unsigned compared = 0, rejected = 0, wide = 0;
    for (const named& cfg : configurations()) {
        SCOPED_TRACE(cfg.name);
        const d::attributes at = transparent(cfg.attr, preg);
        d::slice ref(at);  // driven through its ports and clock()
        d::slice fast(at); // eval() only
        const std::vector<d::inputs> legal = legal_controls(ref);
        const std::vector<d::inputs> ordinary = ordinary_controls(ref);
        ASSERT_FALSE(legal.empty());
        ASSERT_FALSE(ordinary.empty());
        std::vector<d::inputs> working;
        for (int n = 0; n < 20000; ++n) {
            // A new working set of a few operations now and then, as a schedule changes.
            if (n % 500 == 0) {
                working.clear();
                for (unsigned k = 1 + rng() % 8; k-- > 0;)
                    working.push_back(rng() % 2 ? legal[rng() % legal.size()]
                                                : ordinary[rng() % ordinary.size()]);
            }
            d::inputs op;
            switch (rng() % 16) {
            case 0: // anything at all, most of it illegal
                op = controls(static_cast<uint8_t>(rng() % 128), static_cast<uint8_t>(rng() % 16),
                              static_cast<uint8_t>(rng() % 32), static_cast<uint8_t>(rng() % 8));
                break;
            case 1: // a control wider than its port
                op = controls(static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                              static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()));
                break;
            case 2:
                op = legal[rng() % legal.size()];
                break;
            default:
                op = working[rng() % working.size()];
            }
            op = with_data(rng, op);
            // eval() ignores the port, enable and reset members: give them nonsense.
            fast.in = with_data(rng, controls(0x70, 0x9, 0, 0));
            fast.ce.p = false;
            fast.rst.p = true;

            std::string why_ref, why_fast;
            const d::outputs want = attempt(
                [&] {
                    ref.in = op;
                    ref.clock();
                    return ref.out();
                },
                why_ref);
            const d::outputs got = attempt([&] { return fast.eval(op); }, why_fast);
            ASSERT_EQ(why_fast, why_ref) << "step " << n << " " << describe(op);
            ASSERT_EQ(fast.check(op), why_ref) << "step " << n << " " << describe(op);
            if (!why_ref.empty()) {
                ++rejected;
                wide += why_ref.find(" bits, got ") != std::string::npos;
                continue;
            }
            ASSERT_TRUE(same(got, want)) << "step " << n << " " << describe(op) << "\n  eval  "
                                         << text(got) << "\n  clock " << text(want);
            ASSERT_TRUE(same(fast.p_reg(), ref.p_reg())) << "step " << n;
            ++compared;
        }
    }
    // The draw reaches both verdicts, and port-width rejections.
    EXPECT_GT(compared, 200000u);
    EXPECT_GT(rejected, 10000u);
    EXPECT_GT(wide, 2000u);
}

INSTANTIATE_TEST_SUITE_P(preg, eval_vs_clock, ::testing::Values(1u, 0u),
                         [](const ::testing::TestParamInfo<unsigned>& p) {
                             return "preg" + std::to_string(p.param);
                         });

// A slice with its registers on gives the same eval() as the transparent one wherever both
// accept the operation (they differ only where UG369 needs the registers, e.g. A1, or A:B with
// USE_MULT = MULTIPLY).
TEST(eval, register_attributes_do_not_change_the_function) {
    std::mt19937_64 rng(77);
    for (const named& cfg : configurations()) {
        SCOPED_TRACE(cfg.name);
        d::slice regs(cfg.attr), flat(transparent(cfg.attr, cfg.attr.preg));
        const std::vector<d::inputs> legal = legal_controls(regs);
        for (int n = 0; n < 5000; ++n) {
            d::inputs op = legal[rng() % legal.size()];
            if (!flat.check(op).empty()) continue;
            op = with_data(rng, op);
            const d::outputs x = regs.eval(op), y = flat.eval(op);
            ASSERT_TRUE(same(x, y)) << describe(op) << "\n  " << text(x) << "\n  " << text(y);
        }
    }
}

// A verdict cached for one control tuple does not leak to another that shares its cache slot,
// and the same illegal operation throws the same message every time.
TEST(eval, illegal_operations_throw_every_time) {
    d::slice s;
    d::inputs ok = controls(d::opmode::m | d::opmode::z_p, 0, 0, 0);
    d::inputs bad = controls(d::opmode::x_m, 0, 0, 0);
    d::inputs wide = controls(0x80, 0, 0, 0);
    const std::string why = s.check(bad);
    ASSERT_FALSE(why.empty());
    for (int n = 0; n < 100; ++n) {
        ok.a = static_cast<uint32_t>(n);
        ok.b = 3;
        EXPECT_NO_THROW(s.eval(ok));
        try {
            s.eval(bad);
            FAIL() << "no exception";
        } catch (const d::illegal& e) {
            EXPECT_EQ(e.what(), why);
        }
        EXPECT_THROW(s.eval(wide), d::illegal);
    }
    // 100 products of 3 * n, accumulated; the throws left P alone.
    EXPECT_EQ(s.p_reg().p, 3u * (99 * 100 / 2));
}

} // namespace

// eval_each() is n eval() calls with one configuration and the batch's A and B: on every
// configuration, over the legal and ordinary tuples with data at the edges, batches of random
// lengths must leave the same outputs and P stage as the calls one by one (interleaved with
// single eval()s of other tuples, so that batches also meet evicted and refilled cache slots),
// and an illegal tuple must throw the same message without changing P.
TEST(eval, eval_each_is_eval_on_each_operand) {
    std::mt19937_64 rng(4242);
    unsigned batches = 0, ops = 0, rejected = 0;
    for (const named& cfg : configurations()) {
        SCOPED_TRACE(cfg.name);
        for (const unsigned preg : {1u, 0u}) {
            const d::attributes at = transparent(cfg.attr, preg);
            d::slice one(at), each(at);
            const std::vector<d::inputs> legal = legal_controls(one);
            const std::vector<d::inputs> ordinary = ordinary_controls(one);
            for (int n = 0; n < 1500; ++n) {
                d::inputs op;
                switch (rng() % 8) {
                case 0: // anything at all, most of it illegal
                    op = controls(
                        static_cast<uint8_t>(rng() % 128), static_cast<uint8_t>(rng() % 16),
                        static_cast<uint8_t>(rng() % 32), static_cast<uint8_t>(rng() % 8));
                    break;
                case 1:
                case 2:
                    op = legal[rng() % legal.size()];
                    break;
                default:
                    op = ordinary[rng() % ordinary.size()];
                }
                op = with_data(rng, op);
                std::vector<d::slice::ab_ports> ports(1 + rng() % 12);
                for (auto& p : ports) {
                    p.a = static_cast<uint32_t>(edgy(rng, 30));
                    p.b = static_cast<uint32_t>(edgy(rng, 18));
                }
                // The same operations one at a time, A and B on the ports the slice reads.
                const bool cascade_a = at.a_input == d::input_source::cascade;
                const bool cascade_b = at.b_input == d::input_source::cascade;
                std::string why_one, why_each;
                const d::outputs want = attempt(
                    [&] {
                        d::outputs o;
                        for (const auto& p : ports) {
                            d::inputs k = op;
                            (cascade_a ? k.acin : k.a) = p.a;
                            (cascade_b ? k.bcin : k.b) = p.b;
                            o = one.eval(k);
                        }
                        return o;
                    },
                    why_one);
                const d::outputs before = each.p_reg();
                const d::outputs got = attempt(
                    [&] { return each.eval_each(op, ports.data(), ports.size()); }, why_each);
                ASSERT_EQ(why_each, why_one) << "batch " << n << " " << describe(op);
                if (!why_one.empty()) {
                    ASSERT_TRUE(same(each.p_reg(), before)) << "batch " << n;
                    ++rejected;
                    continue;
                }
                ASSERT_TRUE(same(got, want)) << "batch " << n << " " << describe(op) << "\n  each "
                                             << text(got) << "\n  eval " << text(want);
                ASSERT_TRUE(same(each.p_reg(), one.p_reg())) << "batch " << n;
                ++batches;
                ops += unsigned(ports.size());
                // A single operation of another tuple between batches, on both slices.
                d::inputs other = with_data(rng, legal[rng() % legal.size()]);
                ASSERT_TRUE(same(each.eval(other), one.eval(other))) << "after batch " << n;
            }
        }
    }
    EXPECT_GT(batches, 20000u);
    EXPECT_GT(ops, 100000u);
    EXPECT_GT(rejected, 1000u);
}

// eval_chain() of a plan_chain() is eval() of its head (A and B from the first ports) and then
// eval_each() of the other operations: on every configuration, random heads and tuples
// (illegal ones among them) and chains of 1 to 12, the same outputs and P stage as those
// calls, or plan_chain's same message (the head's first) with P unchanged.
TEST(eval, eval_chain_is_eval_then_eval_each) {
    std::mt19937_64 rng(2612);
    unsigned chains = 0, rejected = 0;
    for (const named& cfg : configurations()) {
        SCOPED_TRACE(cfg.name);
        const d::attributes at = transparent(cfg.attr, 1);
        d::slice one(at), chain(at);
        const std::vector<d::inputs> legal = legal_controls(one);
        const std::vector<d::inputs> ordinary = ordinary_controls(one);
        const auto pick = [&] {
            d::inputs op;
            switch (rng() % 6) {
            case 0:
                op = controls(static_cast<uint8_t>(rng() % 128), static_cast<uint8_t>(rng() % 16),
                              static_cast<uint8_t>(rng() % 32), static_cast<uint8_t>(rng() % 8));
                break;
            case 1:
                op = legal[rng() % legal.size()];
                break;
            default:
                op = ordinary[rng() % ordinary.size()];
            }
            return with_data(rng, op);
        };
        const bool cascade_a = at.a_input == d::input_source::cascade;
        const bool cascade_b = at.b_input == d::input_source::cascade;
        for (int n = 0; n < 800; ++n) {
            const d::inputs head = pick(), op = pick();
            std::vector<d::slice::ab_ports> ports(1 + rng() % 12);
            for (auto& p : ports) {
                p.a = static_cast<uint32_t>(edgy(rng, 30));
                p.b = static_cast<uint32_t>(edgy(rng, 18));
            }
            const d::inputs other = with_data(rng, legal[rng() % legal.size()]);
            std::string why_one, why_chain;
            const d::outputs want = attempt(
                [&] {
                    // plan_chain throws for either tuple, the head's first, before any
                    // operation.
                    const std::string head_why = one.check(head);
                    if (!head_why.empty()) throw d::illegal(head_why);
                    const std::string op_why = one.check(op);
                    if (!op_why.empty()) throw d::illegal(op_why);
                    one.eval(other);
                    d::inputs h = head;
                    (cascade_a ? h.acin : h.a) = ports[0].a;
                    (cascade_b ? h.bcin : h.b) = ports[0].b;
                    d::outputs o = one.eval(h);
                    if (ports.size() > 1) o = one.eval_each(op, ports.data() + 1, ports.size() - 1);
                    return o;
                },
                why_one);
            const d::outputs before = chain.p_reg();
            const d::outputs got = attempt(
                [&] {
                    // Planned afresh each time (a plan's tuples are copies: later lookups of
                    // other tuples do not disturb it), and used on a slice whose cache has
                    // moved on since: between, eval() of another tuple.
                    const d::slice::chain plan = chain.plan_chain(head, op);
                    chain.eval(other);
                    return chain.eval_chain(plan, head, op, ports.data(), ports.size());
                },
                why_chain);
            ASSERT_EQ(why_chain, why_one) << "chain " << n;
            if (!why_one.empty()) {
                ASSERT_TRUE(same(chain.p_reg(), before)) << "chain " << n;
                ++rejected;
                continue;
            }
            ASSERT_TRUE(same(got, want))
                << "chain " << n << " " << describe(head) << " then " << describe(op)
                << "\n  chain " << text(got) << "\n  eval " << text(want);
            ASSERT_TRUE(same(chain.p_reg(), one.p_reg())) << "chain " << n;
            ++chains;
        }
    }
    EXPECT_GT(chains, 5000u);
    EXPECT_GT(rejected, 300u);
}
