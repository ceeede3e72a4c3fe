#include "models/coproc/rgbv.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t difference = dsp::opmode::x_ab | dsp::opmode::y_0 | dsp::opmode::z_c;
constexpr uint8_t square = dsp::opmode::m | dsp::opmode::z_0;            // P = A*B
constexpr uint8_t square_accumulate = dsp::opmode::m | dsp::opmode::z_p; // P = P + A*B
constexpr uint32_t max_pixels = 0xffffff;

// Four 12-bit lanes from bytes (A:B or C as a 48-bit bus).
uint64_t lanes12(const std::array<uint32_t, 4>& v) {
    uint64_t bus = 0;
    for (unsigned j = 0; j < 4; ++j) bus |= uint64_t{v[j] & 0xfff} << (12 * j);
    return bus;
}
} // namespace

rgbv::rgbv(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params,
                  {sub_attributes(), macc_attributes(), macc_attributes(), macc_attributes()}) {
    require_preg("the RGBV co-processor's MACC slices");
}

dsp48e1::attributes rgbv::sub_attributes() {
    dsp48e1::attributes a;
    a.use_mult = dsp::mult_usage::none;
    a.use_simd = dsp::simd_mode::four12;
    return a;
}

dsp48e1::attributes rgbv::macc_attributes() {
    dsp48e1::attributes a;
    a.use_mult = dsp::mult_usage::multiply;
    a.use_simd = dsp::simd_mode::one48;
    return a;
}

void rgbv::on_word(const fsl_word& w) {
    switch (state_) {
    case state::idle: {
        if (!w.control || opcode_of(w.data) != op_variance) reject(w, "(expected variance)");
        const uint32_t n = count_of(w.data);
        if (n == 0 || n > max_pixels)
            throw protocol_error(std::string(name()) + ": variance of " + std::to_string(n) +
                                 " pixels");
        begin_call("variance");
        bytes_ = uint64_t{n} * 3;
        words_ = (bytes_ + 3) / 4;
        word_ = 0;
        phase_ = 0;
        started_ = {};
        state_ = state::parameter;
        return;
    }
    case state::parameter: {
        if (w.control) reject(w, "(expected the means and shift of variance)");
        const unsigned s = (w.data >> 24) & 0x3f;
        if ((w.data >> 30) != 0 || s > 47)
            reject(w, "(the variance parameter: shift 0 .. 47 in [29:24], [31:30] 0)");
        shift_ = s;
        const uint32_t mu[3] = {w.data & 0xff, (w.data >> 8) & 0xff, (w.data >> 16) & 0xff};
        for (unsigned phi = 0; phi < 3; ++phi)
            mu_lanes_[phi] =
                lanes12({mu[phi % 3], mu[(phi + 1) % 3], mu[(phi + 2) % 3], mu[phi % 3]});
        state_ = state::pixels;
        return;
    }
    case state::pixels:
        if (w.control)
            reject(w, "(variance expects " + std::to_string(words_ - word_) + " more pixel words)");
        pixel_word(w.data);
        return;
    }
}

void rgbv::pixel_word(uint32_t data) {
    const unsigned valid = unsigned(std::min<uint64_t>(4, bytes_ - 4 * word_));
    // SUB: C - A:B in four 12-bit lanes.
    dsp::inputs sub;
    const uint64_t c = lanes12({data & 0xff, (data >> 8) & 0xff, (data >> 16) & 0xff, data >> 24});
    const uint64_t ab = mu_lanes_[phase_];
    sub.c = c;
    sub.a = static_cast<uint32_t>(ab >> 18);
    sub.b = static_cast<uint32_t>(ab & 0x3ffff);
    sub.opmode = difference;
    sub.alumode = dsp::alumode::subtract;
    uint64_t r = 0;
    const dsp::outputs d = issue(sub_slice, sub, cycle(), r);
    const uint64_t t = r - latency(sub_slice);
    // MACC: lanes 0..2 at r (three channels), lane 3 (channel phi again) at r + 1.
    for (unsigned j = 0; j < valid; ++j) {
        const unsigned k = (phase_ + j) % 3;
        const int64_t diff = dsp::sext(d.segment(dsp::simd_mode::four12, j), 12);
        dsp::inputs op;
        op.a = static_cast<uint32_t>(dsp::bits(diff, 30));
        op.b = static_cast<uint32_t>(dsp::bits(diff, 18));
        op.opmode = started_[k] ? square_accumulate : square;
        op.alumode = dsp::alumode::add;
        started_[k] = true;
        sum_[k] = issue(macc_slice(k), op, r, ready_[k]).p;
        // It read slice 0's P: that must still hold this word's differences.
        if (ready_[k] - latency(macc_slice(k)) > r + 1)
            throw std::logic_error(std::string(name()) + ": a MACC slice missed its lane");
    }
    // Lane 3 reads slice 0's P at r + 1: the next subtraction issues at t + 2 at the earliest.
    if (valid == 4) busy_until(t + 1);
    ++word_;
    phase_ = (phase_ + 1) % 3;
    if (word_ < words_) return;
    for (unsigned k = 0; k < channels; ++k)
        send(static_cast<uint32_t>(sum_[k] >> shift_), k + 1 == channels, ready_[k]);
    state_ = state::idle;
}

} // namespace lnt::models::coproc
