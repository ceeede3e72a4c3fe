// The front end AC (S5) and CMS (S6) share: both serve one K-means iteration, and each call
// starts alike. The command word (opcode, count = depth: the histogram entries of the call),
// a config word (K in [4:0], 2..16; the key's bits a channel in [11:8], 1..8), then K centroid
// words (c_R [23:16], c_G [15:8], c_B [7:0]) latched into the centroid registers as FOUR12
// lanes (B, G, R in lanes 0, 1, 2). A histogram key (R << 2 bits | G << bits | B) reaches the
// SUB slice the same way: its channels wired into those lanes.
#pragma once

#include "models/coproc/coprocessor.hpp"

#include <array>
#include <cstdint>

namespace lnt::models::coproc {

class clustering_coprocessor : public coprocessor {
  public:
    static constexpr unsigned min_k = 2, max_k = 16;
    static constexpr uint32_t max_depth = 8192;

    static constexpr uint32_t config_word(unsigned k, unsigned bits) {
        return (uint32_t(bits) << 8) | uint32_t(k);
    }
    static constexpr uint32_t centroid_word(uint32_t r, uint32_t g, uint32_t b) {
        return (r << 16) | (g << 8) | b;
    }

  protected:
    using coprocessor::coprocessor;

    // The command word `w` that opens call `what` (opcode `op`) while the FSM is `idle`:
    // checks it, begins the call and returns its depth. Throws protocol_error otherwise.
    uint32_t open_call(const fsl_word& w, bool idle, uint8_t op, const char* what);
    // The config word: K and the key's bits a channel.
    void take_config(uint32_t data);
    // A centroid word into the next centroid register; true once all K are in.
    bool take_centroid(uint32_t data);

    unsigned centroids() const { return k_; } // K
    // Centroid register `i` (A:B of the SUB operation).
    uint64_t centroid(unsigned i) const { return centroid_[i]; }
    // A key's channels as FOUR12 lanes (C of the SUB operation).
    uint64_t key_lanes(uint32_t key) const;

  private:
    unsigned k_ = 0, bits_ = 0, loaded_ = 0;
    std::array<uint64_t, max_k> centroid_{};
};

} // namespace lnt::models::coproc
