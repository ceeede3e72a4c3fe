#include "models/coproc/s.hpp"

#include "models/dsp48e1/four12.hpp"

#include <algorithm>

namespace lnt::models::coproc {

namespace {

unsigned pipes_of(const config::scope& params) {
    return unsigned(params.get_int(
        "pipes", 2, 1, 16,
        "S co-processor: parallel model pipelines (four DSP48E1 slices each); a pixel costs "
        "ceil(models / pipes) * 7 cycles (models/coproc/s.hpp)"));
}
} // namespace

scorer::scorer(const sc_core::sc_module_name& name, const config::scope& params)
    : coprocessor(name, params, slice_attributes(pipes_of(params))), lD_(latency(0)),
      lE_(latency(1)), lL_(latency(2)), lH_(latency(3)), pixels_(counter("pixels")),
      slots_(counter("slots")), model_tests_(counter("model_tests")) {
    require_preg("the S co-processor's L and H slices");
}

std::vector<dsp48e1::attributes> scorer::slice_attributes(unsigned pipes) {
    const dsp48e1::attributes d = dsp48e1::score_slices::d_attributes();
    const dsp48e1::attributes m = dsp48e1::score_slices::m_attributes(); // E, L, H
    std::vector<dsp48e1::attributes> all;
    for (unsigned p = 0; p < pipes; ++p) all.insert(all.end(), {d, m, m, m});
    return all;
}

unsigned scorer::verdict_cycles() const {
    return lD_ + lE_ + lL_ + lH_ + 5;
}

void scorer::on_burst(std::size_t n) {
    // The step of on_word, called directly (no virtual call a word): a row's pixels come in
    // bursts of a FIFO's depth.
    for (std::size_t k = 0; k < n; ++k) scorer::on_word(latch());
}

void scorer::on_word(const fsl_word& w) {
    if (w.control) {
        if (state_ != state::idle) reject(w, "(a command before the previous one's words)");
        const uint8_t op = opcode_of(w.data);
        const uint32_t n = count_of(w.data);
        if (op == op_load_models) {
            const unsigned m = n & 0xff, shift = (n >> 8) & 0xff;
            if (m > max_models || shift > 7 || (n >> 16))
                throw protocol_error(std::string(name()) + ": load_models " + std::to_string(m) +
                                     " models, shift " + std::to_string(shift) + " (at most " +
                                     std::to_string(max_models) + ", shift 0..7)");
            pending_m_ = m;
            pending_shift_ = shift;
            load_got_ = 0;
            loading_.clear();
            state_ = state::load;
            if (m == 0) load_word(0); // nothing follows: take the empty set now
            return;
        }
        if (op != op_score_row) reject(w, "(expected load_models or score_row)");
        if (n == 0) throw protocol_error(std::string(name()) + ": score_row of 0 pixels");
        if (!memo_.renewed())
            throw protocol_error(std::string(name()) + ": score_row before load_models");
        begin_call("score_row");
        row_.start(n);
        out_word_ = 0;
        out_final_ = 0;
        state_ = state::row;
        return;
    }
    if (state_ == state::load) {
        load_word(w.data);
        return;
    }
    if (state_ != state::row) reject(w, "(no command in progress)");
    const uint64_t ready = cycle();
    last_start_ = ready;
    const bool last = row_.take(w.data, [&](uint32_t index, uint32_t r, uint32_t g, uint32_t b) {
        pixel(index, r, g, b, ready);
    });
    // The last D operation reading data_in issues at last_start_.
    busy_until(last_start_);
    if (last) state_ = state::idle;
}

void scorer::load_word(uint32_t data) {
    if (pending_m_ > 0) {
        words_[load_got_++] = data;
        if (load_got_ < model_words) return;
        load_got_ = 0;
        model m;
        const uint32_t mu = words_[0];
        if (mu >> 24)
            throw protocol_error(std::string(name()) + ": load_models mu word has bits above 23");
        m.mu_lanes =
            uint32_t(dsp48e1::four12_lanes(mu & 0xff, (mu >> 8) & 0xff, (mu >> 16) & 0xff));
        for (unsigned i = 0; i < 6; ++i) {
            m.lo[i] = words_[1 + 2 * i] & 0xffffff;
            m.hi[i] = words_[2 + 2 * i] & 0x1ffffff;
        }
        m.k_lo = words_[13] & 0xffffff;
        m.k_hi = (uint64_t(words_[15] & 0xffff) << 32) | words_[14];
        loading_.push_back(m);
        if (loading_.size() < pending_m_) return;
    }
    count_remembered(); // the last models' (a row ends with its count; kept for any change)
    models_ = loading_;
    slots_a_pixel_ = (models_.size() + pipes() - 1) / pipes();
    // The operations a remembered verdict stands for, per slice: D 1, E 6, L 6, H 7 a model
    // on its pipe.
    remembered_ops_.clear();
    for (std::size_t pipe = 0; pipe < pipes(); ++pipe) {
        uint64_t on_pipe = 0;
        for (std::size_t k = pipe; k < models_.size(); k += pipes()) ++on_pipe;
        if (!on_pipe) continue;
        const std::size_t D = pipe * slices_per_pipe;
        remembered_ops_.insert(
            remembered_ops_.end(),
            {{D, on_pipe}, {D + 1, 6 * on_pipe}, {D + 2, 6 * on_pipe}, {D + 3, 7 * on_pipe}});
    }
    memo_.renew(int(pending_shift_));
    state_ = state::idle;
}

void scorer::pixel(uint32_t index, uint32_t r, uint32_t g, uint32_t b, uint64_t ready) {
    ++pixels_;
    const uint64_t c = slots_a_pixel_;
    uint64_t f = ready; // no model: the flag is 0 from the start
    bool navigable = false;
    if (c > 0) {
        const uint64_t first = std::max(ready, next_slot_);
        last_start_ = first + (c - 1) * ii;
        next_slot_ = last_start_ + ii;
        slots_ += c;
        model_tests_ += models_.size();
        f = last_start_ + verdict_cycles();
        navigable = memo_.verdict(
            r, g, b,
            [&](uint32_t rs, uint32_t gs, uint32_t bs) { return evaluate(rs, gs, bs, first); },
            [&] { ++remembered_pixels_; }); // the same operations, counted at the row's end
    }
    const unsigned k = index % 4;
    if (navigable) out_word_ |= 0xffu << (8 * k);
    out_final_ = std::max(out_final_, f);
    const bool last = index + 1 == row_.pixels();
    if (last) count_remembered(); // before the end signal reads the slices' counts
    if (k == 3 || last) {
        send(out_word_, last, out_final_ + 1);
        out_word_ = 0;
        out_final_ = 0;
    }
}

void scorer::count_remembered() {
    if (!remembered_pixels_) return;
    for (const auto& [slice, n] : remembered_ops_) count_ops(slice, n * remembered_pixels_);
    remembered_pixels_ = 0;
}

bool scorer::evaluate(uint32_t r, uint32_t g, uint32_t b, uint64_t first_slot) {
    // Every model through its pipe's slices, at the cycles of the schedule; navigable when any
    // sign is negative (the flag register's OR).
    const uint64_t px = dsp48e1::four12_lanes(r, g, b);
    bool any = false;
    // Model k on pipe k % pipes, in its slot k / pipes: counted along, not divided.
    const std::size_t pipes = this->pipes();
    std::size_t on = 0, slot = 0;
    for (std::size_t k = 0; k < models_.size(); ++k) {
        const uint64_t s = first_slot + slot * ii;
        const std::size_t D = on * slices_per_pipe;
        dsp48e1::score_slices pipe{&slice(D), &slice(D + 1), &slice(D + 2), &slice(D + 3)};
        any = dsp48e1::score_model_accepts(pipe, models_[k], px, s) || any;
        if (++on == pipes) on = 0, ++slot;
    }
    return any;
}

} // namespace lnt::models::coproc
