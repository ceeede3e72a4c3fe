// The PNG files runs write (src/report/png.cpp): every pixel read back by OpenCV's decoder, the
// header's fields and the fixed IEND chunk checked byte for byte, and bad sizes and unwritable
// paths refused with their reason.
#include "report/png.hpp"
#include "report/report.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace lnt;

namespace {

std::vector<uint8_t> pattern(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> px(n);
    for (auto& v : px) v = uint8_t(rng());
    return px;
}

cv::Mat decode(const std::string& png) {
    const std::vector<uint8_t> bytes(png.begin(), png.end());
    return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

uint32_t be32(const std::string& s, std::size_t at) {
    return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
           uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
}

} // namespace

TEST(Png, GreyPixelsReadBackExactly) {
    for (const auto& [w, h] : {std::pair{1, 1}, {37, 23}, {320, 240}}) {
        const auto px = pattern(std::size_t(w) * h, unsigned(w));
        const cv::Mat img = decode(report::encode_png(w, h, 1, px.data()));
        ASSERT_EQ(img.type(), CV_8UC1) << w << "x" << h;
        ASSERT_EQ(img.cols, w);
        ASSERT_EQ(img.rows, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                ASSERT_EQ(img.at<uint8_t>(y, x), px[std::size_t(y) * w + x]) << x << "," << y;
    }
}

TEST(Png, RgbPixelsReadBackExactly) {
    const int w = 19, h = 11;
    const auto px = pattern(std::size_t(w) * h * 3, 7);
    const cv::Mat img = decode(report::encode_png(w, h, 3, px.data()));
    ASSERT_EQ(img.type(), CV_8UC3);
    ASSERT_EQ(img.cols, w);
    ASSERT_EQ(img.rows, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const cv::Vec3b bgr = img.at<cv::Vec3b>(y, x); // OpenCV decodes to BGR
            const uint8_t* rgb = &px[(std::size_t(y) * w + x) * 3];
            ASSERT_EQ(bgr[2], rgb[0]) << x << "," << y;
            ASSERT_EQ(bgr[1], rgb[1]) << x << "," << y;
            ASSERT_EQ(bgr[0], rgb[2]) << x << "," << y;
        }
}

TEST(Png, HeaderAndEndAreThoseOfTheSpecification) {
    const auto px = pattern(640 * 3 * 2, 1);
    const std::string png = report::encode_png(640, 2, 3, px.data());
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(be32(png, 8), 13u); // IHDR's length
    EXPECT_EQ(png.substr(12, 4), "IHDR");
    EXPECT_EQ(be32(png, 16), 640u);
    EXPECT_EQ(be32(png, 20), 2u);
    EXPECT_EQ(png[24], 8); // bit depth
    EXPECT_EQ(png[25], 2); // truecolour
    EXPECT_EQ(png.substr(26, 3), std::string(3, '\0'));
    // IEND: no data, and its CRC-32 is the constant of the specification's example files.
    EXPECT_EQ(png.substr(png.size() - 12), std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12));
}

TEST(Png, SizesAPngCannotHoldAreRefused) {
    const uint8_t px[4] = {};
    EXPECT_THROW(report::encode_png(1, 1, 4, px), std::invalid_argument);
    EXPECT_THROW(report::encode_png(0, 1, 1, px), std::invalid_argument);
    EXPECT_THROW(report::encode_png(1, -1, 1, px), std::invalid_argument);
}

TEST(Png, AMaskThatCannotBeWrittenNamesTheFileAndTheReason) {
    const lnt::test::temp_dir d("lnt_png");
    mask_image m(2, 1);
    m.px[1] = 255;
    const std::string path = d / "missing/0000.png";
    try {
        report::write_mask_png(path, m);
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()),
                  path + ": cannot write the mask (No such file or directory)");
    }
    report::write_mask_png(d / "0000.png", m);
    const cv::Mat back = cv::imread(d / "0000.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_8UC1);
    EXPECT_EQ(back.at<uint8_t>(0, 0), 0);
    EXPECT_EQ(back.at<uint8_t>(0, 1), 255);
}
