// Calibration harness: the project's own kernels (src/lnt/kernels.hpp) run frame by frame on
// real frames, the way the MicroBlaze firmware runs them (8-bit ROI, 16-bit keys and counts,
// 32-bit row sums; S10 tests every pixel against the models, no cache).
//
// Built twice from this one source (scripts/microblaze-calibrate.py):
// - for MicroBlaze (microblazeel-elf-g++, run under qemu-microblazeel): each ctx.loop() is an
//   inline `nop` under a local symbol `lnt_mark_<loop id>_<n>`, and each kernel call is
//   bracketed by `lnt_call_begin_<n>` / `lnt_call_end_<n>` nops, so the executed-instruction log
//   can be cut into the code that ends at each loop's report. The nops cost no register, so
//   the kernels compile as they would without them; the calibration does not count them.
// - for the host (g++): the same calls, with a context that prints every report (the trips
//   the MicroBlaze run's markers stand for; QEMU's log has PCs, not values) and a digest of
//   each stage's results, which the MicroBlaze run prints too: both must agree.
//
// Besides each frame's own calls, the fixed-size kernels (S1, S2, S3, S9, S10) also run on half
// their size, and S4/S5 with K - 1 and K + 1 centroids (results discarded): a loop whose
// trip count never varies cannot be told from its call's overhead otherwise.
//
// Input: `lnt-calibration-input` blob (make_input.cpp): frames of W x H interleaved RGB whose
// decimated image is the ROI (the crop of the full frame around it).

#include "lnt/kernels.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace {

// ---- output: a few hex numbers a line, on both builds --------------------------------------
#ifdef __microblaze__
#include "linux_syscall.hpp"
void write_out(const char* s, std::size_t n) {
    linux_syscall(4, 1, long(s), long(n));
}
#else
#include <cstdio>
void write_out(const char* s, std::size_t n) {
    std::fwrite(s, 1, n, stdout);
}
#endif

struct line_writer {
    char buf[256];
    std::size_t n = 0;
    line_writer& text(const char* s) {
        while (*s && n < sizeof buf - 1) buf[n++] = *s++;
        return *this;
    }
    line_writer& hex(uint64_t v) {
        char digits[17];
        int d = 0;
        do {
            digits[d++] = "0123456789abcdef"[v & 15];
            v >>= 4;
        } while (v);
        text(" ");
        while (d && n < sizeof buf - 1) buf[n++] = digits[--d];
        return *this;
    }
    void end() {
        buf[n++] = '\n';
        write_out(buf, n);
        n = 0;
    }
};

// FNV-1a over a stage's results: the host and MicroBlaze builds must compute the same.
struct digest {
    uint64_t h = 0xcbf29ce484222325ull;
    template <class T>
    digest& add(const T& v) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &v, sizeof(T));
        for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
        return *this;
    }
};
void print_digest(const char* stage, int frame, const digest& d) {
    line_writer().text("digest ").text(stage).hex(uint64_t(frame)).hex(d.h).end();
}

// ---- the execution context ------------------------------------------------------------------
#ifdef __microblaze__
struct marking_ctx {
    __attribute__((always_inline)) void loop(lnt::loop l, uint64_t = 1) {
        asm volatile("lnt_mark_%c0_%=:\n\tnop" : : "n"(static_cast<int>(l)));
    }
};
__attribute__((always_inline)) inline void call_begin(bool) {
    asm volatile("lnt_call_begin_%=:\n\tnop" : :);
}
__attribute__((always_inline)) inline void call_end() {
    asm volatile("lnt_call_end_%=:\n\tnop" : :);
}
#else
struct marking_ctx {
    void loop(lnt::loop l, uint64_t trips = 1) {
        line_writer().text("loop").hex(uint64_t(l)).hex(trips).end();
    }
};
// `calibration_only`: a call the firmware does not make (the half sizes, K - 1 and K + 1).
void call_begin(bool calibration_only) {
    line_writer().text("begin").hex(calibration_only).end();
}
void call_end() {
    line_writer().text("end").end();
}
#endif

// One kernel call between the markers, compiled as a function of its own (noinline): the kernel
// is then register-allocated on its own, as a firmware's stage function would be, not as part
// of the harness's frame loop (whose live values made the compiler spill inside the loops).
// `calibration_only`: a call only the calibration makes, to tell a loop from its call.
template <bool calibration_only = false, class Call>
__attribute__((noinline)) auto measured(Call&& kernel_call) {
    call_begin(calibration_only);
    if constexpr (std::is_void_v<decltype(kernel_call())>) {
        kernel_call();
        call_end();
    } else {
        auto result = kernel_call();
        call_end();
        return result;
    }
}

// ---- input ---------------------------------------------------------------------------------
struct input_header {
    char magic[24]; // "lnt-calibration-input 1"
    uint32_t frames, width, height, reserved;
};

template <class T>
using view = lnt::direct_view<T>;

void run_frame(marking_ctx& ctx, const lnt::lnt_params& p, const uint8_t* frame, int index,
               std::vector<lnt::learned_model>& lut) {
    using namespace lnt;
#ifndef __microblaze__
    line_writer().text("frame").hex(uint64_t(index)).end(); // the calls that follow are its
#endif
    const int w = p.width, h = p.height, dw = p.dec_width(), dh = p.dec_height();
    // S1: every decimated row; then the first few again at half the width.
    std::vector<uint8_t> decimated(std::size_t(dw) * dh * 3), scratch(std::size_t(dw) * 3);
    std::vector<uint16_t> vsum(std::size_t(w) * 3);
    const auto src_row = [&](int y) { return frame + std::size_t(clamp101(y, h)) * w * 3; };
    const auto decimate = [&](int i, int width, uint8_t* out, auto calibration_only) {
        const view<const uint8_t> rows[5] = {{src_row(2 * i - 2)},
                                             {src_row(2 * i - 1)},
                                             {src_row(2 * i)},
                                             {src_row(2 * i + 1)},
                                             {src_row(2 * i + 2)}};
        measured<decltype(calibration_only)::value>([&] {
            decimate_row(ctx, rows, width, view<uint16_t>{vsum.data()}, view<uint8_t>{out});
        });
    };
    for (int i = 0; i < dh; ++i)
        decimate(i, w, decimated.data() + std::size_t(i) * dw * 3, std::false_type());
    for (int i = 0; i < 4; ++i) decimate(i, w / 2, scratch.data(), std::true_type());
    digest d1;
    for (uint8_t v : decimated) d1.add(v);
    print_digest("S1", index, d1);

    // S2, S3 on the ROI: the whole decimated image.
    const view<const uint8_t> roi{decimated.data()};
    const int n = p.roi_pixels(), log2_n = p.roi_rows_log2 + p.roi_cols_log2;
    const rgb3 mu = measured([&] { return roi_mean(ctx, roi, n, log2_n); });
    const rgb3 half_mu = measured<true>([&] { return roi_mean(ctx, roi, n / 2, log2_n - 1); });
    std::vector<uint16_t> keys(static_cast<std::size_t>(n)), counts(keys.size());
    uint32_t depth = 0;
    uint64_t probes = 0;
    measured([&] {
        build_histogram(ctx, roi, n, p.shift, view<uint16_t>{keys.data()},
                        view<uint16_t>{counts.data()}, depth, probes);
    });
    {
        std::vector<uint16_t> half_keys(keys.size()), half_counts(keys.size());
        uint32_t half_depth = 0;
        uint64_t half_probes = 0;
        measured<true>([&] {
            build_histogram(ctx, roi, n / 2, p.shift, view<uint16_t>{half_keys.data()},
                            view<uint16_t>{half_counts.data()}, half_depth, half_probes);
        });
    }
    digest d2;
    d2.add(mu).add(half_mu).add(depth).add(probes);
    for (uint32_t e = 0; e < depth; ++e) d2.add(keys[e]).add(counts[e]);
    print_digest("S2", index, d2);

    const rgb3 var = measured([&] { return roi_variance(ctx, roi, n, log2_n, mu); });
    const rgb3 half_var =
        measured<true>([&] { return roi_variance(ctx, roi, n / 2, log2_n - 1, mu); });
    rgb3 mu_s{}, var_s{};
    measured([&] { shift_stats(ctx, mu, var, p.shift, mu_s, var_s); });
    print_digest("S3", index, digest().add(var).add(half_var).add(mu_s).add(var_s));

    // S4, S5: the firmware's K, then K - 1 and K + 1 (discarded).
    const view<const uint16_t> key_view{keys.data()}, count_view{counts.data()};
    const auto cluster = [&](int k, auto calibration_only) {
        constexpr bool only = decltype(calibration_only)::value;
        std::vector<rgb3> c0 =
            measured<only>([&] { return initial_centroids(ctx, k, p.levels(), mu_s); });
        return measured<only>([&] {
            return kmeans(ctx, key_view, count_view, depth, p.shift, std::move(c0),
                          p.kmeans_max_iters);
        });
    };
    const kmeans_result km = cluster(p.k, std::false_type());
    const kmeans_result fewer = cluster(p.k - 1, std::true_type()),
                        more = cluster(p.k + 1, std::true_type());
    digest d5;
    d5.add(km.iterations).add(fewer.iterations).add(more.iterations);
    for (const rgb3& c : km.centroids) d5.add(c);
    for (int64_t wk : km.weights) d5.add(wk);
    print_digest("S5", index, d5);

    // S6, S7, S8.
    std::vector<training_model> training =
        measured([&] { return covariance_sums(ctx, key_view, count_view, depth, p.shift, km); });
    digest d6;
    for (const training_model& t : training) d6.add(t.mu).add(t.cms.e).add(t.w);
    print_digest("S6", index, d6);
    measured([&] { invert_training_models(ctx, training); });
    digest d7;
    for (const training_model& t : training) d7.add(t.acms.e).add(t.dcms);
    print_digest("S7", index, d7);
    const lut_actions act = measured([&] { return update_lut(ctx, lut, training, p); });
    digest d8;
    d8.add(act.updates).add(act.additions).add(act.replacements).add(act.discards);
    for (const learned_model& l : lut) d8.add(l.used).add(l.mu).add(l.cms.e).add(l.w);
    print_digest("S8", index, d8);

    // S9: every decimated row, the first few again at half the width; the horizon, also over
    // half the rows.
    std::vector<uint32_t> row_sums(static_cast<std::size_t>(dh));
    for (int y = 0; y < dh; ++y) {
        row_sums[std::size_t(y)] = measured([&] {
            return nonground_row_sum(
                ctx, view<const uint8_t>{decimated.data() + std::size_t(y) * dw * 3}, dw, p.shift,
                mu_s, var_s);
        });
    }
    uint32_t half_rows = 0;
    for (int y = 0; y < 4; ++y)
        half_rows += measured<true>([&] {
            return nonground_row_sum(
                ctx, view<const uint8_t>{decimated.data() + std::size_t(y) * dw * 3}, dw / 2,
                p.shift, mu_s, var_s);
        });
    const view<const uint32_t> sums{row_sums.data()};
    const int horizon = measured([&] { return horizon_from_row_sums(ctx, sums, dh); });
    const int half_horizon =
        measured<true>([&] { return horizon_from_row_sums(ctx, sums, dh / 2); });
    digest d9;
    for (uint32_t s : row_sums) d9.add(s);
    print_digest("S9", index, d9.add(half_rows).add(horizon).add(half_horizon));

    // S10: the occupied slots in slot order (scoring_models of golden.cpp, which this build
    // does not link), tested on a few full-resolution rows below the horizon, and on half of
    // one of them.
    std::vector<score_model> models;
    for (const learned_model& l : lut)
        if (l.used) models.push_back({l.mu, l.w, l.acms, l.dcms});
    std::vector<uint8_t> mask(static_cast<std::size_t>(w));
    digest d10;
    const int y0 = std::min(2 * horizon, h - 4);
    for (int y = y0; y < y0 + 4; ++y) {
        const uint64_t tests = measured([&] {
            return score_row(ctx, view<const uint8_t>{frame + std::size_t(y) * w * 3}, w, p.shift,
                             models, p.th_score, view<uint8_t>{mask.data()});
        });
        d10.add(tests);
        for (uint8_t m : mask) d10.add(m);
    }
    d10.add(measured<true>([&] {
        return score_row(ctx, view<const uint8_t>{frame + std::size_t(y0) * w * 3}, w / 2, p.shift,
                         models, p.th_score, view<uint8_t>{mask.data()});
    }));
    print_digest("S10", index, d10);
}

int run(const uint8_t* input, std::size_t size) {
    input_header hdr;
    if (size < sizeof hdr) return 2;
    std::memcpy(&hdr, input, sizeof hdr);
    if (std::memcmp(hdr.magic, "lnt-calibration-input 1", 24) != 0) return 2;
    const std::size_t frame_bytes = std::size_t(hdr.width) * hdr.height * 3;
    if (size != sizeof hdr + frame_bytes * hdr.frames) return 2;
    // The firmware's parameters, but the frame is the crop whose decimated image is the ROI.
    lnt::lnt_params p;
    p.width = int(hdr.width);
    p.height = int(hdr.height);
    p.roi_row = 0;
    p.roi_col = 0;
    if (p.dec_width() != p.roi_cols() || p.dec_height() != p.roi_rows()) return 2;
    std::vector<lnt::learned_model> lut(static_cast<std::size_t>(p.n));
    marking_ctx ctx;
    for (uint32_t f = 0; f < hdr.frames; ++f)
        run_frame(ctx, p, input + sizeof hdr + frame_bytes * f, int(f), lut);
    return 0;
}

} // namespace

#ifdef __microblaze__
// The blob, linked in by input.S.
extern "C" const uint8_t lnt_input[], lnt_input_end[];
int main() {
    return run(lnt_input, std::size_t(lnt_input_end - lnt_input));
}
#else
#include <fstream>
#include <iterator>
int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s INPUT\n", argv[0]);
        return 2;
    }
    std::ifstream in(argv[1], std::ios::binary);
    const std::vector<char> blob{std::istreambuf_iterator<char>(in), {}};
    if (!in.eof() && !in) {
        std::fprintf(stderr, "%s: cannot read\n", argv[1]);
        return 2;
    }
    const int rc = run(reinterpret_cast<const uint8_t*>(blob.data()), blob.size());
    if (rc) std::fprintf(stderr, "%s: not a calibration input of the ROI's crop\n", argv[1]);
    return rc;
}
#endif
