// Value types of the LNT algorithm (lnt-algorithm.md): images, histogram, models, LUT.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#ifndef __SIZEOF_INT128__
#include "lnt/int128.hpp"
#endif

namespace lnt {

// DCMS and the S7/S8 comparison sides need up to 127 bits. The compiler's __int128 where it has
// one; int128.hpp's class where not (MicroBlaze GCC), so that the firmware's code compiles as it
// is. mul_overflow is __builtin_mul_overflow's role for either.
#ifdef __SIZEOF_INT128__
__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128; // host-only code (LUT words, the CPE models)
inline bool mul_overflow(i128 a, i128 b, i128* result) {
    return __builtin_mul_overflow(a, b, result);
}
#else
using i128 = int128;
#endif

std::string to_decimal(i128 v);

// Interleaved 8-bit RGB, row-major.
struct rgb_image {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> px; // width * height * 3

    rgb_image() = default;
    rgb_image(int w, int h) : width(w), height(h), px(std::size_t(w) * h * 3, 0) {}
    uint8_t* row(int y) { return px.data() + std::size_t(y) * width * 3; }
    const uint8_t* row(int y) const { return px.data() + std::size_t(y) * width * 3; }
};

// One byte a pixel: 255 navigable, 0 not.
struct mask_image {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> px;

    mask_image() = default;
    mask_image(int w, int h) : width(w), height(h), px(std::size_t(w) * h, 0) {}
};

using rgb3 = std::array<int32_t, 3>;

// Symmetric 3x3 matrix by its 6 unique entries: [00, 01, 02, 11, 12, 22] = [rr rg rb gg gb bb].
struct sym3 {
    std::array<int64_t, 6> e{};
    int64_t at(int a, int b) const;
    bool operator==(const sym3& o) const { return e == o.e; }
};
constexpr int sym_index(int a, int b) {
    return a > b ? sym_index(b, a) : (a == 0 ? b : (a == 1 ? 2 + b : 5));
}
inline int64_t sym3::at(int a, int b) const {
    return e[sym_index(a, b)];
}

// Sparse histogram of the shifted ROI (S2): entries in order of first appearance.
struct histogram {
    std::vector<uint32_t> keys;   // packed shifted colour, see pack_key()
    std::vector<uint32_t> counts; // pixels per entry
    uint32_t depth = 0;
    uint64_t probes = 0; // key comparisons made by the linear searches (drives S2 time)
};

struct training_model {
    rgb3 mu{}; // centroid, shifted units
    sym3 cms;
    int64_t w = 0;
    sym3 acms; // S7
    i128 dcms = 0;
};

struct learned_model {
    bool used = false;
    rgb3 mu{};
    sym3 cms;
    int64_t w = 0;
    sym3 acms;     // adj(cms), cached for scoring
    i128 dcms = 0; // det(cms)
    bool operator==(const learned_model& o) const {
        return used == o.used && mu == o.mu && cms == o.cms && w == o.w && acms == o.acms &&
               dcms == o.dcms;
    }
};

struct lut_actions {
    int updates = 0;
    int additions = 0;
    int replacements = 0;
    int discards = 0;
    int halvings = 0; // weight-cap halvings applied during updates
};

} // namespace lnt
