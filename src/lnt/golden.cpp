#include "lnt/golden.hpp"

#include <stdexcept>
#include <string>

namespace lnt {

std::string to_decimal(i128 v) {
    if (v == 0) return "0";
    const bool neg = v < 0;
    std::string s;
    // Work on the negative side so the most negative value needs no special case.
    for (i128 x = neg ? v : -v; x != 0; x /= 10) s.insert(s.begin(), char('0' - int(x % 10)));
    return neg ? "-" + s : s;
}

std::vector<score_model> scoring_models(const std::vector<learned_model>& lut) {
    std::vector<score_model> m;
    for (const learned_model& l : lut)
        if (l.used) m.push_back({l.mu, l.w, l.acms, l.dcms});
    return m;
}

rgb_image decimate(const rgb_image& frame) {
    if (frame.width % 2 || frame.height % 2 || frame.width < 6 || frame.height < 6)
        throw std::invalid_argument("decimate: frame must be even-sized and at least 6x6");
    rgb_image out(frame.width / 2, frame.height / 2);
    std::vector<uint16_t> vsum(std::size_t(frame.width) * 3);
    free_ctx ctx;
    for (int i = 0; i < out.height; ++i) {
        const direct_view<const uint8_t> rows[5] = {{frame.row(clamp101(2 * i - 2, frame.height))},
                                                    {frame.row(clamp101(2 * i - 1, frame.height))},
                                                    {frame.row(2 * i)},
                                                    {frame.row(clamp101(2 * i + 1, frame.height))},
                                                    {frame.row(clamp101(2 * i + 2, frame.height))}};
        decimate_row(ctx, rows, frame.width, direct_view<uint16_t>{vsum.data()},
                     direct_view<uint8_t>{out.row(i)});
    }
    return out;
}

std::vector<uint8_t> extract_roi(const rgb_image& decimated, const lnt_params& p) {
    const std::size_t row_bytes = std::size_t(p.roi_cols()) * 3;
    std::vector<uint8_t> roi(std::size_t(p.roi_pixels()) * 3);
    for (int r = 0; r < p.roi_rows(); ++r) {
        const uint8_t* src = decimated.row(p.roi_row + r) + std::size_t(p.roi_col) * 3;
        std::copy(src, src + row_bytes, roi.begin() + std::ptrdiff_t(r * row_bytes));
    }
    return roi;
}

golden_model::golden_model(const lnt_params& p) : p_(p), lut_(std::size_t(p.n)) {
    validate(p_);
}

frame_result golden_model::process(const rgb_image& frame, bool roi_valid) {
    if (frame.width != p_.width || frame.height != p_.height)
        throw std::invalid_argument("frame " + std::to_string(frames_) + " is " +
                                    std::to_string(frame.width) + "x" +
                                    std::to_string(frame.height) + ", the model expects " +
                                    std::to_string(p_.width) + "x" + std::to_string(p_.height));
    free_ctx ctx;
    frame_result r;
    r.frame = frames_++;
    r.roi_valid = roi_valid;
    r.decimated = decimate(frame); // S1

    if (roi_valid) {
        const std::vector<uint8_t> roi = extract_roi(r.decimated, p_);
        const direct_view<const uint8_t> roi_view{roi.data()};
        const int n = p_.roi_pixels(), log2_n = p_.roi_rows_log2 + p_.roi_cols_log2;
        // S2
        r.mu = roi_mean(ctx, roi_view, n, log2_n);
        r.hist.keys.assign(std::size_t(n), 0);
        r.hist.counts.assign(std::size_t(n), 0);
        build_histogram(ctx, roi_view, n, p_.shift, direct_view<uint32_t>{r.hist.keys.data()},
                        direct_view<uint32_t>{r.hist.counts.data()}, r.hist.depth, r.hist.probes);
        r.hist.keys.resize(r.hist.depth);
        r.hist.counts.resize(r.hist.depth);
        // S3
        r.var = roi_variance(ctx, roi_view, n, log2_n, r.mu);
        shift_stats(ctx, r.mu, r.var, p_.shift, r.mu_shifted, r.var_shifted);
        last_valid_stats_ = std::make_pair(r.mu_shifted, r.var_shifted);
        // S4, S5
        const direct_view<const uint32_t> keys{r.hist.keys.data()};
        const direct_view<const uint32_t> counts{r.hist.counts.data()};
        r.initial_centroids = initial_centroids(ctx, p_.k, p_.levels(), r.mu_shifted);
        r.kmeans = kmeans(ctx, keys, counts, r.hist.depth, p_.shift, r.initial_centroids,
                          p_.kmeans_max_iters);
        // S6, S7, S8
        r.training = covariance_sums(ctx, keys, counts, r.hist.depth, p_.shift, r.kmeans);
        invert_training_models(ctx, r.training);
        r.work.lut = update_lut(ctx, lut_, r.training, p_);
    } else if (last_valid_stats_) {
        r.mu_shifted = last_valid_stats_->first;
        r.var_shifted = last_valid_stats_->second;
    }
    r.lut = lut_;

    // S9: without any valid ROI yet there is no ground model: h = 0.
    const int dh = r.decimated.height, dw = r.decimated.width;
    if (last_valid_stats_) {
        r.row_sums.resize(std::size_t(dh));
        for (int y = 0; y < dh; ++y)
            r.row_sums[std::size_t(y)] =
                nonground_row_sum(ctx, direct_view<const uint8_t>{r.decimated.row(y)}, dw, p_.shift,
                                  r.mu_shifted, r.var_shifted);
        r.horizon = horizon_from_row_sums(ctx, direct_view<const uint32_t>{r.row_sums.data()}, dh);
    }

    // S10, memoised over the shifted colours: pixel_navigable is a function of the colour
    // alone, so a table of it gives the same mask (and the same test counts) as scoring each
    // pixel.
    r.mask = mask_image(p_.width, p_.height);
    const std::vector<score_model> models = scoring_models(lut_);
    const int y0 = std::min(2 * r.horizon, p_.height);
    r.work.pixels_scored = uint64_t(p_.height - y0) * p_.width;
    const uint32_t bits = key_bits(p_.shift);
    if (!models.empty() && bits <= 5) {
        std::vector<uint8_t> nav(std::size_t(1) << (3 * bits));
        std::vector<uint8_t> tests(nav.size());
        for (uint32_t key = 0; key < nav.size(); ++key) {
            uint32_t t = 0;
            nav[key] = pixel_navigable(models, unpack_key(key, p_.shift), p_.th_score, t) ? 255 : 0;
            tests[key] = uint8_t(t);
        }
        for (int y = y0; y < p_.height; ++y) {
            const uint8_t* px = frame.row(y);
            uint8_t* m = r.mask.px.data() + std::size_t(y) * p_.width;
            for (int x = 0; x < p_.width; ++x, px += 3) {
                const uint32_t key =
                    pack_key(px[0] >> p_.shift, px[1] >> p_.shift, px[2] >> p_.shift, p_.shift);
                m[x] = nav[key];
                r.work.model_tests += tests[key];
            }
        }
    } else if (!models.empty()) {
        for (int y = y0; y < p_.height; ++y)
            r.work.model_tests += score_row(
                ctx, direct_view<const uint8_t>{frame.row(y)}, p_.width, p_.shift, models,
                p_.th_score, direct_view<uint8_t>{r.mask.px.data() + std::size_t(y) * p_.width});
    }
    for (uint8_t v : r.mask.px) r.navigable += v != 0;

    r.work.hist_depth = r.hist.depth;
    r.work.hist_probes = r.hist.probes;
    r.work.kmeans_iters = r.kmeans.iterations;
    return r;
}

} // namespace lnt
