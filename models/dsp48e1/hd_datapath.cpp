#include "models/dsp48e1/hd_datapath.hpp"

#include "models/dsp48e1/four12.hpp"

namespace lnt::models::dsp48e1 {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t c_minus_m = dsp::opmode::m | dsp::opmode::z_c; // P = C - M
} // namespace

dsp48e1::attributes hd_slices::d_attributes() {
    return four12_subtract_attributes();
}

dsp48e1::attributes hd_slices::q_attributes() {
    return dsp48e1::attributes{}; // USE_MULT = MULTIPLY, ONE48
}

hd_registers hd_registers::load(const rgb3& mu_s, const rgb3& var_s) {
    hd_registers r;
    r.mu_lanes = uint32_t(four12_lanes(mu_s[0] & 0xff, mu_s[1] & 0xff, mu_s[2] & 0xff));
    for (std::size_t k = 0; k < 3; ++k) r.var[k] = var_s[k];
    return r;
}

bool hd_not_ground(hd_slices& s, const hd_registers& r, uint32_t t_r, uint32_t t_g, uint32_t t_b,
                   uint64_t at) {
    uint64_t ready = 0;
    const dsp::outputs dp =
        s.d->issue(lanes_minus(four12_lanes(t_r, t_g, t_b), r.mu_lanes), at, ready);
    bool not_ground = false;
    for (unsigned k = 0; k < 3; ++k) {
        const int64_t dk = lane_of(dp, k);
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
