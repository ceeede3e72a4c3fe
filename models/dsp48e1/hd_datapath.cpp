#include "models/dsp48e1/hd_datapath.hpp"

namespace lnt::models::dsp48e1 {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t lanes_minus_ab = dsp::opmode::x_ab | dsp::opmode::z_c; // P = C - A:B
constexpr uint8_t c_minus_m = dsp::opmode::m | dsp::opmode::z_c;         // P = C - M

constexpr uint64_t lanes(uint32_t l0, uint32_t l1, uint32_t l2) {
    return uint64_t(l0 & 0xfff) | uint64_t(l1 & 0xfff) << 12 | uint64_t(l2 & 0xfff) << 24;
}
} // namespace

dsp48e1::attributes hd_slices::d_attributes() {
    dsp48e1::attributes d;
    d.use_mult = dsp::mult_usage::none;
    d.use_simd = dsp::simd_mode::four12;
    return d;
}

dsp48e1::attributes hd_slices::q_attributes() {
    return dsp48e1::attributes{}; // USE_MULT = MULTIPLY, ONE48
}

hd_registers hd_registers::load(const rgb3& mu_s, const rgb3& var_s) {
    hd_registers r;
    r.mu_lanes = uint32_t(
        lanes(uint32_t(mu_s[0]) & 0xff, uint32_t(mu_s[1]) & 0xff, uint32_t(mu_s[2]) & 0xff));
    for (std::size_t k = 0; k < 3; ++k) r.var[k] = var_s[k];
    return r;
}

bool hd_not_ground(hd_slices& s, const hd_registers& r, uint32_t t_r, uint32_t t_g, uint32_t t_b,
                   uint64_t at) {
    dsp::inputs d;
    d.opmode = lanes_minus_ab;
    d.alumode = dsp::alumode::subtract;
    d.c = lanes(t_r, t_g, t_b);
    d.a = uint32_t(uint64_t(r.mu_lanes) >> 18);
    d.b = r.mu_lanes & 0x3ffff;
    uint64_t ready = 0;
    const dsp::outputs dp = s.d->issue(d, at, ready);
    bool not_ground = false;
    for (unsigned k = 0; k < 3; ++k) {
        const int64_t dk = dsp::sext(dp.segment(dsp::simd_mode::four12, k), 12);
        dsp::inputs q;
        q.opmode = c_minus_m;
        q.alumode = dsp::alumode::subtract;
        q.a = uint32_t(dsp::bits(dk, 30));
        q.b = uint32_t(dsp::bits(dk, 18));
        q.c = dsp::bits(r.var[k], 48);
        uint64_t q_ready = 0;
        const dsp::outputs qp = s.q[k]->issue(q, ready, q_ready);
        not_ground = not_ground || ((qp.p >> 47) & 1);
    }
    return not_ground;
}

} // namespace lnt::models::dsp48e1
