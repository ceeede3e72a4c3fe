// CMS (paper 5.2, Fig. 16): S6's covariance matrix sums (lnt-algorithm.md S6), thirteen DSP48E1
// slices: one SIMD subtract d = t - c_k, and two slices for each of the six unique entries
// (a, b) in [00, 01, 02, 11, 12, 22]: the product d_a d_b, then times n_i, accumulated, so
// CMS_k[a][b] = sum_{C(i)=k} n_i d_a d_b. The regularisation CMS_k[a][a] += W_k is done here
// too, by the diagonal accumulators when they are read out (the PU sends W_k, which it has
// from S5's software update).
//
// Slices (one operation a cycle each; latencies from the shared pipeline registers):
//   0       SUB   USE_SIMD = FOUR12, no multiplier: P = C - A:B per lane (OPMODE Z = C, X = A:B,
//                 ALUMODE 0011), C = t (lanes 2, 1, 0 = R, G, B), A:B = the centroid of the
//                 entry's cluster from the centroid registers. One operation an entry.
//   1 + e   PROD  ONE48, MULTIPLY: P = A * B (OPMODE X:Y = M, Z = 0), A = d_a, B = d_b
//                 (sign-extended lanes of slice 0's P). One an entry.
//   7 + e   MACC  ONE48, MULTIPLY: P = Z + A * B, A = the product (slice 1 + e's P, routed),
//                 B = n_i. Z = P (OPMODE 0100101) while the entries stay in one cluster; when
//                 the cluster changes, the FSM saves P into the old cluster's partial-sum
//                 register and takes Z = C (0110101) with C = the new cluster's register
//                 (clear_reg, 0, the first time); that operation waits until the register it
//                 reads holds its final value (the ready cycle of the cluster's last operation).
//                 Readout of cluster k: P = C + A * B with C = its register, A = W_k on the
//                 diagonal (0 elsewhere), B = 1; data_out = P[31:0].
// Widths. |d| <= 2^bits - 1 <= 255 (9 bits signed); d_a d_b <= 65025 fits A[24:0]; n_i is a
// 16-bit count (<= 8192 in an 8192-pixel ROI), B[17:0] holds any uint16. The products n_i d_a d_b
// and their sums are at most 8192 * 65025 + 8192 < 2^31 in magnitude (the counts of a frame sum
// to <= 8192), far inside the 48-bit accumulator, so one 32-bit word carries each result
// (two's complement; the PU sign-extends). With the default 5-bit colours |d| <= 31 and the
// sums stay below 2^23.
//
// Protocol. Command `cms` (count = depth, 1..8192), then:
//   - a config word: K in [4:0] (2..16), bits a channel in [11:8] (1..8), as AC's;
//   - K centroid words: c_R [23:16], c_G [15:8], c_B [7:0];
//   - per group of eight entries (the last may be shorter): a cluster word (the cluster of
//     entry 8j + i in bits [4i+3:4i], AC's result word unchanged), then per pair of entries a
//     key word (entry 2p in [15:0], 2p + 1 in [31:16]) and a count word (the same halves);
//   - K weight words, W_k in order k = 0 .. K - 1: each is answered with cluster k's six sums
//     [00, 01, 02, 11, 12, 22] (zeros for an empty cluster), the last word of the call (cluster
//     K - 1's [22]) with the end signal. The PU gets each cluster's six before its next weight.
//
// Schedule. A cluster word and a count word take the cycle they are latched in. A key word
// latched at L: the entries' SUB operations issue at L+1 (and L+2 for the second), the FSM
// latching the next word in the cycle of the last. Back to back a pair takes 3 cycles (key,
// SUB, count), a group of eight 13. An entry whose SUB issued at s: PROD at s + lat0, MACC at
// s + lat0 + latP (the count word is in by then), the sum ready lat M later. Entries at that
// pace never wait for a partial-sum register (a cluster's register is read at least 3 cycles
// after it was written). A weight word latched at L: the six readout operations issue at L+1
// (after the slices' last entry and the register's ready), ready lat M later; the six words
// leave one a cycle from there.
#pragma once

#include "models/coproc/clustering.hpp"

#include <array>

namespace lnt::models::coproc {

class cms : public clustering_coprocessor {
  public:
    static constexpr uint8_t op_cms = 1;
    static constexpr unsigned entries_per_group = 8;
    static constexpr unsigned elements = 6; // [00, 01, 02, 11, 12, 22]
    static constexpr std::size_t sub = 0;
    static constexpr std::size_t prod(unsigned e) { return 1 + e; }
    static constexpr std::size_t macc(unsigned e) { return 1 + elements + e; }

    cms(const sc_core::sc_module_name& name, const config::scope& params);
    static std::vector<dsp48e1::attributes> slice_attributes();

  protected:
    void on_word(const fsl_word& w) override;

  private:
    enum class state { idle, config, centroids, clusters, key, count, weights };
    struct pending {
        unsigned cluster;
        int32_t d[3]; // R, G, B
        uint64_t ready;
    };
    void key_word(uint32_t data);
    void count_word(uint32_t data);
    void accumulate(const pending& p, uint32_t n);
    void readout(uint32_t w);
    unsigned in_group() const { return entry_ % entries_per_group; }

    state state_ = state::idle;
    uint32_t depth_ = 0;
    uint32_t clusters_ = 0; // the group's cluster word
    uint32_t entry_ = 0;    // next entry whose key is expected
    std::array<pending, 2> pair_{};
    unsigned pair_n_ = 0;
    // Each MACC slice's partial sums: the registers (value, cycle it is final) and the
    // cluster whose sum its P holds (max_k: none).
    std::array<std::array<uint64_t, elements>, max_k> partial_{};
    std::array<std::array<uint64_t, elements>, max_k> partial_ready_{};
    std::array<unsigned, elements> current_{};
    std::array<uint64_t, elements> last_ready_{};
    unsigned readout_ = 0; // next cluster to read out
};

} // namespace lnt::models::coproc
