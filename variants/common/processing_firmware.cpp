#include "variants/common/processing_firmware.hpp"

#include "variants/common/distribution_layout.hpp"

#include <algorithm>

namespace lnt::variants {
namespace {

using namespace distribution;

// The LUT in local memory: every word loaded (and charged) into the working copy.
std::vector<learned_model> load_lut(pu_ctx& ctx, const local_region& mem, int slots) {
    const auto in = ctx.view<uint32_t>(mem);
    std::vector<uint32_t> words(std::size_t(slots) * lut_slot_words);
    for (std::size_t w = 0; w < words.size(); ++w) words[w] = in.load(w);
    ctx.loop(firmware_loop::lut_load_slot, uint64_t(slots));
    return deserialize_lut(words, slots);
}
void store_lut(pu_ctx& ctx, const local_region& mem, const std::vector<learned_model>& lut) {
    const std::vector<uint32_t> words = serialize_lut(lut);
    const auto out = ctx.view<uint32_t>(mem);
    for (std::size_t w = 0; w < words.size(); ++w) out.store(w, words[w]);
    ctx.loop(firmware_loop::lut_store_slot, lut.size());
}

} // namespace

// ---- MicroBlaze software: the golden kernels on the PU ---------------------------------------

rgb3 pu1_compute::roi_mean(pu_ctx& ctx, byte_view roi, int n, int log2_n) {
    return lnt::roi_mean(ctx, roi, n, log2_n);
}
void pu1_compute::histogram(pu_ctx& ctx, byte_view roi, int n, int shift, half_view keys,
                            half_view counts, uint32_t& depth, uint64_t& probes) {
    build_histogram(ctx, roi, n, shift, keys, counts, depth, probes);
}
rgb3 pu1_compute::roi_variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu) {
    return lnt::roi_variance(ctx, roi, n, log2_n, mu);
}
void pu1_compute::shift_stats(pu_ctx& ctx, const rgb3& mu, const rgb3& var, int shift, rgb3& mu_s,
                              rgb3& var_s) {
    lnt::shift_stats(ctx, mu, var, shift, mu_s, var_s);
}
std::vector<rgb3> pu1_compute::initial_centroids(pu_ctx& ctx, int k, int levels, const rgb3& mu_s) {
    return lnt::initial_centroids(ctx, k, levels, mu_s);
}
kmeans_result pu1_compute::kmeans(pu_ctx& ctx, half_view keys, half_view counts, uint32_t depth,
                                  int shift, std::vector<rgb3> c0, int max_iters) {
    return lnt::kmeans(ctx, keys, counts, depth, shift, std::move(c0), max_iters);
}
std::vector<training_model> pu1_compute::covariance_sums(pu_ctx& ctx, half_view keys,
                                                         half_view counts, uint32_t depth,
                                                         int shift, const kmeans_result& km) {
    return lnt::covariance_sums(ctx, keys, counts, depth, shift, km);
}
void pu1_compute::invert(pu_ctx& ctx, std::vector<training_model>& training) {
    invert_training_models(ctx, training);
}
lut_actions pu1_compute::update_lut(pu_ctx& ctx, std::vector<learned_model>& lut,
                                    const std::vector<training_model>& training,
                                    const lnt_params& p) {
    return lnt::update_lut(ctx, lut, training, p);
}

uint32_t ps_compute::nonground_row_sum(pu_ctx& ctx, byte_view row, int cols, int shift,
                                       const rgb3& mu_s, const rgb3& var_s) {
    return lnt::nonground_row_sum(ctx, row, cols, shift, mu_s, var_s);
}
int ps_compute::horizon(pu_ctx& ctx, word_view sums, int rows) {
    return horizon_from_row_sums(ctx, sums, rows);
}
void ps_compute::score_row(pu_ctx& ctx, byte_view row, int width, int shift,
                           const std::vector<score_model>& models, int64_t th, byte_view mask) {
    if (models != cached_models_ || th != cached_th_ || shift != cached_shift_) {
        cached_models_ = models;
        cached_th_ = th;
        cached_shift_ = shift;
        cache_.resize(std::size_t(1) << (3 * key_bits(shift)));
        if (++generation_ == 0) { // wrapped: forget every entry
            for (verdict& v : cache_) v.generation = 0;
            generation_ = 1;
        }
    }
    score_row_with(
        ctx, row, width, shift,
        [&](const rgb3& p, uint32_t& tests) {
            verdict& v = cache_[pack_key(uint32_t(p[0]), uint32_t(p[1]), uint32_t(p[2]), shift)];
            if (v.generation != generation_) {
                uint32_t t = 0;
                v.navigable = pixel_navigable(models, p, th, t);
                v.tests = uint16_t(t);
                v.generation = generation_;
            }
            tests = v.tests;
            return v.navigable != 0;
        },
        mask);
}

// ---- PU1 --------------------------------------------------------------------------------------

void pu1_firmware(pu_board& board, pu1_compute& compute, const std::vector<int>& scoring) {
    const lnt_params& p = board.params;
    const int n = p.roi_pixels(), log2_n = p.roi_rows_log2 + p.roi_cols_log2;
    pu_ctx ctx(board.pu);
    mailbox_end to_pu0(board, 0);
    std::vector<mailbox_end> to_ps;
    for (int unit : scoring) to_ps.emplace_back(board, unit);
    enable_interrupts(board);
    const local_region& roi = board.local(pu1_local::roi);
    const local_region& keys = board.local(pu1_local::keys);
    const local_region& counts = board.local(pu1_local::counts);
    const local_region& lut_mem = board.local(pu1_local::lut);
    // What carries from frame to frame lives in local memory: the LUT and the statistics of
    // the last valid ROI (S9 of an ROI-invalid frame uses them).
    const auto stats = ctx.view<uint32_t>(board.local(pu1_local::stats));
    for (uint32_t w = 0; w < stats_words; ++w) stats.store(w, 0);
    store_lut(ctx, lut_mem, std::vector<learned_model>(std::size_t(p.n)));
    ctx.flush();

    // Frame after frame, as PU0 hands them out (the testbench ends the simulation).
    for (;;) {
        const bool valid = (to_pu0.expect(msg_roi_ready) & 1) != 0;
        const int frame = int(to_pu0.receive());
        uint32_t depth = 0;
        uint64_t probes = 0;
        kmeans_result km;
        lut_actions act;
        rgb3 mu{}, var{};
        if (valid) {
            run_stage(board, ctx, frame, "S2", [&] {
                mu = compute.roi_mean(ctx, ctx.view<uint8_t>(roi), n, log2_n);
                compute.histogram(ctx, ctx.view<uint8_t>(roi), n, p.shift, ctx.view<uint16_t>(keys),
                                  ctx.view<uint16_t>(counts), depth, probes);
            });
            run_stage(board, ctx, frame, "S3", [&] {
                var = compute.roi_variance(ctx, ctx.view<uint8_t>(roi), n, log2_n, mu);
                rgb3 mu_s{}, var_s{};
                compute.shift_stats(ctx, mu, var, p.shift, mu_s, var_s);
                stats.store(0, 1);
                for (int c = 0; c < 3; ++c) {
                    stats.store(1 + c, uint32_t(mu_s[c]));
                    stats.store(4 + c, uint32_t(var_s[c]));
                    stats.store(7 + c, uint32_t(mu[c]));
                    stats.store(10 + c, uint32_t(var[c]));
                }
            });
            to_pu0.send(msg_m_free);
        }
        const bool have_stats = stats.load(0) != 0;
        for (mailbox_end& ps : to_ps) {
            ps.send(msg_stats | (have_stats ? 1u : 0u));
            ps.send(uint32_t(frame));
            if (!have_stats) continue;
            for (uint32_t w = 1; w <= 6; ++w) ps.send(stats.load(w));
        }
        ctx.flush();
        if (valid) {
            const rgb3 mu_s{int32_t(stats.load(1)), int32_t(stats.load(2)), int32_t(stats.load(3))};
            ctx.flush(); // read before S4 is called: not S4's time
            std::vector<rgb3> c0;
            std::vector<training_model> training;
            run_stage(board, ctx, frame, "S4",
                      [&] { c0 = compute.initial_centroids(ctx, p.k, p.levels(), mu_s); });
            run_stage(board, ctx, frame, "S5", [&] {
                km = compute.kmeans(ctx, ctx.view<uint16_t>(keys), ctx.view<uint16_t>(counts),
                                    depth, p.shift, c0, p.kmeans_max_iters);
            });
            run_stage(board, ctx, frame, "S6", [&] {
                training = compute.covariance_sums(ctx, ctx.view<uint16_t>(keys),
                                                   ctx.view<uint16_t>(counts), depth, p.shift, km);
            });
            run_stage(board, ctx, frame, "S7", [&] { compute.invert(ctx, training); });
            run_stage(board, ctx, frame, "S8", [&] {
                std::vector<learned_model> lut = load_lut(ctx, lut_mem, p.n);
                act = compute.update_lut(ctx, lut, training, p);
                store_lut(ctx, lut_mem, lut);
            });
        }
        const auto in = ctx.view<uint32_t>(lut_mem);
        for (mailbox_end& ps : to_ps) {
            ps.send(msg_lut);
            for (uint32_t w = 0; w < uint32_t(p.n) * lut_slot_words; ++w) ps.send(in.load(w));
            ctx.flush();
        }
        frame_timing& f = board.log.frame(frame);
        f.hist_depth = depth;
        f.kmeans_iters = km.iterations;
        f.lut = act;
        f.roi_mean = mu;
        f.roi_var = var;
    }
}

// ---- Scoring PUs ------------------------------------------------------------------------------

void ps_firmware(pu_board& board, ps_compute& compute, int index, int count) {
    const lnt_params& p = board.params;
    const uint32_t drow = uint32_t(p.dec_width()) * 3, seg = strip_cols * 3;
    const int dec_rows = p.dec_height(), subs = dec_rows / subimage_rows / count;
    const int strips_per_ps = p.width / strip_cols / count;
    pu_ctx ctx(board.pu);
    mailbox_end to_pu0(board, 0);
    mailbox_end to_pu1(board, 1);
    std::vector<mailbox_end> peers; // PS0: every other PS; PSi: PS0
    if (index == 0)
        for (int i = 1; i < count; ++i) peers.emplace_back(board, 2 + i);
    else
        peers.emplace_back(board, 2);
    enable_interrupts(board);
    const local_region* bufs[2] = {&board.local(ps_local::buffer[0]),
                                   &board.local(ps_local::buffer[1])};
    const local_region& k = board.local(ps_local::k);
    const local_region& sums = board.local(ps_local::row_sums);
    const local_region& horizon_word = board.local(ps_local::horizon);
    const local_region& lut_mem = board.local(ps_local::lut);

    for (;;) {
        const bool have_stats = (to_pu1.expect(msg_stats) & 1) != 0;
        const int frame = int(to_pu1.receive());
        rgb3 mu_s{}, var_s{};
        if (have_stats) {
            for (int c = 0; c < 3; ++c) mu_s[c] = int32_t(to_pu1.receive());
            for (int c = 0; c < 3; ++c) var_s[c] = int32_t(to_pu1.receive());
        }
        // ---- S9 (and T_HD on PS0) ----
        int h = 0;
        run_stage(board, ctx, frame, "S9", [&] {
            const auto sum_view = ctx.view<uint32_t>(sums);
            const uint32_t mine = uint32_t(subs * subimage_rows);
            for (int j = 0; j < subs; ++j) {
                const uint32_t w = to_pu0.expect_buffer(msg_subimage, 2);
                const uint32_t sub = w >> 8, buf = w & 0xff;
                if (sub >= uint32_t(dec_rows / subimage_rows))
                    throw models::firmware_error(std::string(board.pu.name()) + ": sub-image " +
                                                 std::to_string(sub) + " does not exist");
                for (int r = 0; r < subimage_rows && have_stats; ++r)
                    sum_view.store(sub * subimage_rows + uint32_t(r),
                                   compute.nonground_row_sum(
                                       ctx, ctx.view<uint8_t>(*bufs[buf], uint64_t(r) * drow),
                                       p.dec_width(), p.shift, mu_s, var_s));
                ctx.flush();
                to_pu0.send(msg_sub_free | buf);
            }
            if (index == 0) {
                for (int i = 1; i < count; ++i) {
                    mailbox_end& peer = peers[std::size_t(i - 1)];
                    const uint32_t n_sums = peer.expect(msg_row_sums);
                    if (n_sums != mine)
                        throw models::firmware_error(
                            std::string(board.pu.name()) + ": " + std::to_string(n_sums) +
                            " row sums from " + peer.name() + ", expected " + std::to_string(mine));
                    for (uint32_t r = 0; r < n_sums; ++r)
                        sum_view.store(uint32_t(i) * mine + r, peer.receive());
                    ctx.flush();
                }
                if (have_stats) h = compute.horizon(ctx, sum_view, dec_rows);
                ctx.view<uint32_t>(horizon_word).store(0, uint32_t(h));
                ctx.flush();
                to_pu0.send(msg_horizon | uint32_t(h));
                for (mailbox_end& peer : peers) peer.send(msg_horizon | uint32_t(h));
            } else {
                peers[0].send(msg_row_sums | mine);
                for (uint32_t r = 0; r < mine; ++r)
                    peers[0].send(sum_view.load(uint32_t(index) * mine + r));
                ctx.flush();
                h = int(peers[0].expect(msg_horizon));
                if (h >= dec_rows)
                    throw models::firmware_error(std::string(board.pu.name()) +
                                                 ": received horizon " + std::to_string(h) +
                                                 " beyond the decimated frame");
                ctx.view<uint32_t>(horizon_word).store(0, uint32_t(h));
            }
        });
        // ---- the LUT from PU1, into local memory ----
        to_pu1.expect(msg_lut);
        const auto lut_view = ctx.view<uint32_t>(lut_mem);
        for (uint32_t w = 0; w < uint32_t(p.n) * lut_slot_words; ++w)
            lut_view.store(w, to_pu1.receive());
        const std::vector<score_model> models = scoring_models(load_lut(ctx, lut_mem, p.n));
        ctx.flush();

        // ---- S10 on this PU's strips ----
        const int y0 = std::min(2 * h, p.height);
        run_stage(board, ctx, frame, "S10", [&] {
            const auto mask = ctx.view<uint32_t>(k);
            for (int t = 0; t < strips_per_ps; ++t) {
                const uint32_t buf = to_pu0.expect_buffer(msg_strip, 2) & 0xff;
                if (t > 0) to_pu0.expect(msg_mask_free);
                // Nothing above 2h is navigable: those mask rows are cleared, not scored
                // (compiled, a memset: blocks of 4 words, then the words left over).
                const uint32_t cleared = uint32_t(y0) * strip_cols / 4;
                for (uint32_t i = 0; i < cleared; ++i) mask.store(i, 0);
                ctx.loop(firmware_loop::clear_block, cleared / models::clear_block_words);
                ctx.loop(firmware_loop::clear_word, cleared % models::clear_block_words);
                for (int r = 0; r < p.height - y0; ++r)
                    compute.score_row(ctx, ctx.view<uint8_t>(*bufs[buf], uint64_t(r) * seg),
                                      strip_cols, p.shift, models, p.th_score,
                                      ctx.view<uint8_t>(k, uint64_t(y0 + r) * strip_cols));
                ctx.flush();
                to_pu0.send(msg_strip_done | buf);
            }
        });
        to_pu0.expect(msg_mask_free);
        if (index == 0) board.log.frame(frame).horizon = h;
    }
}

} // namespace lnt::variants
