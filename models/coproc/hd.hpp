// HD (paper 5.2): S9's ground-like test of the decimated pixels, four DSP48E1 slices in the
// shape of RGBV: one SIMD subtract and three multipliers that compare each square with the
// variance by a subtraction instead of summing it (lnt-algorithm.md S9).
//
// Slices:
//   0  D   USE_SIMD = FOUR12, USE_MULT = NONE. OPMODE X = A:B, Z = C (0110011), ALUMODE
//          Z - (X + Y + CIN) (0011): P = C - A:B per 12-bit lane, lane k = t_k - mu'_k.
//          C = the pixel's t_k = z_k >> shift in lanes 0..2 (the shift is wiring: a byte-select
//          mux per channel set by the command's shift); A:B = mu'_k in the same lanes.
//   1-3 Q_k USE_MULT = MULTIPLY, ONE48. OPMODE X = Y = M, Z = C (0110101), ALUMODE 0011:
//          P = C - A * B = sigma^2'_k - d_k^2, with A = B = d_k (lane k of D's P, sign-extended
//          by wiring to 25 and 18 bits) and C = sigma^2'_k (sign-extended to 48 bits).
//          P[47] = 1 exactly when d_k^2 > sigma^2'_k: channel k is not ground-like.
// g = P1[47] | P2[47] | P3[47] (one LUT), and the row sum is a counter register (fabric):
// count += g. Widths: t, mu' <= 255, so d in [-255, 255] fits a 12-bit lane and 25/18-bit
// multiplier ports; d^2 <= 65025 and sigma^2' is any int32, so the 48-bit difference is exact.
//
// Commands (coprocessor.hpp's protocol):
//   set_stats (count = shift, 0..7): four words follow: mu'_R | mu'_G << 8 | mu'_B << 16
//     (each 0..255), then sigma^2'_R, sigma^2'_G, sigma^2'_B (two's complement). It loads the
//     A:B and C registers of the slices; it has no result (it is not a call).
//   row_sum (count = cols >= 1): ceil(3 cols / 4) words follow, the decimated row's interleaved
//     RGB bytes as the PU's local memory holds them (byte 0 of word 0 = R of pixel 0, little
//     endian); the last word's unused bytes are ignored. One result word, with the end signal:
//     the row's non-ground count S[r].
//
// Schedule (cycles of the co-processor's clock; lD = latency(0), lQ = latency(1), 2 and 3 with
// the default registers). A data word taken at cycle T is in data_in from T + 1. Words 3j and
// 3j+1 complete one pixel each, word 3j+2 two (the bytes left over are kept in a carry
// register). Each completed pixel's D operation issues at the later of T + 1 and the cycle after
// the previous pixel's (D does one a cycle); the FSM takes the next word no earlier than the
// cycle its last D operation issues (that edge loads the operation's input registers and
// data_in together). The squares issue on slices 1-3 at D's issue + lD, reading D's P in the
// one cycle it holds that pixel's lanes; g is ready at D's issue + lD + lQ, and the counter
// loads it on that edge. After the row's last pixel, data_out takes the counter one cycle after
// it loaded: at the last D issue + lD + lQ + 1. So the data path takes one pixel a cycle: the
// PU's puts (four pixels in three words) are the bottleneck unless it puts a word a cycle.
//
// Simulation: g is a pure function of the shifted colour for the loaded statistics, so the
// model computes it through the slices on a colour's first sight after set_stats and remembers
// it (the simulator's cache, not the hardware's: every pixel is still scheduled and charged
// its cycles as above). So dspN.ops (and the base's dspN.utilisation_permille) count the
// operations evaluated; the hardware's are `pixels` on each slice.
#pragma once

#include "models/common/colour_memo.hpp"
#include "models/coproc/coprocessor.hpp"
#include "models/coproc/packed_rgb.hpp"
#include "models/dsp48e1/hd_datapath.hpp"

#include <array>
#include <vector>

namespace lnt::models::coproc {

class hd : public coprocessor {
  public:
    static constexpr uint8_t op_set_stats = 1;
    static constexpr uint8_t op_row_sum = 2;
    static constexpr unsigned stats_words = 4;
    hd(const sc_core::sc_module_name& name, const config::scope& params);
    static std::vector<dsp48e1::attributes> slice_attributes();
    // The FSM's step for a pixel word of row_sum that its PU's loop hands over itself
    // (fsl_link::direct_put), readable at `readable`: latched and stepped as if taken from the
    // FIFO.
    void take_direct(uint32_t data, const sc_core::sc_time& readable) {
        latch_direct(readable);
        hd::on_word({data, false});
    }

  protected:
    void on_word(const fsl_word& w) override;
    void on_burst(std::size_t n) override;

  private:
    void stats_word(uint32_t data);
    void pixel(uint32_t r, uint32_t g, uint32_t b, uint64_t at);

    enum class state { idle, stats, row } state_ = state::idle;
    unsigned pending_shift_ = 0;
    unsigned stats_got_ = 0;
    std::array<uint32_t, stats_words> stats_{};
    dsp48e1::hd_registers regs_; // mu'_k (D's A:B lanes), sigma^2'_k (the Q slices' C)
    dsp48e1::hd_slices slices_;  // D = slice 0, Q_k = slices 1-3

    // The row in progress.
    packed_rgb row_;
    uint32_t count_ = 0;
    uint64_t next_d_ = 0; // first cycle D can issue
    uint64_t last_ready_ = 0;

    colour_memo memo_; // g per shifted colour for the loaded statistics; renewed: stats loaded
    uint64_t& pixels_;
};

} // namespace lnt::models::coproc
