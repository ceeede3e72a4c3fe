#include "variants/v2/ps_coproc.hpp"

#include "models/coproc/hd.hpp"
#include "models/coproc/s.hpp"
#include "variants/common/fused_loop.hpp"

#include <algorithm>
#include <string>

namespace lnt::variants::v2 {

namespace {
using models::coproc::command_word;
using models::coproc::hd;
using models::coproc::scorer;

// Estimates: what mb-gcc -O2 would emit for the loops below, not measured.
// One call of a row hook: brlid/rtsd (2 taken), argument and pointer moves, the check that the
// co-processor holds this frame's statistics or models (lwi of a flag, beqi not taken), the
// command word (imm, ori) and the loop counter: 7 alu, 1 load, 2 taken, 1 not taken.
constexpr op_mix row_call{7, 1, 0, 0, 0, 0, 2, 1};
// One word put from Ma/Mb: lwi (the word), put, addik (pointer + 4), addik (count - 1), bneid
// back (the delay slot holds one of the addik). The put is charged by the put itself.
constexpr op_mix put_word{2, 1, 0, 0, 0, 0, 1, 0};
// One mask word: get, swi into K (charged by K's view), addik x2, bneid back.
constexpr op_mix get_word{2, 0, 0, 0, 0, 0, 1, 0};
// set_stats: lwi x6 (mu', sigma^2' from the stack), bslli x2 and or x2 (pack mu'), the imm/ori
// of the command; the four puts are charged by themselves.
constexpr op_mix stats_setup{4, 6, 0, 0, 2, 0, 0, 0};
// One model's bound and words, in software: th * DCMS (a 64 x 128-bit product: 8 mul and 16
// alu with the carries), the 128 / 64-bit floor division (__divti3's shift-subtract: 128
// trips of a 4-word shift, compare and conditional subtract, ~16 alu, a taken back-branch and
// a not-taken skip), the clamp and K = -(bound + 1) (8 alu), then the 16 words: lwi of the
// model's fields from the LUT copy (16 loads), bsrai/andi to split the chunks (12 bshift,
// 12 alu). The puts are charged by themselves.
constexpr op_mix model_setup{16 + 16 * 128 + 8 + 12, 16, 0, 8, 12, 0, 128, 128};
// load_models: the command, the change check over the LUT's generation (lwi, cmp, bnei).
constexpr op_mix models_setup{4, 1, 0, 0, 0, 0, 1, 0};

// The views' port cycles beyond the pipeline's one, for loads made through `at`.
void charge_port(pu_ctx& ctx, const local_view<uint32_t>& v, uint64_t n) {
    if (v.extra) ctx.pu().charge_cycles(v.extra * n);
}

constexpr i128 bound_limit = i128(1) << 68;

// q <= bound  <=>  W q <= th DCMS, as le_scaled decides it (lnt/kernels.hpp), for |q| < 2^68.
bool bound_of(const score_model& m, int64_t th, i128& bound) {
    i128 x;
    if (__builtin_mul_overflow(m.dcms, i128(th), &x)) {
        bound = m.dcms > 0 ? bound_limit : -bound_limit;
        return true;
    }
    if (m.w < 0) return false;
    if (m.w == 0) {
        bound = x >= 0 ? bound_limit : -bound_limit;
        return true;
    }
    i128 q = x / m.w;
    if (x % m.w != 0 && x < 0) --q; // floor
    bound = std::clamp(q, -bound_limit, bound_limit);
    return true;
}

bool aligned(const byte_view& v) {
    return v.offset % 4 == 0;
}
} // namespace

ps_coproc_compute::ps_coproc_compute(unsigned hd_port, unsigned s_port, models::coproc::hd& h,
                                     models::coproc::scorer& s, bool fused)
    : hd_port_(hd_port), s_port_(s_port), hd_(h), scorer_(s), fused_(fused) {}

uint32_t ps_coproc_compute::nonground_row_sum(pu_ctx& ctx, byte_view row, int cols, int shift,
                                              const rgb3& mu_s, const rgb3& var_s) {
    bool fits =
        shift >= 0 && shift <= 7 && cols > 0 && cols % 4 == 0 && cols < (1 << 24) && aligned(row);
    for (int c = 0; c < 3; ++c) fits = fits && mu_s[c] >= 0 && mu_s[c] <= 255;
    if (!fits) return ps_compute::nonground_row_sum(ctx, row, cols, shift, mu_s, var_s);

    ctx.charge(row_call);
    if (!stats_loaded_ || shift != stats_shift_ || mu_s != stats_mu_ || var_s != stats_var_) {
        ctx.charge(stats_setup);
        ctx.put(hd_port_, command_word(hd::op_set_stats, uint32_t(shift)), true);
        ctx.put(hd_port_, uint32_t(mu_s[0]) | uint32_t(mu_s[1]) << 8 | uint32_t(mu_s[2]) << 16);
        for (int c = 0; c < 3; ++c) ctx.put(hd_port_, uint32_t(var_s[c]));
        stats_loaded_ = true;
        stats_shift_ = shift;
        stats_mu_ = mu_s;
        stats_var_ = var_s;
    }
    const auto words = reinterpret<uint32_t>(row);
    const std::size_t n = std::size_t(cols) * 3 / 4;
    words.at(n - 1); // bounds
    ctx.put(hd_port_, command_word(hd::op_row_sum, uint32_t(cols)), true);
    charge_port(ctx, words, n);
    models::fsl_word sum;
    models::fsl_link& link = hd_.from_pu();
    if (fused_ && link.takes_direct()) {
        // The same loop fused (fused_loop.hpp).
        fused_loop loop(ctx, link, hd_.to_pu());
        fused_loop::trip put_t = loop.costed(put_word);
        const uint32_t* data = words.at(0);
        for (std::size_t k = 0; k < n; ++k) hd_.take_direct(data[k], loop.put(put_t));
        sum = loop.get();
        loop.settle({&put_t});
    } else {
        ctx.put_stream(hd_port_, words.at(0), n, put_word);
        sum = ctx.get(hd_port_);
    }
    if (!sum.control)
        throw models::firmware_error("ps_coproc: HD's row sum came without the end signal");
    return sum.data;
}

bool ps_coproc_compute::model_words(const std::vector<score_model>& models, int64_t th,
                                    std::vector<uint32_t>& words) {
    words.clear();
    if (models.size() > scorer::max_models) return false;
    for (const score_model& m : models) {
        for (int c = 0; c < 3; ++c)
            if (m.mu[c] < 0 || m.mu[c] > 255) return false;
        for (int64_t a : m.acms.e)
            if (a < -(int64_t(1) << 48) || a >= (int64_t(1) << 48)) return false;
        i128 bound;
        if (!bound_of(m, th, bound)) return false;
        const i128 k = -(bound + 1);
        words.push_back(uint32_t(m.mu[0]) | uint32_t(m.mu[1]) << 8 | uint32_t(m.mu[2]) << 16);
        for (int64_t a : m.acms.e) {
            words.push_back(uint32_t(a) & 0xffffff);
            words.push_back(uint32_t(a >> 24));
        }
        const int64_t k_hi = int64_t(k >> 24); // within 45 bits
        words.push_back(uint32_t(k) & 0xffffff);
        words.push_back(uint32_t(k_hi));
        words.push_back(uint32_t(k_hi >> 32) & 0xffff);
    }
    return true;
}

void ps_coproc_compute::score_row(pu_ctx& ctx, byte_view row, int width, int shift,
                                  const std::vector<score_model>& models, int64_t th,
                                  byte_view mask) {
    if (!models_loaded_ || models != models_ || th != models_th_ || shift != models_shift_) {
        models_loaded_ = true;
        models_ = models;
        models_th_ = th;
        models_shift_ = shift;
        models_fit_ = shift >= 0 && shift <= 7 && model_words(models, th, words_);
        if (models_fit_) {
            ctx.charge(models_setup);
            ctx.charge(model_setup, models.size());
            ctx.put(s_port_,
                    command_word(scorer::op_load_models, uint32_t(models.size()) | uint32_t(shift)
                                                                                       << 8),
                    true);
            // The words are computed into registers and put one by one: their cost is in
            // model_setup, so the stream's own trips cost nothing more.
            ctx.put_stream(s_port_, words_.data(), words_.size(), op_mix{});
        }
    }
    if (!models_fit_ || width <= 0 || width % 4 != 0 || !aligned(row) || !aligned(mask))
        return ps_compute::score_row(ctx, row, width, shift, models, th, mask);

    const auto in = reinterpret<uint32_t>(row);
    const auto out = reinterpret<uint32_t>(mask);
    // At most 64 pixels a call, so that the co-processor never holds more than 16 results.
    constexpr int chunk = 64;
    for (int x0 = 0; x0 < width; x0 += chunk)
        score_call(ctx, in, std::size_t(x0) * 3 / 4, std::min(chunk, width - x0), out,
                   std::size_t(x0 / 4));
}

void ps_coproc_compute::score_call(pu_ctx& ctx, const local_view<uint32_t>& in, std::size_t first,
                                   int n, const local_view<uint32_t>& out, std::size_t out_word) {
    const std::size_t words = std::size_t(n) * 3 / 4;
    in.at(first + words - 1); // bounds
    ctx.charge(row_call);
    ctx.put(s_port_, command_word(scorer::op_score_row, uint32_t(n)), true);
    charge_port(ctx, in, words);
    const auto check = [&](const models::fsl_word& w, int j) {
        if (w.control != (j + 1 == n / 4))
            throw models::firmware_error("ps_coproc: S's mask words and end signal disagree");
    };
    models::fsl_link& link = scorer_.from_pu();
    if (!fused_ || !link.takes_direct()) {
        ctx.put_stream(s_port_, in.at(first), words, put_word);
        for (int j = 0; j < n / 4; ++j) {
            const models::fsl_word w = ctx.get(s_port_);
            ctx.charge(get_word);
            check(w, j);
            out.store(out_word + std::size_t(j), w.data);
        }
        return;
    }
    // The same loop fused (fused_loop.hpp): the puts, then the results.
    fused_loop loop(ctx, link, scorer_.to_pu());
    fused_loop::trip put_t = loop.costed(put_word), get_t = loop.costed(get_word);
    const uint32_t* data = in.at(first);
    for (std::size_t k = 0; k < words; ++k) {
        scorer_.take_direct(data[k], loop.put(put_t));
    }
    for (int j = 0; j < n / 4; ++j) {
        const models::fsl_word w = loop.get();
        loop.charge(get_t);
        check(w, j);
        *out.at(out_word + std::size_t(j)) = w.data;
        loop.stored(out, 1);
    }
    loop.settle({&put_t, &get_t});
}

} // namespace lnt::variants::v2
