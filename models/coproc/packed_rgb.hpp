// A row of interleaved RGB bytes packed four to a word, as the PU's local memory holds a
// decimated row (byte 0 of word 0 = R of pixel 0, little endian): the operands of V2's HD (S9)
// and S (S10) co-processors. A pixel whose bytes straddle two words waits in a carry register
// for its last byte; the last word's unused bytes are ignored.
#pragma once

#include <algorithm>
#include <cstdint>

namespace lnt::models::coproc {

class packed_rgb {
  public:
    // A row of `pixels`: ceil(3 pixels / 4) words follow.
    void start(uint32_t pixels) {
        pixels_ = pixels;
        done_ = 0;
        words_left_ = (3 * pixels + 3) / 4;
        carry_ = 0;
        carried_ = 0;
    }
    uint32_t pixels() const { return pixels_; }

    // One word of the row: on_pixel(index, r, g, b) for each pixel it completes, in order.
    // Returns whether it was the row's last word.
    template <class OnPixel>
    bool take(uint32_t data, OnPixel&& on_pixel) {
        const unsigned bytes = std::min(4u, 3 * (pixels_ - done_) - carried_);
        const uint32_t used = bytes == 4 ? data : data & ((uint32_t{1} << (8 * bytes)) - 1);
        carry_ |= uint64_t{used} << (8 * carried_);
        carried_ += bytes;
        for (; carried_ >= 3; carried_ -= 3, carry_ >>= 24)
            on_pixel(done_++, uint32_t(carry_) & 0xff, uint32_t(carry_ >> 8) & 0xff,
                     uint32_t(carry_ >> 16) & 0xff);
        return --words_left_ == 0;
    }

  private:
    uint32_t pixels_ = 0, done_ = 0, words_left_ = 0;
    uint64_t carry_ = 0;   // bytes not yet part of a pixel, the oldest in the low byte
    unsigned carried_ = 0; // how many (at most 2 between words)
};

} // namespace lnt::models::coproc
