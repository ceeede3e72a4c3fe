// S8: each LUT action on hand-built models (lnt-algorithm.md, "S8 - LUT creation and update").
#include "lnt/kernels.hpp"

#include <gtest/gtest.h>

using namespace lnt;

namespace {

training_model model_at(rgb3 mu, int64_t w, int64_t var = 1) {
    training_model t;
    t.mu = mu;
    t.w = w;
    t.cms.e = {var * w, 0, 0, var * w, 0, var * w}; // CM = var * I
    t.acms = adjugate(t.cms);
    t.dcms = determinant(t.cms, t.acms);
    return t;
}

lnt_params small_lut(int n) {
    lnt_params p;
    p.n = n;
    p.k = 2;
    return p;
}

} // namespace

TEST(lut, first_frame_fills_by_addition_in_slot_order) {
    std::vector<learned_model> lut(4);
    free_ctx ctx;
    const auto act =
        update_lut(ctx, lut, {model_at({1, 1, 1}, 10), model_at({20, 20, 20}, 30)}, small_lut(4));
    EXPECT_EQ(act.additions, 2);
    EXPECT_TRUE(lut[0].used && lut[1].used && !lut[2].used);
    EXPECT_EQ(lut[1].mu, (rgb3{20, 20, 20}));
    EXPECT_TRUE(lut[1].dcms == i128(30 * 30) * 30); // S7's values are cached in the slot
}

TEST(lut, match_threshold_is_eq13_without_division) {
    // CM_L = CM_T = I, so (CM_L + CM_T)^-1 = I/2 and the test is |d|^2 / 2 <= th_match.
    learned_model l{true, {10, 10, 10}, {}, 8, {}, 0};
    l.cms.e = {8, 0, 0, 8, 0, 8};
    EXPECT_TRUE(models_match(l, model_at({11, 11, 10}, 4), 1));  // |d|^2 = 2: 1 <= 1
    EXPECT_FALSE(models_match(l, model_at({11, 11, 11}, 4), 1)); // |d|^2 = 3: 1.5 > 1
    EXPECT_TRUE(models_match(l, model_at({11, 11, 11}, 4), 2));
}

TEST(lut, update_takes_the_lowest_matching_slot_with_weighted_rounded_mean) {
    std::vector<learned_model> lut(3);
    free_ctx ctx;
    const lnt_params p = small_lut(3);
    update_lut(ctx, lut, {model_at({10, 10, 10}, 3), model_at({10, 10, 11}, 5)}, p);
    ASSERT_TRUE(lut[0].used); // the second matched the first (|d|^2 = 1) and updated it
    EXPECT_FALSE(lut[1].used);
    // mean: (10*3 + 11*5 + 4) / 8 = 89 / 8 = 11 (B); (10*3 + 10*5 + 4) / 8 = 10 (R, G).
    EXPECT_EQ(lut[0].mu, (rgb3{10, 10, 11}));
    EXPECT_EQ(lut[0].w, 8);
    EXPECT_EQ(lut[0].cms.e, (std::array<int64_t, 6>{8, 0, 0, 8, 0, 8})); // CMS_L += CMS_T
    EXPECT_TRUE(lut[0].dcms == 512);                                     // refreshed
    // A model matching slots 0 and 1 updates slot 0 only.
    lut[1] = lut[0];
    const auto act = update_lut(ctx, lut, {model_at({10, 10, 11}, 8)}, p);
    EXPECT_EQ(act.updates, 1);
    EXPECT_EQ(lut[0].w, 16);
    EXPECT_EQ(lut[1].w, 8);
}

TEST(lut, weight_cap_halves_weight_and_cms_with_floor) {
    std::vector<learned_model> lut(3);
    lnt_params p = small_lut(3);
    p.w_cap = 10;
    free_ctx ctx;
    training_model a = model_at({5, 5, 5}, 6);
    a.cms.e = {12, -3, 5, 12, 1, 12}; // odd and negative entries: >> 1 floors
    a.acms = adjugate(a.cms);
    a.dcms = determinant(a.cms, a.acms);
    update_lut(ctx, lut, {a}, p);
    const auto act = update_lut(ctx, lut, {model_at({5, 5, 5}, 30)}, p);
    EXPECT_EQ(act.updates, 1);
    // W: 6 + 30 = 36 -> 18 -> 9 (two halvings); CMS = a.cms + 30*I, then >> 1 twice.
    EXPECT_EQ(act.halvings, 2);
    EXPECT_EQ(lut[0].w, 9);
    EXPECT_EQ(lut[0].cms.e, (std::array<int64_t, 6>{(42 >> 1) >> 1, (-3 >> 1) >> 1, (5 >> 1) >> 1,
                                                    (42 >> 1) >> 1, 0, (42 >> 1) >> 1}));
    EXPECT_EQ(lut[0].cms.e[1], -1); // floor, not truncation towards zero
    EXPECT_TRUE(lut[0].dcms == determinant(lut[0].cms, adjugate(lut[0].cms)));
}

TEST(lut, full_lut_replaces_the_lightest_with_the_heaviest_aside) {
    std::vector<learned_model> lut(3);
    const lnt_params p = small_lut(3);
    free_ctx ctx;
    update_lut(ctx, lut,
               {model_at({0, 0, 0}, 50), model_at({10, 10, 10}, 5), model_at({20, 20, 20}, 40)}, p);
    // Two new colours, far from every slot: the heavier (W 30) replaces slot 1 (W 5); the
    // lighter (W 20) is then compared with the new lightest (W 30) and discarded.
    const auto act = update_lut(ctx, lut, {model_at({31, 0, 0}, 20), model_at({0, 31, 0}, 30)}, p);
    EXPECT_EQ(act.replacements, 1);
    EXPECT_EQ(act.discards, 1);
    EXPECT_EQ(act.additions + act.updates, 0);
    EXPECT_EQ(lut[1].mu, (rgb3{0, 31, 0}));
    EXPECT_EQ(lut[1].w, 30);
    EXPECT_TRUE(lut[1].dcms == i128(30) * 30 * 30);
}

TEST(lut, equal_weight_is_not_enough_to_replace) {
    std::vector<learned_model> lut(3);
    const lnt_params p = small_lut(3);
    free_ctx ctx;
    update_lut(ctx, lut,
               {model_at({0, 0, 0}, 9), model_at({10, 10, 10}, 9), model_at({20, 20, 20}, 9)}, p);
    const std::vector<learned_model> before = lut;
    const auto act = update_lut(ctx, lut, {model_at({31, 0, 0}, 9)}, p);
    EXPECT_EQ(act.discards, 1); // W_L < W_T is required
    EXPECT_EQ(act.replacements, 0);
    EXPECT_EQ(lut, before);
}
