#include "models/coproc/rgbfil.hpp"

#include <algorithm>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

// An operation's controls and C, set once: the loops below store only A and B into it. The
// slice model reads the four control bytes as one word, which a store of one of them just
// before cannot forward to (a stall of some 15 cycles, per operation).
dsp::inputs operation(uint8_t opmode, uint64_t c = 0) {
    dsp::inputs op;
    op.opmode = opmode;
    op.alumode = dsp::alumode::add;
    op.c = c;
    return op;
}

// A:B from two 24-bit lanes: lane 1 in [47:24], lane 0 in [23:0].
void set_lanes(dsp::inputs& op, uint32_t lane0, uint32_t lane1) {
    const uint64_t ab = (uint64_t{lane1} << 24) | lane0;
    op.a = static_cast<uint32_t>(ab >> 18);
    op.b = static_cast<uint32_t>(ab & 0x3ffff);
}

constexpr uint8_t first = dsp::opmode::x_ab | dsp::opmode::z_0;      // P = A:B
constexpr uint8_t accumulate = dsp::opmode::x_ab | dsp::opmode::z_p; // P = P + A:B
constexpr uint8_t with_c = dsp::opmode::x_ab | dsp::opmode::z_c;     // P = C + A:B

// The kernel [1 4 6 4 1] as shifts: one operation per shift, two for the 6.
constexpr struct {
    unsigned tap, shift;
} kernel_ops[6] = {{0, 0}, {1, 2}, {2, 2}, {2, 1}, {3, 2}, {4, 0}};
} // namespace

rgbfil::rgbfil(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params, {slice_attributes()}), first_(operation(first)),
      accumulate_(operation(accumulate)), rounded_(operation(with_c, (uint64_t{128} << 24) | 128)) {
    // C: the rounding, per lane.
    require_preg("the RGBfil co-processor's tap chains");
}

dsp48e1::attributes rgbfil::slice_attributes() {
    dsp48e1::attributes a;
    a.use_mult = dsp::mult_usage::none;
    a.use_simd = dsp::simd_mode::two24;
    return a;
}

std::size_t rgbfil::column(int x) const {
    if (x < 0) x = -x;
    if (x >= width_) x = 2 * width_ - 2 - x;
    return std::size_t(x);
}

void rgbfil::on_word(const fsl_word& w) {
    if (w.control) {
        if (width_ || opcode_of(w.data) != op_filter_row) reject(w, "(expected filter_row)");
        const uint32_t W = count_of(w.data);
        if (W < 8 || W % 8)
            throw protocol_error(std::string(name()) + ": filter_row width " + std::to_string(W) +
                                 " is not a positive multiple of 8");
        begin_call("filter_row");
        width_ = int(W);
        group_ = 0;
        tap_ = 0;
        // No clearing: a group's vertical sums are written before any horizontal reads them.
        vs_.resize(W);
        vs_ready_.resize(W);
        outputs_ = 0;
        out_bytes_ = 0;
        out_word_ = 0;
        return;
    }
    if (!width_) reject(w, "(no filter_row in progress)");
    words_[tap_++] = w.data;
    if (tap_ < taps) return;
    tap_ = 0;
    vertical();
    const int g = group_++;
    if (g == 0)
        horizontal(0, false);
    else
        horizontal(2 * g - 1, true);
    if (group_ * 4 == width_) {
        horizontal(width_ / 2 - 1, false); // the drain: the last output
        width_ = 0;
    }
}

void rgbfil::vertical() {
    // The five words arrived on the edges before cycle(); chain 1 (columns 0, 1) could start
    // as they came, but both chains read the tap registers, so the FSM takes no new word until
    // chain 2 has issued (its last read of them).
    const uint64_t at = cycle();
    const int x0 = group_ * 4;
    for (unsigned pair = 0; pair < 2; ++pair) {
        uint64_t ready = 0;
        dsp::outputs o;
        for (unsigned k = 0; k < 6; ++k) {
            const uint32_t word = words_[kernel_ops[k].tap];
            const uint32_t lo = (word >> (16 * pair)) & 0xff;
            const uint32_t hi = (word >> (16 * pair + 8)) & 0xff;
            const unsigned s = kernel_ops[k].shift;
            dsp::inputs& op = k == 0 ? first_ : accumulate_;
            set_lanes(op, lo << s, hi << s);
            o = issue(0, op, at, ready);
        }
        const int x = x0 + int(2 * pair);
        vs_[std::size_t(x)] = static_cast<uint32_t>(o.segment(dsp::simd_mode::two24, 0));
        vs_[std::size_t(x + 1)] = static_cast<uint32_t>(o.segment(dsp::simd_mode::two24, 1));
        vs_ready_[std::size_t(x)] = vs_ready_[std::size_t(x + 1)] = ready;
        if (pair == 1) busy_until(ready - latency(0)); // the last read of the taps issues then
    }
}

void rgbfil::horizontal(int j0, bool pair) {
    // Lane 0: output j0 from v[2j0-2 .. 2j0+2]; lane 1: output j0+1 from v[2j0 .. 2j0+4].
    uint64_t at = 0;
    for (int t = 0; t < 5; ++t) {
        at = std::max(at, vs_ready_[column(2 * j0 - 2 + t)]);
        if (pair) at = std::max(at, vs_ready_[column(2 * j0 + t)]);
    }
    uint64_t ready = 0;
    dsp::outputs o;
    for (unsigned k = 0; k < 6; ++k) {
        const int t = int(kernel_ops[k].tap);
        const unsigned s = kernel_ops[k].shift;
        const uint32_t lo = vs_[column(2 * j0 - 2 + t)] << s;
        const uint32_t hi = pair ? vs_[column(2 * j0 + t)] << s : 0;
        dsp::inputs& op = k == 0 ? rounded_ : accumulate_;
        set_lanes(op, lo, hi);
        o = issue(0, op, at, ready);
    }
    emit(static_cast<uint8_t>(o.segment(dsp::simd_mode::two24, 0) >> 8), ready);
    if (pair) emit(static_cast<uint8_t>(o.segment(dsp::simd_mode::two24, 1) >> 8), ready);
}

void rgbfil::emit(uint8_t value, uint64_t ready) {
    out_word_ |= uint32_t{value} << (8 * out_bytes_);
    out_ready_ = std::max(out_ready_, ready);
    ++outputs_;
    if (++out_bytes_ < 4) return;
    send(out_word_, outputs_ == width_ / 2, out_ready_);
    out_word_ = 0;
    out_bytes_ = 0;
    out_ready_ = 0;
}

} // namespace lnt::models::coproc
