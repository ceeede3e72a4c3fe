// Stage-by-stage tests of the LNT kernels (lnt-algorithm.md S1-S10) on small hand-computed
// cases, plus decimation against an independent oracle (cv::pyrDown).
#include "lnt/golden.hpp"
#include "lnt/kernels.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <random>

using namespace lnt;

namespace {

std::vector<uint8_t> pixels(std::initializer_list<std::array<int, 3>> px) {
    std::vector<uint8_t> v;
    for (const auto& p : px)
        for (int c : p) v.push_back(uint8_t(c));
    return v;
}

rgb_image random_image(int w, int h, uint32_t seed) {
    rgb_image img(w, h);
    std::mt19937 rng(seed);
    for (uint8_t& v : img.px) v = uint8_t(rng() & 0xff);
    return img;
}

} // namespace

TEST(decimation, matches_pyrdown_on_random_images) {
    const int sizes[][2] = {{640, 480}, {6, 6}, {10, 8}, {34, 18}, {322, 242}};
    uint32_t seed = 7;
    for (const auto& s : sizes) {
        const rgb_image img = random_image(s[0], s[1], seed++);
        const cv::Mat src(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.px.data()));
        cv::Mat expected;
        cv::pyrDown(src, expected, cv::Size(img.width / 2, img.height / 2));
        const rgb_image got = decimate(img);
        ASSERT_EQ(got.width, expected.cols);
        ASSERT_EQ(got.height, expected.rows);
        EXPECT_EQ(0, std::memcmp(got.px.data(), expected.data, got.px.size()))
            << "decimation differs from cv::pyrDown at " << s[0] << "x" << s[1];
    }
}

TEST(decimation, hand_computed_impulse_and_rounding) {
    // A single 255 at (2,2) of an 8x8 frame. Output (1,1) sees it at the centre tap: 6*6 = 36.
    // Output (0,0) sees it at offsets -2 (reflected: -2 -> 2) and +2 in each direction:
    // (1+1)*(1+1) = 4. Output (0,1): rows (1+1), centre column 6: 12.
    rgb_image img(8, 8);
    img.row(2)[2 * 3 + 1] = 255;
    const rgb_image d = decimate(img);
    EXPECT_EQ(d.row(1)[1 * 3 + 1], (36 * 255 + 128) >> 8);
    EXPECT_EQ(d.row(0)[0 * 3 + 1], (4 * 255 + 128) >> 8);
    EXPECT_EQ(d.row(0)[1 * 3 + 1], (12 * 255 + 128) >> 8);
    EXPECT_EQ(d.row(1)[1 * 3 + 0], 0); // other channels untouched
}

TEST(roi_statistics, mean_and_variance_hand_computed) {
    const auto roi = pixels({{10, 0, 255}, {20, 0, 255}, {30, 0, 0}, {41, 0, 0}});
    free_ctx ctx;
    const direct_view<const uint8_t> v{roi.data()};
    const rgb3 mu = roi_mean(ctx, v, 4, 2);
    EXPECT_EQ(mu, (rgb3{25, 0, 127})); // 101 >> 2 = 25; 510 >> 2 = 127
    const rgb3 var = roi_variance(ctx, v, 4, 2, mu);
    // R: 225 + 25 + 25 + 256 = 531 >> 2 = 132; B: 2*128^2 + 2*127^2 = 65026 >> 2 = 16256
    EXPECT_EQ(var, (rgb3{132, 0, 16256}));
    rgb3 mu_s, var_s;
    shift_stats(ctx, mu, var, 3, mu_s, var_s);
    EXPECT_EQ(mu_s, (rgb3{3, 0, 15}));
    EXPECT_EQ(var_s, (rgb3{16, 0, 2032})); // variance shifted by `shift`, as eq. 7 is written
}

TEST(histogram, order_of_first_appearance_depth_and_probes) {
    // Keys (shift 3): A=(1,2,3), B=(4,5,6), C=(7,0,31). Pixels A B A C B.
    const auto roi = pixels({{8, 16, 24}, {32, 40, 48}, {15, 23, 31}, {56, 7, 255}, {39, 47, 55}});
    std::vector<uint32_t> keys(5), counts(5);
    uint32_t depth = 0;
    uint64_t probes = 0;
    free_ctx ctx;
    build_histogram(ctx, direct_view<const uint8_t>{roi.data()}, 5, 3,
                    direct_view<uint32_t>{keys.data()}, direct_view<uint32_t>{counts.data()}, depth,
                    probes);
    ASSERT_EQ(depth, 3u);
    EXPECT_EQ(keys[0], (1u << 10) | (2u << 5) | 3u);
    EXPECT_EQ(keys[1], (4u << 10) | (5u << 5) | 6u);
    EXPECT_EQ(keys[2], (7u << 10) | (0u << 5) | 31u);
    EXPECT_EQ(counts[0], 2u);
    EXPECT_EQ(counts[1], 2u);
    EXPECT_EQ(counts[2], 1u);
    // A: 0 probes (empty); B: 1 (miss); A: 1 (hit at 0); C: 2 (miss); B: 2 (hit at 1).
    EXPECT_EQ(probes, 6u);
}

TEST(initial_centroids, grey_diagonal_and_nearest_replaced) {
    free_ctx ctx;
    auto c = initial_centroids(ctx, 3, 32, rgb3{20, 12, 14});
    // L1 to (0,0,0) = 46, to (16,16,16) = 10, to (31,31,31) = 47: the middle one is replaced.
    EXPECT_EQ(c[0], (rgb3{0, 0, 0}));
    EXPECT_EQ(c[1], (rgb3{20, 12, 14}));
    EXPECT_EQ(c[2], (rgb3{31, 31, 31}));
    // Tie between c0 (L1 = 24) and c1 (L1 = 24): the lowest index is replaced.
    c = initial_centroids(ctx, 3, 32, rgb3{8, 8, 8});
    EXPECT_EQ(c[0], (rgb3{8, 8, 8}));
    EXPECT_EQ(c[1], (rgb3{16, 16, 16}));
    // K = 4: 31*k/3 rounded half up: 0, 10 (10.33), 21 (20.67), 31.
    // L1 distances 62, 52, 41, 31: the last is replaced.
    c = initial_centroids(ctx, 4, 32, rgb3{31, 31, 0});
    EXPECT_EQ(c[1], (rgb3{10, 10, 10}));
    EXPECT_EQ(c[2], (rgb3{21, 21, 21}));
    EXPECT_EQ(c[3], (rgb3{31, 31, 0}));
}

TEST(kmeans, ties_go_to_the_lowest_cluster) {
    // One entry at (1,1,1), centroids (0,0,0) and (2,2,2): L1 distance 3 to both.
    const std::vector<uint32_t> keys = {pack_key(1, 1, 1, 3)};
    const std::vector<uint32_t> counts = {5};
    free_ctx ctx;
    const auto r = kmeans(ctx, direct_view<const uint32_t>{keys.data()},
                          direct_view<const uint32_t>{counts.data()}, 1, 3,
                          {rgb3{0, 0, 0}, rgb3{2, 2, 2}}, 10);
    EXPECT_EQ(r.assign[0], 0);
    EXPECT_EQ(r.weights[0], 5);
    EXPECT_EQ(r.weights[1], 0);
    EXPECT_EQ(r.centroids[0], (rgb3{1, 1, 1}));
    EXPECT_EQ(r.centroids[1], (rgb3{2, 2, 2})); // empty cluster keeps its centroid
    EXPECT_EQ(r.iterations, 2);                 // changed once, then stable
}

TEST(kmeans, rounded_weighted_update_and_iteration_cap) {
    // Entries (0,0,0) x1 and (3,3,3) x1 in one cluster: (0 + 3 + 1) / 2 = 2 (half rounds up).
    const std::vector<uint32_t> keys = {pack_key(0, 0, 0, 3), pack_key(3, 3, 3, 3),
                                        pack_key(30, 30, 30, 3)};
    const std::vector<uint32_t> counts = {1, 1, 4};
    free_ctx ctx;
    const auto capped = kmeans(ctx, direct_view<const uint32_t>{keys.data()},
                               direct_view<const uint32_t>{counts.data()}, 3, 3,
                               {rgb3{0, 0, 0}, rgb3{31, 31, 31}}, 1);
    EXPECT_EQ(capped.iterations, 1);
    EXPECT_EQ(capped.centroids[0], (rgb3{2, 2, 2}));
    EXPECT_EQ(capped.centroids[1], (rgb3{30, 30, 30}));
    ASSERT_EQ(capped.history.size(), 1u);
    const auto full = kmeans(ctx, direct_view<const uint32_t>{keys.data()},
                             direct_view<const uint32_t>{counts.data()}, 3, 3,
                             {rgb3{0, 0, 0}, rgb3{31, 31, 31}}, 10);
    EXPECT_EQ(full.iterations, 2);
    EXPECT_EQ(full.centroids, capped.centroids);
}

TEST(covariance_sums, regularised_and_signed) {
    // Cluster 0: (1,2,3) x2 and (3,2,1) x2 around centroid (2,2,2): d = (-1,0,1) and (1,0,-1).
    const std::vector<uint32_t> keys = {pack_key(1, 2, 3, 3), pack_key(3, 2, 1, 3),
                                        pack_key(9, 9, 9, 3)};
    const std::vector<uint32_t> counts = {2, 2, 7};
    kmeans_result km;
    km.centroids = {rgb3{2, 2, 2}, rgb3{9, 9, 9}, rgb3{31, 31, 31}};
    km.weights = {4, 7, 0};
    km.assign = {0, 0, 1};
    free_ctx ctx;
    const auto models = covariance_sums(ctx, direct_view<const uint32_t>{keys.data()},
                                        direct_view<const uint32_t>{counts.data()}, 3, 3, km);
    ASSERT_EQ(models.size(), 2u); // the empty cluster gives no model
    // rr = 2*1 + 2*1 + W(4) = 8; rb = 2*(-1) + 2*(-1) = -4; bb = 8; gg = 0 + 4.
    EXPECT_EQ(models[0].cms.e, (std::array<int64_t, 6>{8, 0, -4, 4, 0, 8}));
    // A single-bin cluster: CMS = W * I, so its determinant is W^3, not zero.
    EXPECT_EQ(models[1].cms.e, (std::array<int64_t, 6>{7, 0, 0, 7, 0, 7}));
    EXPECT_EQ(determinant(models[1].cms, adjugate(models[1].cms)), i128(343));
}

TEST(adjugate, exact_at_the_largest_widths) {
    // Entries near 2^26 (the largest a capped model's CMS reaches): M * adj(M) = det(M) * I
    // checked in 128 bits, and det against an expansion along the last row.
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        sym3 m;
        const int64_t big = int64_t(1) << 26;
        for (int i = 0; i < 6; ++i) m.e[i] = int64_t(rng() % uint64_t(2 * big)) - big;
        const sym3 a = adjugate(m);
        const i128 det = determinant(m, a);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) {
                i128 s = 0;
                for (int k = 0; k < 3; ++k) s += i128(m.at(r, k)) * a.at(k, c);
                EXPECT_TRUE(s == (r == c ? det : 0)) << "row " << r << " col " << c;
            }
        const i128 det_row2 = i128(m.at(2, 0)) * a.at(2, 0) + i128(m.at(2, 1)) * a.at(2, 1) +
                              i128(m.at(2, 2)) * a.at(2, 2);
        EXPECT_TRUE(det == det_row2);
    }
    // A known value: diag(2^26, 2^26, 2^26) has det 2^78 (beyond 64 bits).
    sym3 d;
    d.e = {int64_t(1) << 26, 0, 0, int64_t(1) << 26, 0, int64_t(1) << 26};
    EXPECT_EQ(to_decimal(determinant(d, adjugate(d))), "302231454903657293676544");
    EXPECT_EQ(to_decimal(-determinant(d, adjugate(d))), "-302231454903657293676544");
}

TEST(horizon, largest_drop_lowest_row_on_ties_and_zero_without_transition) {
    free_ctx ctx;
    std::vector<uint32_t> sums = {10, 10, 4, 4, 1, 1};
    EXPECT_EQ(horizon_from_row_sums(ctx, direct_view<const uint32_t>{sums.data()}, 6), 2);
    sums = {10, 5, 5, 0}; // drops of 5 at rows 1 and 3: the lowest row wins
    EXPECT_EQ(horizon_from_row_sums(ctx, direct_view<const uint32_t>{sums.data()}, 4), 1);
    sums = {3, 3, 3, 3}; // no transition
    EXPECT_EQ(horizon_from_row_sums(ctx, direct_view<const uint32_t>{sums.data()}, 4), 0);
    sums = {0, 1, 2, 3}; // only rises
    EXPECT_EQ(horizon_from_row_sums(ctx, direct_view<const uint32_t>{sums.data()}, 4), 0);
}

TEST(horizon, ground_like_test_is_per_channel_squared_distance) {
    // mu' = (10, 10, 10), var' = (4, 4, 4): a channel 2 away (shifted) is ground, 3 away is not.
    const auto row = pixels({{80, 80, 80}, {96, 80, 80}, {104, 80, 80}, {80, 80, 56}});
    free_ctx ctx;
    EXPECT_EQ(nonground_row_sum(ctx, direct_view<const uint8_t>{row.data()}, 4, 3, rgb3{10, 10, 10},
                                rgb3{4, 4, 4}),
              2u); // (13-10)^2 = 9 > 4 and (7-10)^2 = 9 > 4
}

TEST(scoring, mahalanobis_threshold_is_inclusive) {
    // Model: mu (10,10,10), CMS = 4*I with W = 4 (CM = I): ACMS = 16*I, DCMS = 64.
    // W * d^T ACMS d <= th * DCMS  <=>  4*16*|d|^2 <= 9*64  <=>  |d|^2 <= 9.
    learned_model l{true, {10, 10, 10}, {}, 4, {}, 0};
    l.cms.e = {4, 0, 0, 4, 0, 4};
    l.acms = adjugate(l.cms);
    l.dcms = determinant(l.cms, l.acms);
    const auto models = scoring_models({l});
    uint32_t tests = 0;
    EXPECT_TRUE(pixel_navigable(models, rgb3{13, 10, 10}, 9, tests)); // |d|^2 = 9
    EXPECT_EQ(tests, 1u);
    EXPECT_TRUE(pixel_navigable(models, rgb3{12, 12, 11}, 9, tests));  // 4 + 4 + 1 = 9
    EXPECT_FALSE(pixel_navigable(models, rgb3{12, 12, 12}, 9, tests)); // 12 > 9
    EXPECT_EQ(tests, 1u);
    EXPECT_FALSE(pixel_navigable(models, rgb3{12, 12, 12}, 11, tests)); // threshold moves it
    EXPECT_TRUE(pixel_navigable(models, rgb3{12, 12, 12}, 12, tests));
}

TEST(golden, nothing_navigable_above_twice_the_horizon) {
    // Sky-blue top, uniform sand below: the LUT learns sand, and sand-coloured pixels above
    // 2h (painted into the sky) must still not be navigable.
    lnt_params p;
    rgb_image img(p.width, p.height);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            uint8_t* px = img.row(y) + std::size_t(x) * 3;
            const bool sky = y < 200 && !(x < 40 && y > 20); // a sand-coloured patch in the sky
            px[0] = sky ? 90 : uint8_t(170 + (x + y) % 5);
            px[1] = sky ? 140 : uint8_t(130 + (x * 3 + y) % 5);
            px[2] = sky ? 230 : uint8_t(90 + (x + 2 * y) % 5);
        }
    golden_model model(p);
    const frame_result r = model.process(img);
    // Decimated row 100 still blends sky rows 198-199 (weights 1 and 4 of 16), so the drop
    // to an all-ground row sum is at row 101.
    EXPECT_EQ(r.horizon, 101);
    for (int y = 0; y < 2 * r.horizon; ++y)
        for (int x = 0; x < p.width; ++x)
            ASSERT_EQ(r.mask.px[std::size_t(y) * p.width + x], 0) << "at (" << x << "," << y << ")";
    // Below 2h the sand is navigable.
    EXPECT_EQ(r.mask.px[std::size_t(400) * p.width + 320], 255);
    EXPECT_EQ(r.work.pixels_scored, uint64_t(p.height - 2 * r.horizon) * p.width);
}

TEST(golden, invalid_roi_skips_learning_and_keeps_the_lut) {
    lnt_params p;
    rgb_image img(p.width, p.height);
    for (std::size_t i = 0; i < img.px.size(); ++i) img.px[i] = uint8_t(100 + (i * 7) % 13);
    golden_model model(p);
    const frame_result first = model.process(img, false);
    EXPECT_EQ(first.horizon, 0); // no valid ROI yet: no ground model
    EXPECT_EQ(first.navigable, 0u);
    EXPECT_TRUE(std::none_of(first.lut.begin(), first.lut.end(),
                             [](const learned_model& l) { return l.used; }));
    const frame_result learned = model.process(img, true);
    EXPECT_GT(learned.navigable, 0u);
    const frame_result skipped = model.process(img, false);
    EXPECT_EQ(skipped.lut, learned.lut);
    EXPECT_EQ(skipped.work.lut.updates + skipped.work.lut.additions, 0);
    EXPECT_EQ(skipped.mu_shifted, learned.mu_shifted); // S9 uses the last valid statistics
    EXPECT_EQ(skipped.mask.px, learned.mask.px);
}

TEST(golden, wrong_frame_size_is_an_error_naming_the_frame) {
    golden_model model(lnt_params{});
    try {
        model.process(rgb_image(320, 240));
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("frame 0 is 320x240"), std::string::npos) << e.what();
    }
}
