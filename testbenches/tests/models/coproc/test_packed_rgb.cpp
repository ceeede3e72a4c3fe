// The HD and S co-processors' row unpacking (models/coproc/packed_rgb.hpp): every pixel of a
// row of interleaved RGB bytes, four to a word, in order, for every row length up to 40 and
// rows one after the other (no carry left from the last), the last word's spare bytes ignored.
#include "models/coproc/packed_rgb.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

using lnt::models::coproc::packed_rgb;

TEST(packed_rgb, every_pixel_of_rows_of_every_length_in_order) {
    std::mt19937 rng(7);
    packed_rgb unpack;
    for (uint32_t pixels = 1; pixels <= 40; ++pixels) {
        std::vector<uint8_t> bytes(3 * pixels);
        for (auto& b : bytes) b = uint8_t(rng());
        const std::size_t words = (bytes.size() + 3) / 4;
        std::vector<uint32_t> row(words);
        for (std::size_t i = 0; i < words * 4; ++i) {
            // The bytes past the row's end are garbage the unpacking must not use.
            const uint8_t b = i < bytes.size() ? bytes[i] : uint8_t(0xA5);
            row[i / 4] |= uint32_t{b} << (8 * (i % 4));
        }
        std::vector<std::array<uint32_t, 4>> got;
        unpack.start(pixels);
        for (std::size_t w = 0; w < words; ++w) {
            const bool last =
                unpack.take(row[w], [&](uint32_t index, uint32_t r, uint32_t g, uint32_t b) {
                    got.push_back({index, r, g, b});
                });
            EXPECT_EQ(last, w + 1 == words) << pixels << " pixels, word " << w;
        }
        ASSERT_EQ(got.size(), pixels);
        for (uint32_t p = 0; p < pixels; ++p) {
            const std::array<uint32_t, 4> want = {p, bytes[3 * p], bytes[3 * p + 1],
                                                  bytes[3 * p + 2]};
            EXPECT_EQ(got[p], want) << pixels << " pixels, pixel " << p;
        }
    }
}
