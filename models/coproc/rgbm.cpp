#include "models/coproc/rgbm.hpp"

#include <algorithm>
#include <string>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t first = dsp::opmode::x_ab | dsp::opmode::y_c | dsp::opmode::z_0; // A:B + C
constexpr uint8_t accumulate = dsp::opmode::x_ab | dsp::opmode::y_c | dsp::opmode::z_p;
constexpr uint32_t max_pixels = 0xffffff; // the command's count field
} // namespace

rgbm::rgbm(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params, {slice_attributes(), slice_attributes(), slice_attributes()}) {
    require_preg("the RGBM co-processor's channel sums");
}

dsp48e1::attributes rgbm::slice_attributes() {
    dsp48e1::attributes a;
    a.use_mult = dsp::mult_usage::none;
    a.use_simd = dsp::simd_mode::one48;
    return a;
}

void rgbm::on_word(const fsl_word& w) {
    switch (state_) {
    case state::idle: {
        if (!w.control || opcode_of(w.data) != op_mean) reject(w, "(expected mean)");
        const uint32_t n = count_of(w.data);
        if (n == 0 || n > max_pixels)
            throw protocol_error(std::string(name()) + ": mean of " + std::to_string(n) +
                                 " pixels");
        begin_call("mean");
        bytes_ = uint64_t{n} * 3;
        words_ = (bytes_ + 3) / 4;
        word_ = 0;
        phase_ = 0;
        state_ = state::parameter;
        return;
    }
    case state::parameter:
        if (w.control) reject(w, "(expected the shift of mean)");
        if (w.data > 47)
            throw protocol_error(std::string(name()) + ": mean shift word " +
                                 std::to_string(w.data) + " (the shift is 0 .. 47)");
        shift_ = w.data;
        state_ = state::pixels;
        return;
    case state::pixels:
        if (w.control)
            reject(w, "(mean expects " + std::to_string(words_ - word_) + " more pixel words)");
        pixel_word(w.data);
        return;
    }
}

void rgbm::pixel_word(uint32_t data) {
    // Lanes of this word still inside the ROI's 3n bytes.
    const uint64_t left = bytes_ - 4 * word_;
    const unsigned valid = unsigned(std::min<uint64_t>(4, left));
    const auto lane = [&](unsigned j) -> uint32_t {
        return j < valid ? (data >> (8 * j)) & 0xff : 0; // clear_reg for a disabled lane
    };
    for (unsigned k = 0; k < channels; ++k) {
        dsp::inputs op;
        op.a = 0; // A:B[47:18]: the byte is in B
        op.b = lane((k + 3 - phase_) % 3);
        op.c = phase_ == k ? lane(3) : 0;
        op.opmode = word_ == 0 ? first : accumulate;
        op.alumode = dsp::alumode::add;
        sum_[k] = issue(k, op, cycle(), ready_[k]).p;
    }
    ++word_;
    phase_ = (phase_ + 1) % 3;
    if (word_ < words_) return;
    // The last word: the three sums through the shift mux into the result registers, sent
    // one a cycle from when each is ready.
    for (unsigned k = 0; k < channels; ++k)
        send(static_cast<uint32_t>(sum_[k] >> shift_), k + 1 == channels, ready_[k]);
    state_ = state::idle;
}

} // namespace lnt::models::coproc
