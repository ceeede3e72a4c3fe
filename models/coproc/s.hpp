// S (paper 5.2): S10's scoring, eq. 25 (lnt-algorithm.md S10), on DSP48E1 slices. A pixel p
// (full resolution, each channel >> shift) is navigable when some loaded model L has
// W_L * q <= th * DCMS_L, q = d^T ACMS_L d, d = p - mu_L. The PU divides once per model per
// frame (the spec's allowance): q <= bound_L = floor(th * DCMS_L / W_L), and sends
// K_L = -(bound_L + 1), so the test is the sign of T = q + K_L: navigable iff T < 0.
//
// The form as six products of a small coefficient and a wide entry:
//   q = sum_i e_i * A_i, e = (d0 d0, 2 d0 d1, 2 d0 d2, d1 d1, 2 d1 d2, d2 d2), A = ACMS
// (entries in sym3 order 00 01 02 11 12 22). |d| <= 255 (any shift), so |e| <= 130050 < 2^17
// fits the 18-bit B port. ACMS entries (< 2^47 by the spec; the design takes |A| < 2^48) are
// wider than a 25x18 multiply: each is split into two chunks on the 25-bit A port,
// A = A_hi * 2^24 + A_lo with A_lo = A[23:0] (unsigned, A[24] = 0) and A_hi = A >> 24 (signed,
// in [-2^24, 2^24)), and K = K_hi * 2^24 + K_lo likewise (K_lo = K[23:0], K_hi = K >> 24, 48
// bits). Two accumulations, one per chunk column:
//   T_lo = K_lo + sum_i e_i A_lo_i               |T_lo| < 2^24 + 6 * 2^17 * 2^24 < 2^44
//   T_hi = K_hi + sum_i e_i A_hi_i + (T_lo >> 24) |T_hi| < 2^44 + 2^44 + 2^20 < 2^47
// T = T_hi * 2^24 + (T_lo mod 2^24) exactly, so T < 0 iff T_hi < 0: the verdict is H's P[47].
// The carry T_lo >> 24 reaches H's C port by wiring (P[47:24], sign-extended); the cascade's
// fixed PCIN >> 17 would need 17-bit chunks, three per entry, and 18 products instead of 12.
// The PU clamps bound_L to [-2^68, 2^68], which changes no verdict (|q| < 9 * 65025 * 2^48 <
// 2^68) and keeps K_hi within 45 bits.
//
// Slices: `pipes` copies (parameter `pipes`, default 2) of a four-slice pipeline, slices
// 4p .. 4p+3 of pipe p:
//   D  USE_SIMD = FOUR12, no multiplier. OPMODE X = A:B, Z = C, ALUMODE Z - (X+Y+CIN):
//      P = C - A:B per 12-bit lane: lane k = p_k - mu_L,k (C: the pixel, A:B: mu_L).
//   E  USE_MULT = MULTIPLY. OPMODE X = Y = M, Z = 0: P = A * B = e_i, six operations, with
//      A = d_a (2 d_a for the off-diagonal terms, a shift in the wiring) and B = d_b, the lanes
//      of D's P sign-extended.
//   L  USE_MULT = MULTIPLY. P = C + A * B (Z = C, C = K_lo), then P = P + A * B five times
//      (Z = P, MACC): T_lo. A = A_lo_i (the model's registers), B = e_i (E's P[17:0]).
//   H  USE_MULT = MULTIPLY. P = C + A * B (C = K_hi), P = P + A * B five times with
//      A = A_hi_i, B = e_i, then P = P + C (X = P, Z = C) with C = T_lo >> 24: T_hi.
// Why this count: four slices are the fewest for which every product has a slice of its own
// kind (SIMD subtract, small products, one accumulator per chunk column), as RGBV and HD are
// built; H's seven operations set the initiation interval II = 7 cycles per model. Models are
// tested all (no early exit: a verdict comes V cycles after its start, and waiting for it would
// idle the pipeline), so a pixel costs ceil(m / pipes) * II cycles for m models. Two pipes
// (eight slices) by default: the synthetic stream's LUT holds one to five models over its
// first ten frames, 7 to 21 cycles a pixel, while the PU puts a pixel in about 5 cycles (7 a word).
// More pipes trade slices for time linearly; `pipes` = N tests every slot at once.
//
// Commands (coprocessor.hpp's protocol):
//   load_models (count = m | shift << 8, m <= max_models, shift 0..7): 16 words per model:
//     mu_R | mu_G << 8 | mu_B << 16 (each 0..255); for each ACMS entry i = 0..5, A_lo_i (24
//     bits) then A_hi_i (25 bits, two's complement); K_lo (24 bits); K_hi[31:0]; K_hi[47:32]
//     (sign-extended). No result (not a call). It replaces every model.
//   score_row (count = n >= 1): ceil(3n / 4) words follow, the row's interleaved RGB bytes as
//     the PU's local memory holds them (little endian; the last word's unused bytes ignored).
//     Results: ceil(n / 4) words of mask bytes, byte k of word j = 255 if pixel 4j + k is
//     navigable else 0 (a verdict fanned out by wiring), the last with the end signal. The
//     co-processor sends as it goes: the PU must get them before more than 16 are pending
//     (n <= 64 a call when it puts a whole call before its first get).
//
// Schedule (lD = latency(D), lE, lL, lH likewise: 2, 3, 3, 3 with the default registers).
// A pixel is ready at T + 1 when the word completing it is taken at T (words 3j and 3j+1
// complete one pixel each, 3j+2 two; leftover bytes wait in a carry register). A pixel takes
// c = ceil(m / pipes) slots of II cycles on every pipe, model k in slot k / pipes of pipe
// k % pipes; slot 0 starts at the later of the pixel's ready cycle and the end (start + II) of
// the previous slot, each further slot II after the one before. In a slot starting at s:
//   D at s; E_i at s + lD + i; L_i at s + lD + lE + i (reading E's P the cycle it holds e_i);
//   H_i at s + lD + lE + lL - 1 + i for i = 0..5 (e_i through a delay line of lL - 1
//   registers), and H's carry operation at s + lD + lE + lL + 5, the cycle L's T_lo is ready;
//   the sign is ready at s + V, V = lD + lE + lL + lH + 5 (16 by default).
// Each slice's operations of a slot lie within II cycles of its start, so consecutive slots
// never collide. The FSM takes the next word no earlier than the start of the last slot of the
// pixels the current word completes (that D operation reads data_in). A pixel's flag register
// ORs its models' signs as they come, and is final at f = (its last slot's start) + V (its
// ready cycle when no model is loaded); data_out takes a word at one cycle after the latest
// f of its pixels.
//
// Simulation: a verdict is a pure function of the shifted colour for the loaded models, so the
// model computes it through the slices (every operation above, at its cycle) on a colour's first
// sight after load_models and remembers it; every pixel is still scheduled and charged as
// above (the simulator's cache, as V1's ps_compute has for the software). dspN.ops (and the
// base's dspN.utilisation_permille) count the hardware's operations either way: 1, 6, 6 and 7
// on D, E, L and H of a model's pipe for each of `model_tests` (pixels x models); `slots` counts
// the slots run.
#pragma once

#include "models/common/colour_memo.hpp"
#include "models/coproc/coprocessor.hpp"
#include "models/coproc/packed_rgb.hpp"
#include "models/dsp48e1/score_datapath.hpp"

#include <array>
#include <utility>
#include <vector>

namespace lnt::models::coproc {

class scorer : public coprocessor {
  public:
    static constexpr uint8_t op_load_models = 1;
    static constexpr uint8_t op_score_row = 2;
    static constexpr unsigned model_words = 16;
    static constexpr unsigned max_models = 16; // the model register file
    static constexpr unsigned ii = 7;          // cycles a slot (H's seven operations)
    static constexpr unsigned slices_per_pipe = 4;
    scorer(const sc_core::sc_module_name& name, const config::scope& params);
    static std::vector<dsp48e1::attributes> slice_attributes(unsigned pipes);

    unsigned pipes() const { return unsigned(slice_count() / slices_per_pipe); }
    // The FSM's step for a pixel word of score_row that its PU's loop hands over itself
    // (fsl_link::direct_put), readable at `readable`: latched and stepped as if taken from the
    // FIFO.
    void take_direct(uint32_t data, const sc_core::sc_time& readable) {
        latch_direct(readable);
        scorer::on_word({data, false});
    }
    // V: cycles from a slot's start to its sign (schedule above).
    unsigned verdict_cycles() const;

  protected:
    void on_word(const fsl_word& w) override;
    void on_burst(std::size_t n) override;

  private:
    // A model's registers: mu_k in 12-bit lanes (D's A:B), A_lo_i, A_hi_i, K (patterns).
    using model = dsp48e1::score_registers;
    void load_word(uint32_t data);
    // Pixel `index` of the row, its word taken at `ready`.
    void pixel(uint32_t index, uint32_t r, uint32_t g, uint32_t b, uint64_t ready);
    bool evaluate(uint32_t r, uint32_t g, uint32_t b, uint64_t first_slot);

    enum class state { idle, load, row } state_ = state::idle;
    unsigned lD_, lE_, lL_, lH_;
    // Models: the register file, and the one being loaded.
    std::vector<model> models_, loading_;
    uint64_t slots_a_pixel_ = 0; // ceil(models / pipes), set as the models load
    // Per slice, the operations of a pixel whose verdict is remembered (count_ops).
    std::vector<std::pair<std::size_t, uint64_t>> remembered_ops_;
    // Pixels with a remembered verdict whose operations are not yet counted: the counts are
    // added once a row (count_remembered), not on each pixel.
    uint64_t remembered_pixels_ = 0;
    void count_remembered();
    unsigned pending_shift_ = 0, pending_m_ = 0, load_got_ = 0;
    std::array<uint32_t, model_words> words_{};

    // The row in progress.
    packed_rgb row_;
    uint64_t next_slot_ = 0; // earliest start of the next pixel's first slot
    uint64_t last_start_ = 0;
    uint32_t out_word_ = 0;
    uint64_t out_final_ = 0; // the latest f of the word's pixels

    colour_memo memo_; // navigable per shifted colour for the loaded models; renewed: loaded
    uint64_t& pixels_;
    uint64_t& slots_;
    uint64_t& model_tests_;
};

} // namespace lnt::models::coproc
