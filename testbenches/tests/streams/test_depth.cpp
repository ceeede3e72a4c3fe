// The synthetic source's depth texture (synthetic:SEED:depth=N): after S1 the ROI holds exactly
// N distinct histogram keys. The keys are counted here from OpenCV's pyrDown, which the spec
// names as S1's independent oracle, and the ROI and key definitions of the spec (S2).
#include "streams/streams.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <string>
#include <vector>

using namespace lnt;
using namespace lnt::streams;

namespace {

// The number of distinct keys (t_R << 10 | t_G << 5 | t_B, t = z >> shift) over the ROI of
// the decimated frame.
std::size_t roi_keys(const rgb_image& image, const roi_geometry& roi) {
    const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.px.data()));
    cv::Mat dec;
    cv::pyrDown(src, dec);
    // A flag per possible key (15 bits), not a std::set: this runs for some 850 depths, and
    // unoptimised (the tests' -O0 under ASan) a set took most of the test's time.
    std::vector<uint8_t> seen(1 << 15);
    std::size_t keys = 0;
    for (int i = 0; i < (1 << roi.rows_log2); ++i) {
        const uint8_t* z = dec.ptr<uint8_t>(roi.row + i) + 3 * roi.col;
        for (int j = 0; j < (1 << roi.cols_log2); ++j, z += 3) {
            const int key =
                (z[0] >> roi.shift) << 10 | (z[1] >> roi.shift) << 5 | z[2] >> roi.shift;
            keys += seen[std::size_t(key)] == 0;
            seen[std::size_t(key)] = 1;
        }
    }
    return keys;
}

std::vector<frame> read_frames(const std::string& source, int n, stream_options o = {}) {
    o.max_frames = n;
    auto s = open_stream(source, o);
    std::vector<frame> frames;
    for (frame f; s->next(f);) frames.push_back(std::move(f));
    return frames;
}

std::string stream_error_of(const std::string& source, const stream_options& o = {}) {
    try {
        open_stream(source, o);
    } catch (const stream_error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(SyntheticDepth, TheRoiHoldsExactlyTheRequestedKeysOnSeveralSeedsAndFrames) {
    // Small depths, the steps of the layout (one row code of 128 column codes, then a second
    // row code; 32 codes, where the zigzag turns into the third channel), and the largest.
    for (const uint32_t seed : {1u, 7u, 90210u})
        for (const int depth : {1, 2, 16, 31, 32, 33, 127, 128, 129, 257, 1000, 2049, 4095, 4096})
            for (const frame& f : read_frames(
                     "synthetic:" + std::to_string(seed) + ":depth=" + std::to_string(depth), 2))
                EXPECT_EQ(roi_keys(f.image, roi_geometry{}), std::size_t(depth)) << f.source;
}

TEST(SyntheticDepth, EveryDepthUpToTheMaximumIsExact) {
    // Each depth painted on one rendered frame (the texture covers the ROI and its ring).
    const synthetic_frame base = render_synthetic(3, 0, 640, 480);
    const roi_geometry roi;
    ASSERT_EQ(synthetic_max_depth(roi), 4096);
    std::vector<int> wrong;
    synthetic_frame f; // assigned, not constructed, each time: it keeps its buffers
    for (int depth = 1; depth <= 4096; depth += depth < 300 ? 1 : 7) {
        f = base;
        paint_depth_texture(f, 3, int(depth % 5), depth, roi);
        if (roi_keys(f.image, roi) != std::size_t(depth)) wrong.push_back(depth);
    }
    EXPECT_TRUE(wrong.empty()) << wrong.size() << " depths differ, the first " << wrong.front();
}

TEST(SyntheticDepth, OtherRoiGeometriesAndShifts) {
    struct geometry_case {
        roi_geometry roi;
        int max; // min(2^P, L) * min(2^Q, L^2), L = 256 >> shift
    };
    const std::vector<geometry_case> cases = {
        {{176, 96, 6, 7, 4}, 16 * 128},  // L = 16: 16 row codes, 128 column codes
        {{176, 96, 6, 7, 5}, 8 * 64},    // L = 8: column codes limited to 8 * 8
        {{0, 0, 3, 4, 3}, 8 * 16},       // top-left corner: S1 reflects at the border
        {{200, 304, 5, 4, 3}, 32 * 16}}; // bottom-right corner
    for (const geometry_case& c : cases) {
        SCOPED_TRACE("ROI at " + std::to_string(c.roi.row) + "," + std::to_string(c.roi.col) +
                     " shift " + std::to_string(c.roi.shift));
        ASSERT_EQ(synthetic_max_depth(c.roi), c.max);
        stream_options o;
        o.roi = c.roi;
        for (const int depth : {1, 5, c.max / 3, c.max - 1, c.max})
            for (const frame& f : read_frames("synthetic:5:depth=" + std::to_string(depth), 1, o))
                EXPECT_EQ(roi_keys(f.image, c.roi), std::size_t(depth)) << f.source;
    }
}

TEST(SyntheticDepth, IsDeterministicAndNamed) {
    const std::vector<frame> a = read_frames("synthetic:4:depth=300", 3);
    const std::vector<frame> b = read_frames("synthetic:4:depth=300", 3);
    ASSERT_EQ(a.size(), 3u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_TRUE(a[i].image.px == b[i].image.px) << i;
        EXPECT_TRUE(a[i].truth->px == b[i].truth->px) << i;
    }
    EXPECT_EQ(a[1].source, "synthetic:4:depth=300#1");
    EXPECT_FALSE(a[0].image.px == a[1].image.px) << "frames differ";
    EXPECT_FALSE(a[0].image.px == read_frames("synthetic:5:depth=300", 1)[0].image.px)
        << "seeds differ";
    // The seed defaults to 1; outside the ROI and its ring the frame is the terrain's.
    const std::vector<frame> d = read_frames("synthetic:depth=300", 1);
    EXPECT_EQ(d[0].source, "synthetic:1:depth=300#0");
    const synthetic_frame plain = render_synthetic(1, 0, 640, 480);
    auto same_pixel = [&](int y, int x) {
        const std::size_t at = (std::size_t(y) * 640 + x) * 3;
        return std::equal(plain.image.px.begin() + at, plain.image.px.begin() + at + 3,
                          d[0].image.px.begin() + at);
    };
    // The texture's blocks are decimated rows 175..240 and columns 95..224.
    for (const auto& [y, x] : std::vector<std::pair<int, int>>{
             {0, 0}, {2 * 175 - 1, 300}, {479, 2 * 95 - 1}, {479, 2 * 225}, {400, 639}})
        EXPECT_TRUE(same_pixel(y, x)) << y << "," << x;
    int changed = 0;
    for (int y = 2 * 175; y < 480; ++y)
        for (int x = 2 * 95; x < 2 * 225; ++x) changed += !same_pixel(y, x);
    EXPECT_GT(changed, 130 * 260 / 2) << "the texture covers the ROI and its ring";
    EXPECT_EQ(synthetic_source_name(parse_synthetic_source("synthetic:007:depth=016")),
              "synthetic:7:depth=16");
    EXPECT_EQ(synthetic_source_name(parse_synthetic_source("synthetic")), "synthetic:1");
}

TEST(SyntheticDepth, BadDepthsAreErrorsNamingTheSource) {
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"synthetic:1:depth=0", "the depth must be a whole number >= 1, got '0'"},
        {"synthetic:1:depth=", "the depth must be a whole number >= 1, got ''"},
        {"synthetic:1:depth=-3", "got '-3'"},
        {"synthetic:1:depth=12x", "got '12x'"},
        {"synthetic:1:depth=4097", "the depth must be 1..4096 for a 64x128 ROI at lnt.shift 3"},
        {"synthetic:1:deep=3", "expected depth=N after the seed, got 'deep=3'"},
        {"synthetic:1:depth=4:more", "unexpected 'more'"},
        {"synthetic:1:", "expected depth=N after the seed, got ''"},
        {"synthetic:x:depth=4", "the seed must be a decimal number"}};
    for (const auto& [source, why] : bad) {
        const std::string e = stream_error_of(source);
        EXPECT_NE(e.find(source + ": "), std::string::npos) << source << " -> " << e;
        EXPECT_NE(e.find(why), std::string::npos) << source << " -> " << e;
    }
    stream_options narrow;
    narrow.roi.shift = 2;
    EXPECT_NE(stream_error_of("synthetic:1:depth=8", narrow).find("needs lnt.shift >= 3"),
              std::string::npos);
    stream_options small;
    small.width = 64;
    small.height = 48;
    EXPECT_NE(stream_error_of("synthetic:1:depth=8", small).find("lies outside the 32x24"),
              std::string::npos);
    // Without depth=N the ROI is not drawn on, so a small frame is still fine.
    EXPECT_EQ(stream_error_of("synthetic:1", small), "");
}
