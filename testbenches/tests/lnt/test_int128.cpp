// lnt::int128 (the 128-bit integer for compilers without __int128) against the host's __int128:
// every operation bit for bit, on edge operands and on random ones of every magnitude.
#include "lnt/int128.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace {

__extension__ typedef __int128 native;
__extension__ typedef unsigned __int128 native_unsigned;

lnt::int128 to_class(native v) {
    const native_unsigned u = native_unsigned(v);
    return lnt::int128::from_words(uint64_t(u >> 64), uint64_t(u));
}
native to_native(lnt::int128 v) {
    return native((native_unsigned(v.high_word()) << 64) | v.low_word());
}
// Wrapping arithmetic on the native type (its signed overflow is undefined).
native wrap_add(native a, native b) {
    return native(native_unsigned(a) + native_unsigned(b));
}
native wrap_sub(native a, native b) {
    return native(native_unsigned(a) - native_unsigned(b));
}
native wrap_mul(native a, native b) {
    return native(native_unsigned(a) * native_unsigned(b));
}

const native int128_max = native(~native_unsigned(0) >> 1), int128_min = -int128_max - 1;

std::vector<native> edge_operands() {
    std::vector<native> v = {0, 1, -1, 2, -2, 3, 10, -10, 255};
    for (int bit : {31, 32, 33, 62, 63, 64, 65, 95, 96, 126}) {
        const native p = native(native_unsigned(1) << bit);
        v.insert(v.end(), {p, p - 1, p + 1, -p, -p + 1, -p - 1});
    }
    v.insert(v.end(), {int128_max, int128_min, int128_max - 1, int128_min + 1, INT64_MAX, INT64_MIN,
                       native(UINT64_MAX)});
    return v;
}

// Random operands whose magnitudes spread over every width from 1 to 128 bits.
std::vector<native> random_operands(std::size_t n) {
    std::mt19937_64 rng(20261216);
    std::vector<native> v;
    for (std::size_t i = 0; i < n; ++i) {
        const native_unsigned bits = (native_unsigned(rng()) << 64) | rng();
        const int width = int(rng() % 128) + 1;
        const native_unsigned m =
            width == 128 ? ~native_unsigned(0) : (native_unsigned(1) << width) - 1;
        v.push_back(native(bits & m) * ((rng() & 1) ? -1 : 1));
    }
    return v;
}

void check_pair(native a, native b) {
    const lnt::int128 x = to_class(a), y = to_class(b);
    ASSERT_EQ(to_native(x), a);
    EXPECT_TRUE(to_native(x + y) == wrap_add(a, b));
    EXPECT_TRUE(to_native(x - y) == wrap_sub(a, b));
    EXPECT_TRUE(to_native(x * y) == wrap_mul(a, b));
    EXPECT_TRUE(to_native(-x) == wrap_sub(0, a));
    EXPECT_EQ(x == y, a == b);
    EXPECT_EQ(x != y, a != b);
    EXPECT_EQ(x < y, a < b);
    EXPECT_EQ(x > y, a > b);
    EXPECT_EQ(x <= y, a <= b);
    EXPECT_EQ(x >= y, a >= b);
    native product = 0;
    lnt::int128 class_product;
    EXPECT_EQ(mul_overflow(x, y, &class_product), __builtin_mul_overflow(a, b, &product));
    EXPECT_TRUE(to_native(class_product) == product);
    // Division: b != 0, and not the one quotient that overflows.
    if (b != 0 && !(a == int128_min && b == -1)) {
        EXPECT_TRUE(to_native(x / y) == a / b);
        EXPECT_TRUE(to_native(x % y) == a % b);
    }
}

TEST(int128, matches_native_on_edge_operands) {
    const std::vector<native> v = edge_operands();
    for (native a : v)
        for (native b : v) check_pair(a, b);
}

TEST(int128, matches_native_on_random_operands) {
    const std::vector<native> v = random_operands(600);
    for (std::size_t i = 0; i + 1 < v.size(); i += 2)
        for (std::size_t j = 0; j < v.size(); j += 7) check_pair(v[i], v[j]);
}

TEST(int128, shifts_and_conversions_match_native) {
    std::vector<native> v = edge_operands();
    const std::vector<native> r = random_operands(200);
    v.insert(v.end(), r.begin(), r.end());
    for (native a : v) {
        const lnt::int128 x = to_class(a);
        EXPECT_EQ(int64_t(x), int64_t(a));
        EXPECT_EQ(int(x), int(a));
        for (int n = 0; n < 128; ++n) {
            EXPECT_TRUE(to_native(x << n) == native(native_unsigned(a) << n)) << n;
            EXPECT_TRUE(to_native(x >> n) == (a >> n)) << n;
        }
    }
}

TEST(int128, constructs_from_64_bit_values_as_native_does) {
    for (int64_t v : {int64_t(0), int64_t(-1), int64_t(7), INT64_MIN, INT64_MAX})
        EXPECT_TRUE(to_native(lnt::int128(v)) == native(v));
    EXPECT_TRUE(to_native(lnt::int128(int32_t(-5))) == native(-5));
}

} // namespace
