// AC (paper 5.2, Fig. 15): S5's cluster assignment (lnt-algorithm.md S5 step 1), three DSP48E1
// slices. For each histogram entry t (its key unpacked by wiring into R, G, B) the L1 distance
// to each of the K centroids, L_k = sum_ch |t_ch - c_k,ch|, and the argmin (lowest k on ties).
// The update step (W_k, sum n_i t_i, the rounded division) stays on the PU in software, as V1
// does it: slices 0 and 1 are busy every cycle of an entry's K, slice 2 is a SIMD slice
// without a multiplier, and the sums would need 4K accumulators and three multiplies an entry.
//
// Slices (all one operation a cycle; latencies from the shared pipeline registers):
//   0  SUB   USE_SIMD = FOUR12, no multiplier. P = C - A:B per 12-bit lane, OPMODE Z = C,
//            X = A:B, ALUMODE 0011 (Z - (X + Y + CIN)); C = t (lanes 2, 1, 0 = R, G, B),
//            A:B = c_k from the centroid registers. One operation per (entry, centroid): the
//            signed differences d_ch in [-255, 255].
//   1  L1    ONE48, USE_MULT = MULTIPLY, USE_DPORT = TRUE. P = +-C + B * (D +- A), OPMODE
//            Z = C, X:Y = M: C = d_R, D = d_G, A = d_B (sign-extended lanes of slice 0's P),
//            and the three signs are wiring from the lanes' sign bits: B = +1 or -1 (18-bit
//            constants) gives d_G its sign s_G, INMODE[3] (pre-adder D - A) when s_B != s_G,
//            ALUMODE 0000 (C + M) when d_R >= 0, else 0001 with CARRYIN = 1 (-C + M). So
//            P = s_R d_R + s_G d_G + s_B d_B = L_k <= 3 * 255 in one operation per centroid.
//   2  CMP   FOUR12, no multiplier: the tournament. P = C - A:B per lane, lane j comparing
//            the pair (first, second) with C = L_second, A:B = L_first; the second wins only
//            when its lane is negative (strictly nearer), so ties keep the lower index. The K
//            candidates, in index order, are paired off (0,1), (2,3), ... round by round, an
//            odd last one passing to the next round; up to four pairs an operation. Each round
//            issues when its operands are ready; the winners' distances and indices are the
//            FSM's registers (muxes, no arithmetic). Lanes hold |L_a - L_b| <= 765 < 2^11.
//
// Protocol. Command `assign` (count = depth, 1..8192), then:
//   - a config word: K in [4:0] (2..16), the key's bits a channel in [11:8] (1..8, 8 - shift);
//   - K centroid words: c_R in [23:16], c_G in [15:8], c_B in [7:0] (each < 2^bits);
//   - ceil(depth / 2) key words: entry 2j in [15:0], 2j + 1 in [31:16] (the high half of the
//     last word is ignored when depth is odd). Key = (R << 2 bits) | (G << bits) | B;
//   - results: ceil(depth / 8) words, the cluster of entry 8j + i in bits [4i+3:4i], the last
//     word with the end signal (and its unused nibbles 0).
// The centroids are loaded every call (every K-means iteration).
//
// Schedule. Head words are latched one a cycle. A key word latched at cycle L: entry 2j's K
// SUB operations issue at L+1 .. L+K, entry 2j+1's at L+K+1 .. L+2K; the FSM latches the next
// word in the cycle of the last (data_in is read by then), so back to back a key word takes 2K
// cycles, an entry K. Centroid k's L1 operation issues when its SUB result is ready (+lat0),
// one a cycle; L_k is ready at r_k = s + k + lat0 + lat1 for an entry whose first SUB issued
// at s. The tournament's first round issues at the ready of its last operand, each later
// round `lat2` after the one before (the bye is always ready by then). An entry's winner is
// ready at r_j + m * lat2 with (j, m) = (1, 1), (1, 2), (3, 2), (3, 3), (5, 3) for K = 2..6
// (K = 7, 8: (5, 3), (7, 3)). A result word leaves when its last entry's winner is ready.
// Slice 2's operations of one entry end before the next entry's begin (K >= the rounds'
// span), so the in-order slices never delay one another.
#pragma once

#include "models/coproc/clustering.hpp"

#include <array>

namespace lnt::models::coproc {

class ac : public clustering_coprocessor {
  public:
    static constexpr uint8_t op_assign = 1;
    static constexpr unsigned entries_per_result = 8; // 4-bit cluster indices
    static constexpr std::size_t sub = 0, l1 = 1, cmp = 2;

    ac(const sc_core::sc_module_name& name, const config::scope& params);
    static std::vector<dsp48e1::attributes> slice_attributes();

  protected:
    void on_word(const fsl_word& w) override;

  private:
    enum class state { idle, config, centroids, keys };
    // One entry's assignment: its SUB operations issue from `at`. Returns the winner's index;
    // `ready` receives the cycle it is known; `last_sub` the cycle of its last SUB operation.
    unsigned assign(uint32_t key, uint64_t at, uint64_t& ready, uint64_t& last_sub);
    void emit(unsigned cluster, uint64_t ready);

    state state_ = state::idle;
    uint32_t depth_ = 0;
    uint32_t entry_ = 0; // next entry of the call
    uint32_t out_word_ = 0;
    uint64_t out_ready_ = 0;
};

} // namespace lnt::models::coproc
