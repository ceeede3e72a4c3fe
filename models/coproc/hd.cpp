#include "models/coproc/hd.hpp"

#include <algorithm>

namespace lnt::models::coproc {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t lanes_minus_ab = dsp::opmode::x_ab | dsp::opmode::z_c; // P = C - A:B
constexpr uint8_t c_minus_m = dsp::opmode::m | dsp::opmode::z_c;         // P = C - M

// Three 12-bit lanes (lane 3 zero) as FOUR12 operands.
constexpr uint64_t lanes(uint32_t l0, uint32_t l1, uint32_t l2) {
    return uint64_t(l0 & 0xfff) | uint64_t(l1 & 0xfff) << 12 | uint64_t(l2 & 0xfff) << 24;
}
} // namespace

hd::hd(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params, slice_attributes()), pixels_(counter("pixels")) {}

std::vector<dsp48e1::attributes> hd::slice_attributes() {
    dsp48e1::attributes d;
    d.use_mult = dsp::mult_usage::none;
    d.use_simd = dsp::simd_mode::four12;
    dsp48e1::attributes q; // USE_MULT = MULTIPLY, ONE48
    return {d, q, q, q};
}

void hd::on_word(const fsl_word& w) {
    if (w.control) {
        if (state_ != state::idle) reject(w, "(a command before the previous one's words)");
        const uint8_t op = opcode_of(w.data);
        const uint32_t n = count_of(w.data);
        if (op == op_set_stats) {
            if (n > 7)
                throw protocol_error(std::string(name()) + ": set_stats shift " +
                                     std::to_string(n) + " is not 0..7");
            pending_shift_ = n;
            stats_got_ = 0;
            state_ = state::stats;
            return;
        }
        if (op != op_row_sum) reject(w, "(expected set_stats or row_sum)");
        if (n == 0) throw protocol_error(std::string(name()) + ": row_sum of 0 columns");
        if (!have_stats_) throw protocol_error(std::string(name()) + ": row_sum before set_stats");
        begin_call("row_sum");
        cols_ = n;
        done_ = 0;
        words_left_ = (3 * n + 3) / 4;
        carry_ = 0;
        carried_ = 0;
        count_ = 0;
        last_ready_ = 0;
        state_ = state::row;
        return;
    }
    if (state_ == state::stats) {
        stats_word(w.data);
        return;
    }
    if (state_ != state::row) reject(w, "(no command in progress)");
    // data_in holds four bytes; the pixels they complete issue their D operation one a cycle.
    const uint64_t ready = cycle();
    const unsigned bytes = std::min(4u, 3 * (cols_ - done_) - carried_);
    uint64_t last_issue = ready;
    for (unsigned k = 0; k < bytes; ++k) {
        carry_ |= ((w.data >> (8 * k)) & 0xff) << (8 * carried_);
        if (++carried_ < 3) continue;
        const uint64_t at = std::max(ready, next_d_);
        pixel(carry_ & 0xff, (carry_ >> 8) & 0xff, carry_ >> 16, at);
        last_issue = at;
        carry_ = 0;
        carried_ = 0;
    }
    busy_until(last_issue);
    if (--words_left_ > 0) return;
    // The counter loaded the last g at last_ready_; data_out takes it on the next edge.
    state_ = state::idle;
    send(count_, true, last_ready_ + 1);
}

void hd::stats_word(uint32_t data) {
    stats_[stats_got_++] = data;
    if (stats_got_ < stats_words) return;
    shift_ = pending_shift_;
    const uint32_t mu = stats_[0];
    if (mu >> 24)
        throw protocol_error(std::string(name()) + ": set_stats mu' word has bits above 23");
    mu_lanes_ = uint32_t(lanes(mu & 0xff, (mu >> 8) & 0xff, (mu >> 16) & 0xff));
    for (int k = 0; k < 3; ++k) var_[std::size_t(k)] = int32_t(stats_[std::size_t(k) + 1]);
    have_stats_ = true;
    // A new generation of the simulator's cache.
    cache_.resize(std::size_t(1) << (3 * (8 - shift_)));
    if (++generation_ >= (1u << 31)) {
        std::fill(cache_.begin(), cache_.end(), 0u);
        generation_ = 1;
    }
    state_ = state::idle;
}

void hd::pixel(uint32_t r, uint32_t g, uint32_t b, uint64_t at) {
    ++pixels_;
    ++done_;
    next_d_ = at + 1;
    r >>= shift_;
    g >>= shift_;
    b >>= shift_;
    const unsigned bits = 8 - shift_;
    uint32_t& entry = cache_[(r << (2 * bits)) | (g << bits) | b];
    if ((entry >> 1) != generation_) {
        entry = (generation_ << 1) | (evaluate(r, g, b, at) ? 1 : 0);
    } else {
        for (std::size_t k = 0; k < 4; ++k) count_ops(k, 1); // the subtract and three squares
    }
    count_ += entry & 1;
    last_ready_ = at + latency(0) + latency(1);
}

bool hd::evaluate(uint32_t r, uint32_t g, uint32_t b, uint64_t d_issue) {
    dsp::inputs d;
    d.opmode = lanes_minus_ab;
    d.alumode = dsp::alumode::subtract;
    d.c = lanes(r, g, b);
    d.a = uint32_t(uint64_t(mu_lanes_) >> 18);
    d.b = mu_lanes_ & 0x3ffff;
    uint64_t ready = 0;
    const dsp::outputs dp = issue(0, d, d_issue, ready);
    bool not_ground = false;
    for (unsigned k = 0; k < 3; ++k) {
        const int64_t dk = dsp::sext(dp.segment(dsp::simd_mode::four12, k), 12);
        dsp::inputs q;
        q.opmode = c_minus_m;
        q.alumode = dsp::alumode::subtract;
        q.a = uint32_t(dsp::bits(dk, 30));
        q.b = uint32_t(dsp::bits(dk, 18));
        q.c = dsp::bits(var_[k], 48);
        uint64_t q_ready = 0;
        const dsp::outputs qp = issue(1 + k, q, ready, q_ready);
        not_ground = not_ground || ((qp.p >> 47) & 1);
    }
    return not_ground;
}

} // namespace lnt::models::coproc
