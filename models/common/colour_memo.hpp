// The simulator's memo of a verdict per colour, not hardware. V2's HD and S co-processors and
// V3's scoring element decide each pixel by a pure function of its shifted colour for the
// parameters they hold (statistics, models), so they compute it through their DSP48E1 slices on
// a colour's first sight and remember it until the parameters change; every pixel is still
// scheduled and charged as the hardware's would be. A change starts a new generation instead of
// clearing the table (a frame's pixels hit a few thousand of its 2^(3 bits) entries).
#pragma once

#include "lnt/kernels.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace lnt::models {

class colour_memo {
  public:
    // Forgets every verdict; colours are shifted right by `shift` (0..7) from now on.
    void renew(int shift) {
        shift_ = shift;
        table_.resize(std::size_t(1) << (3 * lnt::key_bits(shift)));
        if (++generation_ >= (1u << 31)) {
            std::fill(table_.begin(), table_.end(), 0u);
            generation_ = 1;
        }
    }
    // Whether renew() was ever called.
    bool renewed() const { return generation_ != 0; }

    // The verdict for the colour (r, g, b) of bytes: compute(r', g', b') of the shifted channels
    // on the colour's first sight since renew(), remembered() at every later sight.
    template <class Compute, class Remembered>
    bool verdict(uint32_t r, uint32_t g, uint32_t b, Compute&& compute, Remembered&& remembered) {
        r >>= shift_;
        g >>= shift_;
        b >>= shift_;
        uint32_t& entry = table_[lnt::pack_key(r, g, b, shift_)];
        if ((entry >> 1) != generation_)
            entry = (generation_ << 1) | (compute(r, g, b) ? 1u : 0u);
        else
            remembered();
        return (entry & 1) != 0;
    }

  private:
    std::vector<uint32_t> table_; // generation << 1 | verdict
    uint32_t generation_ = 0;
    int shift_ = 0;
};

} // namespace lnt::models
