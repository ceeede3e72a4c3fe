// A signed 128-bit integer for compilers without __int128 (MicroBlaze GCC): two's complement
// in two 64-bit words, with only the operations src/lnt's code does on lnt::i128 (types.hpp):
// construction from 64-bit integers, + - * / % (wrapping, division truncating like C++),
// comparisons, shifts, and the overflow-checked product that le_scaled needs. types.hpp uses it
// only where __int128 is missing; a host test checks it bit for bit against __int128.
#pragma once

#include <cstdint>

namespace lnt {

class int128 {
  public:
    constexpr int128() = default;
    constexpr int128(int64_t v) : lo_(uint64_t(v)), hi_(v < 0 ? ~uint64_t(0) : 0) {}
    static constexpr int128 from_words(uint64_t hi, uint64_t lo) {
        int128 r;
        r.hi_ = hi;
        r.lo_ = lo;
        return r;
    }
    constexpr uint64_t low_word() const { return lo_; }
    constexpr uint64_t high_word() const { return hi_; }
    constexpr bool negative() const { return int64_t(hi_) < 0; }
    // The low 64 bits, as a conversion to a 64-bit integer would give.
    explicit constexpr operator int64_t() const { return int64_t(lo_); }
    explicit constexpr operator int() const { return int(int64_t(lo_)); }

    friend constexpr int128 operator+(int128 a, int128 b) {
        const uint64_t lo = a.lo_ + b.lo_;
        return from_words(a.hi_ + b.hi_ + (lo < a.lo_ ? 1 : 0), lo);
    }
    friend constexpr int128 operator-(int128 a, int128 b) {
        return from_words(a.hi_ - b.hi_ - (a.lo_ < b.lo_ ? 1 : 0), a.lo_ - b.lo_);
    }
    friend constexpr int128 operator-(int128 a) { return int128() - a; }
    friend constexpr int128 operator*(int128 a, int128 b) {
        int128 p = product64(a.lo_, b.lo_);
        p.hi_ += a.hi_ * b.lo_ + a.lo_ * b.hi_;
        return p;
    }
    friend constexpr int128 operator/(int128 a, int128 b) { return divide(a, b, false); }
    friend constexpr int128 operator%(int128 a, int128 b) { return divide(a, b, true); }
    friend constexpr int128 operator<<(int128 a, int n) {
        if (n == 0) return a;
        if (n >= 64) return from_words(a.lo_ << (n - 64), 0);
        return from_words(a.hi_ << n | a.lo_ >> (64 - n), a.lo_ << n);
    }
    // Arithmetic, as GCC's >> of a negative __int128.
    friend constexpr int128 operator>>(int128 a, int n) {
        const uint64_t fill = a.negative() ? ~uint64_t(0) : 0;
        if (n == 0) return a;
        if (n >= 64) return from_words(fill, uint64_t(int64_t(a.hi_) >> (n - 64)));
        return from_words(uint64_t(int64_t(a.hi_) >> n), a.lo_ >> n | a.hi_ << (64 - n));
    }
    int128& operator+=(int128 b) { return *this = *this + b; }
    int128& operator-=(int128 b) { return *this = *this - b; }
    int128& operator*=(int128 b) { return *this = *this * b; }
    int128& operator/=(int128 b) { return *this = *this / b; }
    int128& operator%=(int128 b) { return *this = *this % b; }

    friend constexpr bool operator==(int128 a, int128 b) {
        return a.hi_ == b.hi_ && a.lo_ == b.lo_;
    }
    friend constexpr bool operator!=(int128 a, int128 b) { return !(a == b); }
    friend constexpr bool operator<(int128 a, int128 b) {
        return a.hi_ != b.hi_ ? int64_t(a.hi_) < int64_t(b.hi_) : a.lo_ < b.lo_;
    }
    friend constexpr bool operator>(int128 a, int128 b) { return b < a; }
    friend constexpr bool operator<=(int128 a, int128 b) { return !(b < a); }
    friend constexpr bool operator>=(int128 a, int128 b) { return !(a < b); }

    // *result = a * b (wrapping); true when the exact product does not fit (as
    // __builtin_mul_overflow on __int128).
    friend constexpr bool mul_overflow(int128 a, int128 b, int128* result) {
        *result = a * b;
        const int128 ma = a.negative() ? -a : a, mb = b.negative() ? -b : b; // 2^127 stays 2^127
        if (ma.hi_ != 0 && mb.hi_ != 0) return true;
        // One factor is below 2^64: the product's magnitude is that factor times the other's
        // two words.
        const int128 small = ma.hi_ == 0 ? ma : mb, large = ma.hi_ == 0 ? mb : ma;
        const int128 low = product64(small.lo_, large.lo_), high = product64(small.lo_, large.hi_);
        if (high.hi_ != 0) return true;
        const uint64_t top = low.hi_ + high.lo_;
        if (top < low.hi_) return true;
        const uint64_t sign_bit = uint64_t(1) << 63;
        if (a.negative() != b.negative() && (low.lo_ != 0 || top != 0)) // a negative product
            return top > sign_bit || (top == sign_bit && low.lo_ != 0);
        return top >= sign_bit;
    }

  private:
    // The full 128-bit product of two 64-bit words, from 32-bit halves (the compiler's
    // 32 x 32 -> 64 multiply: mul and mulhu on a MicroBlaze with multiply-high).
    static constexpr int128 product64(uint64_t a, uint64_t b) {
        const uint64_t a0 = uint32_t(a), a1 = a >> 32, b0 = uint32_t(b), b1 = b >> 32;
        const uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
        const uint64_t middle = (p00 >> 32) + uint32_t(p01) + uint32_t(p10);
        return from_words(p11 + (p01 >> 32) + (p10 >> 32) + (middle >> 32),
                          (middle << 32) | uint32_t(p00));
    }
    // Truncating division (the remainder takes the dividend's sign), by shift and subtract on
    // the magnitudes. b == 0 is undefined, as for __int128.
    static constexpr int128 divide(int128 a, int128 b, bool remainder) {
        const bool negative_quotient = a.negative() != b.negative();
        const int128 n = a.negative() ? -a : a, d = b.negative() ? -b : b;
        int128 q, r;
        for (int bit = 127; bit >= 0; --bit) {
            r = r << 1;
            r.lo_ |= (bit >= 64 ? n.hi_ >> (bit - 64) : n.lo_ >> bit) & 1;
            if (!less_unsigned(r, d)) {
                r = r - d;
                if (bit >= 64)
                    q.hi_ |= uint64_t(1) << (bit - 64);
                else
                    q.lo_ |= uint64_t(1) << bit;
            }
        }
        if (remainder) return a.negative() ? -r : r;
        return negative_quotient ? -q : q;
    }
    static constexpr bool less_unsigned(int128 a, int128 b) {
        return a.hi_ != b.hi_ ? a.hi_ < b.hi_ : a.lo_ < b.lo_;
    }

    uint64_t lo_ = 0, hi_ = 0; // little-endian word order, as GCC lays out __int128
};

} // namespace lnt
