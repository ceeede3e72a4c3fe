// The floating-point reference agrees with the integer golden model to within what the integer
// data path costs, on the embedded stream; and the quality measures are what they claim.
#include "lnt/float_ref.hpp"
#include "lnt/golden.hpp"
#include "streams/streams.hpp"

#include <gtest/gtest.h>

using namespace lnt;

TEST(float_reference, agrees_with_the_integer_model_on_the_synthetic_stream) {
    const lnt_params p;
    golden_model golden(p);
    float_model reference(p);
    // Measured on this stream: mean difference 0.9%, worst 7.3% (frame 8, where the floored
    // sigma'^2 moves the horizon by 5 decimated rows: 10 full rows x 640 = 2% of the frame,
    // the rest from models matching differently). The bounds leave room for that, not more.
    double worst = 0, sum = 0;
    const int frames = 12;
    for (int i = 0; i < frames; ++i) {
        const auto f =
            streams::render_synthetic(streams::synthetic_default_seed, i, p.width, p.height);
        const frame_result r = golden.process(f.image);
        const float_result fr = reference.process(f.image);
        SCOPED_TRACE("frame " + std::to_string(i));
        // The mean differs only by the integer shift's floor: less than one 8-bit level.
        for (int c = 0; c < 3; ++c) EXPECT_LT(std::abs(fr.mu[c] - r.mu[c]), 1.0);
        EXPECT_LE(std::abs(fr.horizon - r.horizon), 8);
        const double diff = mask_difference(r.mask, fr.mask);
        worst = std::max(worst, diff);
        sum += diff;
    }
    EXPECT_LT(sum / frames, 0.02) << "integer and float masks differ on more than 2% on average";
    EXPECT_LT(worst, 0.10) << "a frame's integer and float masks differ on more than 10%";
}

TEST(float_reference, quality_measures) {
    mask_image a(4, 1), b(4, 1);
    a.px = {255, 255, 0, 0};
    b.px = {255, 0, 255, 0};
    EXPECT_DOUBLE_EQ(mask_difference(a, b), 0.5);
    EXPECT_DOUBLE_EQ(mask_iou(a, b), 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(mask_iou(a, a), 1.0);
    mask_image empty(4, 1);
    EXPECT_DOUBLE_EQ(mask_iou(empty, empty), 1.0);
    EXPECT_THROW(mask_difference(a, mask_image(2, 1)), std::invalid_argument);
}
