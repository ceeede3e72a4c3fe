#include "variants/v2/pu1_stats.hpp"

#include "models/coproc/rgbm.hpp"
#include "models/coproc/rgbv.hpp"

#include <string>

// put_stream hands the co-processor the ROI's words as the host reads them from the memory's
// bytes; MicroBlaze (little-endian on AXI) loads byte 0 of a word into [7:0], and that is the
// byte order the co-processors' lanes take.
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "pu1_stats streams the ROI's memory as little-endian words"
#endif

namespace lnt::variants::v2 {

namespace {
using models::firmware_error;

// Instruction mixes: estimates, the code as mb-gcc -O2 would compile it (not measured).
// A call's setup, before the command: imm + addik (the opcode << 24), or (| n): the command
// word; addk, addk (3n), andi (& ~3), addk (+ the ROI's address): the loop's end pointer.
// The puts (cput of the command, put of the parameter) are charged by the puts.
constexpr op_mix call_setup{7, 0, 0, 0, 0, 0, 0, 0};
// RGBV's parameter word: lwi x3 (mu from the caller's frame), bslli x3 (mu_G << 8, mu_B << 16,
// log2_n << 24), or x3.
constexpr op_mix variance_parameter{3, 3, 0, 0, 3, 0, 0, 0};
// One trip of the stream loop, a word: lwi (the ROI word; read here through the view's `at`,
// so counted in this mix), put, cmpu (pointer against the end), bltid back with addik
// (pointer + 4) in its delay slot: taken, but the last trip's falls through (stream_last).
constexpr op_mix stream_trip{2, 1, 0, 0, 0, 0, 1, 0};
constexpr op_mix stream_last{2, 1, 0, 0, 0, 0, 0, 1};
// The results: get x3 (charged by the gets), swi x3 into the caller's rgb3.
constexpr op_mix store_results{0, 0, 3, 0, 0, 0, 0, 0};

constexpr int max_pixels = 0xffffff; // the command's count field
constexpr int max_shift = 31;        // V1 shifts a 32-bit sum

void check_call(const char* what, int n, int log2_n) {
    if (n < 1 || n > max_pixels || log2_n < 0 || log2_n > max_shift)
        throw firmware_error(std::string("PU1 ") + what + ": n = " + std::to_string(n) +
                             ", log2_n = " + std::to_string(log2_n) + " (n 1 .. " +
                             std::to_string(max_pixels) + ", log2_n 0 .. " +
                             std::to_string(max_shift) + ")");
}
} // namespace

roi_stats_engine::roi_stats_engine(unsigned rgbm_port, unsigned rgbv_port)
    : rgbm_port_(rgbm_port), rgbv_port_(rgbv_port) {}

rgb3 roi_stats_engine::mean(pu_ctx& ctx, byte_view roi, int n, int log2_n) {
    using models::coproc::rgbm;
    check_call("mean", n, log2_n);
    ctx.charge(call_setup);
    ctx.put(rgbm_port_, models::coproc::command_word(rgbm::op_mean, uint32_t(n)), true);
    ctx.put(rgbm_port_, uint32_t(log2_n));
    stream(ctx, rgbm_port_, roi, n);
    return results(ctx, rgbm_port_, "RGBM");
}

rgb3 roi_stats_engine::variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu) {
    using models::coproc::rgbv;
    check_call("variance", n, log2_n);
    for (int c = 0; c < 3; ++c)
        if (mu[c] < 0 || mu[c] > 255)
            throw firmware_error("PU1 variance: mean " + std::to_string(mu[c]) +
                                 " is not an 8-bit value");
    ctx.charge(call_setup);
    ctx.put(rgbv_port_, models::coproc::command_word(rgbv::op_variance, uint32_t(n)), true);
    ctx.charge(variance_parameter);
    ctx.put(rgbv_port_,
            rgbv::parameter_word(uint8_t(mu[0]), uint8_t(mu[1]), uint8_t(mu[2]), unsigned(log2_n)));
    stream(ctx, rgbv_port_, roi, n);
    return results(ctx, rgbv_port_, "RGBV");
}

void roi_stats_engine::stream(pu_ctx& ctx, unsigned port, byte_view roi, int n) {
    const uint64_t bytes = uint64_t(n) * 3;
    const std::size_t full = std::size_t(bytes / 4);
    const unsigned tail = unsigned(bytes % 4);
    if (roi.offset % 4)
        throw firmware_error("PU1: the ROI at offset " + std::to_string(roi.offset) +
                             " of its memory is not word-aligned for lw");
    if (full) {
        const local_view<uint32_t> words = reinterpret<uint32_t>(roi);
        const uint32_t* first = words.at(0);
        words.at(full - 1); // the last word is inside the region (throws otherwise)
        // A port slower than one cycle a word (M's port A narrower than 32 bits) stalls each
        // lw; charged ahead of the stream, which is PU-bound, so its end time is the same.
        if (words.extra) ctx.pu().charge_cycles(words.extra * full);
        if (full > 1) ctx.put_stream(port, first, full - 1, stream_trip);
        ctx.put_stream(port, first + (full - 1), 1, stream_last);
    }
    if (tail) {
        // The ROI ends inside a word (n not a multiple of 4): its last 1-3 bytes, lbui each
        // (through the view), bslli and or into the word; the lanes past 3n are ignored.
        uint32_t word = 0;
        for (unsigned k = 0; k < tail; ++k) word |= uint32_t(roi.load(4 * full + k)) << (8 * k);
        ctx.charge(op_mix{tail - 1, 0, 0, 0, tail - 1, 0, 0, 0});
        ctx.put(port, word);
    }
}

rgb3 roi_stats_engine::results(pu_ctx& ctx, unsigned port, const char* what) {
    rgb3 r{};
    for (int c = 0; c < 3; ++c) {
        const models::fsl_word w = ctx.get(port);
        if (w.control != (c == 2))
            throw firmware_error(
                std::string("PU1: ") + what + " result " + std::to_string(c) +
                (w.control ? " carries the end signal early" : " lacks the end signal"));
        r[std::size_t(c)] = int32_t(w.data);
    }
    ctx.charge(store_results);
    return r;
}

} // namespace lnt::variants::v2
