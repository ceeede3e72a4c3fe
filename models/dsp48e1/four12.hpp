// The FOUR12 lane subtract most datapaths here begin with (V2's AC, HD and S co-processors, V3's
// CPE1, HD and scoring modules): three 12-bit lanes in one slice, P = C - A:B lane by lane.
#pragma once

#include "models/dsp48e1/dsp48e1.hpp"

#include <cstdint>

namespace lnt::models::dsp48e1 {

// Three values as 12-bit lanes (the fourth lane zero), each value's low 12 bits.
constexpr uint64_t four12_lanes(int64_t l0, int64_t l1, int64_t l2) {
    return (uint64_t(l0) & 0xfff) | (uint64_t(l1) & 0xfff) << 12 | (uint64_t(l2) & 0xfff) << 24;
}

// The slice: FOUR12, no multiplier.
inline attributes four12_subtract_attributes() {
    attributes a;
    a.use_mult = mult_usage::none;
    a.use_simd = simd_mode::four12;
    return a;
}

// P = C - A:B per lane: `c` the minuends' lanes, `ab` the subtrahends'.
inline inputs lanes_minus(uint64_t c, uint64_t ab) {
    inputs op;
    op.a = uint32_t(ab >> 18);
    op.b = uint32_t(ab & 0x3ffff);
    op.c = c;
    op.opmode = opmode::x_ab | opmode::z_c;
    op.alumode = alumode::subtract;
    return op;
}

// Lane `i` of a FOUR12 result, sign-extended.
inline int32_t lane_of(const outputs& o, unsigned i) {
    return int32_t(sext(o.segment(simd_mode::four12, i), 12));
}

} // namespace lnt::models::dsp48e1
