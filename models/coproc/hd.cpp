#include "models/coproc/hd.hpp"

#include <algorithm>

namespace lnt::models::coproc {

hd::hd(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params, slice_attributes()), slices_{&slice(0),
                                                             {&slice(1), &slice(2), &slice(3)}},
      pixels_(counter("pixels")) {}

std::vector<dsp48e1::attributes> hd::slice_attributes() {
    const dsp48e1::attributes q = dsp48e1::hd_slices::q_attributes();
    return {dsp48e1::hd_slices::d_attributes(), q, q, q};
}

void hd::on_burst(std::size_t n) {
    // The step of on_word, called directly (no virtual call a word): a row's pixels come in
    // bursts of a FIFO's depth.
    for (std::size_t k = 0; k < n; ++k) hd::on_word(latch());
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
        if (!memo_.renewed())
            throw protocol_error(std::string(name()) + ": row_sum before set_stats");
        begin_call("row_sum");
        row_.start(n);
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
    uint64_t last_issue = ready;
    const bool last = row_.take(w.data, [&](uint32_t, uint32_t r, uint32_t g, uint32_t b) {
        const uint64_t at = std::max(ready, next_d_);
        pixel(r, g, b, at);
        last_issue = at;
    });
    busy_until(last_issue);
    if (!last) return;
    // The counter loaded the last g at last_ready_; data_out takes it on the next edge.
    state_ = state::idle;
    send(count_, true, last_ready_ + 1);
}

void hd::stats_word(uint32_t data) {
    stats_[stats_got_++] = data;
    if (stats_got_ < stats_words) return;
    const uint32_t mu = stats_[0];
    if (mu >> 24)
        throw protocol_error(std::string(name()) + ": set_stats mu' word has bits above 23");
    regs_ = dsp48e1::hd_registers::load(
        {int32_t(mu & 0xff), int32_t((mu >> 8) & 0xff), int32_t((mu >> 16) & 0xff)},
        {int32_t(stats_[1]), int32_t(stats_[2]), int32_t(stats_[3])});
    memo_.renew(int(pending_shift_));
    state_ = state::idle;
}

void hd::pixel(uint32_t r, uint32_t g, uint32_t b, uint64_t at) {
    ++pixels_;
    next_d_ = at + 1;
    const bool not_ground = memo_.verdict(
        r, g, b,
        [&](uint32_t rs, uint32_t gs, uint32_t bs) {
            return dsp48e1::hd_not_ground(slices_, regs_, rs, gs, bs, at);
        },
        [&] {
            for (std::size_t k = 0; k < 4; ++k) count_ops(k, 1); // the subtract, three squares
        });
    count_ += not_ground ? 1 : 0;
    last_ready_ = at + latency(0) + latency(1);
}

} // namespace lnt::models::coproc
