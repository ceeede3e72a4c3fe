#include "models/dsp48e1/score_datapath.hpp"

#include "models/dsp48e1/four12.hpp"

#include <stdexcept>

namespace lnt::models::dsp48e1 {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t m_only = dsp::opmode::m | dsp::opmode::z_0;     // P = M
constexpr uint8_t c_plus_m = dsp::opmode::m | dsp::opmode::z_c;   // P = C + M
constexpr uint8_t p_plus_m = dsp::opmode::m | dsp::opmode::z_p;   // P = P + M
constexpr uint8_t p_plus_c = dsp::opmode::x_p | dsp::opmode::z_c; // P = C + P

// e_i = (2 if off-diagonal) d_a * d_b, sym3 order 00 01 02 11 12 22.
constexpr struct {
    unsigned a, b, shift;
} terms[6] = {{0, 0, 0}, {0, 1, 1}, {0, 2, 1}, {1, 1, 0}, {1, 2, 1}, {2, 2, 0}};

constexpr i128 bound_limit = i128(1) << 68;
} // namespace

dsp48e1::attributes score_slices::d_attributes() {
    return four12_subtract_attributes();
}

dsp48e1::attributes score_slices::m_attributes() {
    return dsp48e1::attributes{}; // USE_MULT = MULTIPLY, ONE48
}

unsigned score_slices::verdict_cycles() const {
    return d->latency() + e->latency() + l->latency() + h->latency() + 5;
}

i128 score_registers::bound(int64_t th, i128 dcms, int64_t w) {
    i128 num;
    if (__builtin_mul_overflow(dcms, i128(th), &num)) return dcms > 0 ? bound_limit : -bound_limit;
    i128 q = num / w;
    if (q * w != num && num < 0) --q; // floor
    return q > bound_limit ? bound_limit : (q < -bound_limit ? -bound_limit : q);
}

score_registers score_registers::load(const score_model& m, int64_t th) {
    score_registers r;
    r.mu_lanes = uint32_t(four12_lanes(m.mu[0] & 0xff, m.mu[1] & 0xff, m.mu[2] & 0xff));
    for (std::size_t i = 0; i < 6; ++i) {
        const int64_t a = m.acms.e[i];
        r.lo[i] = uint32_t(a) & 0xffffff;
        r.hi[i] = uint32_t(dsp::bits(a >> 24, 25));
    }
    const i128 k = -(bound(th, m.dcms, m.w) + 1);
    r.k_lo = uint32_t(uint64_t(k) & 0xffffff);
    r.k_hi = dsp::bits(int64_t(k >> 24), 48);
    return r;
}

bool score_model_accepts(score_slices& sl, const score_registers& m, uint64_t px, uint64_t s) {
    const unsigned lD = sl.d->latency(), lE = sl.e->latency(), lL = sl.l->latency();
    uint64_t ready = 0;
    const dsp::outputs dp = sl.d->issue(lanes_minus(px, m.mu_lanes), s, ready);
    int64_t d[3];
    for (unsigned k = 0; k < 3; ++k) d[k] = lane_of(dp, k);
    uint64_t e[6];
    for (unsigned i = 0; i < 6; ++i) {
        dsp::inputs eo;
        eo.opmode = m_only;
        eo.alumode = dsp::alumode::add;
        eo.a = uint32_t(dsp::bits(d[terms[i].a] * (int64_t(1) << terms[i].shift), 30));
        eo.b = uint32_t(dsp::bits(d[terms[i].b], 18));
        e[i] = sl.e->issue(eo, s + lD + i, ready).p & 0x3ffff;
    }
    dsp::outputs lo;
    for (unsigned i = 0; i < 6; ++i) {
        dsp::inputs lo_op;
        lo_op.opmode = i == 0 ? c_plus_m : p_plus_m;
        lo_op.alumode = dsp::alumode::add;
        lo_op.a = m.lo[i];
        lo_op.b = uint32_t(e[i]);
        lo_op.c = m.k_lo;
        lo = sl.l->issue(lo_op, s + lD + lE + i, ready);
    }
    const uint64_t h0 = s + lD + lE + lL - 1; // e_i through a delay line of lL - 1 registers
    for (unsigned i = 0; i < 6; ++i) {
        dsp::inputs hi_op;
        hi_op.opmode = i == 0 ? c_plus_m : p_plus_m;
        hi_op.alumode = dsp::alumode::add;
        hi_op.a = m.hi[i];
        hi_op.b = uint32_t(e[i]);
        hi_op.c = m.k_hi;
        sl.h->issue(hi_op, h0 + i, ready);
    }
    dsp::inputs carry;
    carry.opmode = p_plus_c;
    carry.alumode = dsp::alumode::add;
    carry.c = dsp::bits(lo.p_signed() >> 24, 48); // P[47:24], sign-extended: wiring
    const dsp::outputs hp = sl.h->issue(carry, h0 + 6, ready);
    if (ready != s + sl.verdict_cycles())
        throw std::logic_error("scoring module: a model's slot collided on a slice");
    return (hp.p >> 47) & 1;
}

} // namespace lnt::models::dsp48e1
