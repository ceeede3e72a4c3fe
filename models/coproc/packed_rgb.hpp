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
        for (unsigned k = 0; k < bytes; ++k) {
            carry_ |= ((data >> (8 * k)) & 0xff) << (8 * carried_);
            if (++carried_ < 3) continue;
            on_pixel(done_++, carry_ & 0xff, (carry_ >> 8) & 0xff, carry_ >> 16);
            carry_ = 0;
            carried_ = 0;
        }
        return --words_left_ == 0;
    }

  private:
    uint32_t pixels_ = 0, done_ = 0, words_left_ = 0;
    uint32_t carry_ = 0;   // bytes of a pixel not yet complete
    unsigned carried_ = 0; // how many
};

} // namespace lnt::models::coproc
