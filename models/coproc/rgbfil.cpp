#include "models/coproc/rgbfil.hpp"

#include <algorithm>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

// An operation's controls and C, set once; A and B come with each chain (slice::eval_chain).
// The slice model reads the four control bytes as one word, which a store of one of them just
// before cannot forward to (a stall of some 15 cycles, per operation).
dsp::inputs operation(uint8_t opmode, uint64_t c = 0) {
    dsp::inputs op;
    op.opmode = opmode;
    op.alumode = dsp::alumode::add;
    op.c = c;
    return op;
}

// A:B from two 24-bit lanes: lane 1 in [47:24], lane 0 in [23:0].
constexpr uint64_t lanes(uint32_t lane0, uint32_t lane1) {
    return (uint64_t{lane1} << 24) | lane0;
}

// The wiring's shift of both lanes at once (no lane reaches 2^22, so none carries into the
// next), split into the A and B ports.
dsp::slice::ab_ports shifted(uint64_t ab, unsigned shift) {
    ab <<= shift;
    return {static_cast<uint32_t>(ab >> 18), static_cast<uint32_t>(ab & 0x3ffff)};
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
      accumulate_(operation(accumulate)),
      // C: the rounding, per lane.
      rounded_(operation(with_c, (uint64_t{128} << 24) | 128)), vertical_(planned(first_)),
      horizontal_(planned(rounded_)) {}

dsp::slice::chain rgbfil::planned(const dsp::inputs& head) {
    // Before the slice model's own verdict on accumulating without P: this names the parameter.
    require_preg("the RGBfil co-processor's tap chains");
    return slice(0).plan_chain(head, accumulate_);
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
        outputs_ = 0;
        out_bytes_ = 0;
        out_word_ = 0;
        return;
    }
    tap_word(w.data);
}

void rgbfil::on_burst(std::size_t n) {
    // The step of on_word, inline: a row is 5 W / 4 words.
    for (std::size_t k = 0; k < n; ++k) rgbfil::on_word(latch());
}

void rgbfil::group() {
    const uint64_t sums = vertical();
    const int g = group_++;
    if (g == 0)
        horizontal(0, false, sums);
    else
        horizontal(2 * g - 1, true, sums);
    if (group_ * 4 == width_) {
        horizontal(width_ / 2 - 1, false, sums); // the drain: the last output
        width_ = 0;
    }
}

uint64_t rgbfil::chain(const dsp::slice::chain& plan, const dsp::inputs& head,
                       const ab_ports (&ports)[6], uint64_t at, uint64_t& ready) {
    return slice(0).issue_chain(plan, head, accumulate_, ports, 6, at, ready).p;
}

uint64_t rgbfil::vertical() {
    // The five words arrived on the edges before cycle(); chain 1 (columns 0, 1) could start
    // as they came, but both chains read the tap registers, so the FSM takes no new word until
    // chain 2 has issued (its last read of them).
    const uint64_t at = cycle();
    const int x0 = group_ * 4;
    uint64_t ready = 0;
    for (unsigned pair = 0; pair < 2; ++pair) {
        // Each tap row's two columns of the pair, one a lane.
        uint64_t tap[taps];
        for (unsigned t = 0; t < taps; ++t) {
            const uint32_t word = words_[t] >> (16 * pair);
            tap[t] = lanes(word & 0xff, (word >> 8) & 0xff);
        }
        ab_ports ports[6];
        for (unsigned k = 0; k < 6; ++k)
            ports[k] = shifted(tap[kernel_ops[k].tap], kernel_ops[k].shift);
        const uint64_t p = chain(vertical_, first_, ports, at, ready);
        const std::size_t x = std::size_t(x0) + 2 * pair;
        vs_[x] = static_cast<uint32_t>(p & 0xffffff);
        vs_[x + 1] = static_cast<uint32_t>(p >> 24);
    }
    busy_until(ready - latency(0)); // the last read of the taps issues then
    return ready;
}

void rgbfil::horizontal(int j0, bool pair, uint64_t at) {
    // Lane 0: output j0 from v[2j0-2 .. 2j0+2]; lane 1: output j0+1 from v[2j0 .. 2j0+4].
    // Their sums are ready at `at`: each group's chains issue after the last group's, and the
    // columns an output reads end with the second chain's (or, at the borders, reflect into
    // the group's own).
    const bool inside = 2 * j0 - 2 >= 0 && 2 * j0 + 4 < width_;
    uint64_t tap[taps];
    for (unsigned t = 0; t < taps; ++t) {
        const int x = 2 * j0 - 2 + int(t);
        const uint32_t lo = inside ? vs_[std::size_t(x)] : vs_[column(x)];
        const uint32_t hi = pair ? (inside ? vs_[std::size_t(x + 2)] : vs_[column(x + 2)]) : 0;
        tap[t] = lanes(lo, hi);
    }
    ab_ports ports[6];
    for (unsigned k = 0; k < 6; ++k)
        ports[k] = shifted(tap[kernel_ops[k].tap], kernel_ops[k].shift);
    uint64_t ready = 0;
    const uint64_t p = chain(horizontal_, rounded_, ports, at, ready);
    emit(static_cast<uint8_t>((p & 0xffffff) >> 8), ready);
    if (pair) emit(static_cast<uint8_t>((p >> 24) >> 8), ready);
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
