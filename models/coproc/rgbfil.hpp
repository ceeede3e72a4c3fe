// RGBfil (paper 5.2): S1's 5-tap binomial filter for one colour channel, built around one
// DSP48E1 slice in TWO24 SIMD mode (adds only; the kernel's weights 4 and 6 = 4 + 2 are shifts
// in the wiring in front of A:B, as "addition and bit shift operations" says).
//
// Command `filter_row` (count = W, the source width, a multiple of 8): the PU then sends, for
// each group of four source columns x = 4g..4g+3 of its channel, five words, one per tap
// row t = 0..4 of the output row (rows 2i-2..2i+2, borders resolved by the PU), the column
// 4g in the low byte. The co-processor keeps the five words (data_in registers) and:
//   - vertical: two chains of six operations, one per column pair (lanes 0 and 1 of TWO24):
//     P = x0; P += x1<<2; P += x2<<2; P += x2<<1; P += x3<<2; P += x4 (each <= 4080);
//   - horizontal: the vertical sums it holds give outputs j = 2g-1 and 2g (lanes 0, 1; only
//     j = 0 after group 0): P = 128 + v0 (C + A:B); then +4v1, +4v2, +2v2, +4v3, +v4; the
//     rounded result is P >> 8 per lane (wiring). Reflect-101 at the left (v[-1] = v[1],
//     v[-2] = v[2]) and right (v[W] = v[W-2]) borders is a register choice in the mux.
//   - data_out: four outputs a word (j = 4h in the low byte), the last with the end signal.
// Output j = W/2 - 1 comes after the last group (the drain). Per row: 18 operations a group
// plus 6, all on the one slice.
// Schedule (lat = the slice's latency, AREG + PREG = 2 by default): chain 1 of a group issues
// once its five words are latched, chain 2 right after (12 cycles); the FSM latches the next
// group's words from chain 2's last issue; the horizontal pair waits `lat` for chain 2's sums.
// With words arriving faster than that, a group takes 17 + lat cycles (one bubble waiting for
// the sums), so the slice, not the FIFO, sets the pace; with PU0's packing loop (about 14
// cycles a word, 70 a group) the slice idles three quarters of the time.
#pragma once

#include "models/coproc/coprocessor.hpp"

#include <array>

namespace lnt::models::coproc {

class rgbfil : public coprocessor {
  public:
    static constexpr uint8_t op_filter_row = 1;
    static constexpr unsigned taps = 5;
    rgbfil(const sc_core::sc_module_name& name, const config::scope& params);
    static dsp48e1::attributes slice_attributes();
    // The FSM's step for a tap word of filter_row that its PU's loop hands over itself
    // (fsl_link::direct_put), readable at `readable`: latched and stepped as if taken from the
    // FIFO.
    void take_direct(uint32_t data, const sc_core::sc_time& readable) {
        latch_direct(readable);
        tap_word(data);
    }

  protected:
    void on_word(const fsl_word& w) override;
    void on_burst(std::size_t n) override;

  private:
    using ab_ports = dsp48e1::slice::ab_ports;
    // A group's five words are latched: its two vertical chains and the outputs they complete.
    void group();
    // on_word() of a data word: into the tap registers; the fifth completes the group.
    void tap_word(uint32_t data) {
        if (!width_) reject({data, false}, "(no filter_row in progress)");
        words_[tap_++] = data;
        if (tap_ < taps) return;
        tap_ = 0;
        group();
    }
    // Both chains of the group; returns the cycle the second's sums are ready.
    uint64_t vertical();
    // Outputs j0 (lane 0) and j0 + 1 (lane 1, when `pair`) from the vertical sums, which are
    // all ready at `at` (the sums of the group just done are the last to be).
    void horizontal(int j0, bool pair, uint64_t at);
    std::size_t column(int x) const; // reflect-101 at both ends
    // One chain of six operations from `at`: `head` (A:B from ports[0]), then P + A:B for
    // the others, back to back on the slice; returns P, `ready` its cycle.
    uint64_t chain(const dsp48e1::slice::chain& plan, const dsp48e1::inputs& head,
                   const ab_ports (&ports)[6], uint64_t at, uint64_t& ready);
    dsp48e1::slice::chain planned(const dsp48e1::inputs& head);
    void emit(uint8_t value, uint64_t ready);

    // The operations' inputs: P = A:B, P = P + A:B, P = C + A:B with C the rounding.
    dsp48e1::inputs first_, accumulate_, rounded_;
    // The vertical chains (first_, then accumulate_) and the horizontal (rounded_, then
    // accumulate_), planned once.
    dsp48e1::slice::chain vertical_, horizontal_;
    int width_ = 0;    // W of the row in progress; 0 when idle
    int group_ = 0;    // source group being received
    unsigned tap_ = 0; // next tap word of the group
    std::array<uint32_t, taps> words_{};
    // Vertical sums. The hardware keeps a window of ten (the columns two output pairs span);
    // the model keeps the row.
    std::vector<uint32_t> vs_;
    uint32_t out_word_ = 0;
    unsigned out_bytes_ = 0;
    uint64_t out_ready_ = 0;
    int outputs_ = 0;
};

} // namespace lnt::models::coproc
