// Image streams: directory, single image, video and synthetic sources, the checks on every
// frame (decodes, 8-bit, colour, size), --resize, ROI-validity files and ground truth.
#include "streams/streams.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using namespace lnt;
using namespace lnt::streams;

namespace {

// Each test's files in a fresh directory named after the suite.
struct temp_dir : lnt::test::temp_dir {
    temp_dir() : lnt::test::temp_dir("lnt_streams") {}
};

// OpenCV colours are BGR; the helpers take RGB so the tests read like the frames they check.
cv::Scalar bgr(int r, int g, int b) {
    return cv::Scalar(b, g, r);
}

cv::Mat solid(int width, int height, int r, int g, int b) {
    return cv::Mat(height, width, CV_8UC3, bgr(r, g, b));
}

void write_image(const std::string& path, const cv::Mat& img) {
    ASSERT_TRUE(cv::imwrite(path, img)) << path;
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Keeps the first `keep` bytes of a file.
void truncate_to(const std::string& path, std::size_t keep) {
    const std::string bytes = read_bytes(path);
    ASSERT_GT(bytes.size(), keep);
    write_text(path, bytes.substr(0, keep));
}

// Expects `fn` to throw stream_error whose message contains every needle, and is one line.
template <typename Fn>
void expect_stream_error(Fn&& fn, const std::vector<std::string>& needles) {
    try {
        fn();
        ADD_FAILURE() << "no stream_error thrown (expected one mentioning '" << needles.front()
                      << "')";
    } catch (const stream_error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
        for (const std::string& n : needles)
            EXPECT_NE(what.find(n), std::string::npos) << "'" << n << "' missing from: " << what;
    }
}

// Every pixel of an RGB frame within `tol` of (r, g, b); reports the first that is not.
::testing::AssertionResult all_pixels_near(const rgb_image& f, int r, int g, int b, int tol = 0) {
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const uint8_t* p = f.row(y) + std::size_t(x) * 3;
            if (std::abs(p[0] - r) > tol || std::abs(p[1] - g) > tol || std::abs(p[2] - b) > tol)
                return ::testing::AssertionFailure()
                       << "pixel (" << x << ", " << y << ") is (" << int(p[0]) << ", " << int(p[1])
                       << ", " << int(p[2]) << "), expected (" << r << ", " << g << ", " << b
                       << ") +- " << tol;
        }
    return ::testing::AssertionSuccess();
}

std::vector<frame> read_all(frame_stream& s) {
    std::vector<frame> frames;
    for (frame f; s.next(f);) frames.push_back(f);
    return frames;
}

// Test cases group checks by theme: CTest runs each case as its own process, and loading
// OpenCV (imgcodecs pulls in GDAL) costs about 0.25 s a process.
#define PART(check)                                                                                \
    do {                                                                                           \
        SCOPED_TRACE(#check);                                                                      \
        check();                                                                                   \
    } while (0)

stream_options resized() {
    stream_options o;
    o.resize = true;
    return o;
}

// --- directory streams -------------------------------------------------------------------

void directory_sorted_by_name() {
    temp_dir d;
    // Written out of order; the colours tell which file a frame came from.
    write_image(d / "b.png", solid(640, 480, 0, 255, 0));
    write_image(d / "c.png", solid(640, 480, 0, 0, 255));
    write_image(d / "a.png", solid(640, 480, 255, 0, 0));
    write_text(d / "notes.txt", "not a frame");
    fs::create_directory(d / "sub.png"); // a directory, even with an image name, is no frame

    auto s = open_stream(d.path().string(), {});
    const std::vector<frame> frames = read_all(*s);
    ASSERT_EQ(frames.size(), 3u);
    const char* names[] = {"a.png", "b.png", "c.png"};
    const int colours[][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(frames[i].index, i);
        EXPECT_EQ(frames[i].source, names[i]);
        EXPECT_EQ(frames[i].image.width, 640);
        EXPECT_EQ(frames[i].image.height, 480);
        // Red written as BGR must arrive as RGB.
        EXPECT_TRUE(all_pixels_near(frames[i].image, colours[i][0], colours[i][1], colours[i][2]))
            << names[i];
        EXPECT_FALSE(frames[i].truth) << "a directory not called 'input' has no ground truth";
        EXPECT_TRUE(frames[i].roi_valid);
    }
    frame f;
    EXPECT_FALSE(s->next(f)) << "the stream stays at its end";
}

void directory_max_frames() {
    temp_dir d;
    for (const char* n : {"0.png", "1.png", "2.png"}) write_image(d / n, solid(640, 480, 9, 9, 9));
    stream_options o;
    o.max_frames = 2;
    auto s = open_stream(d.path().string(), o);
    EXPECT_EQ(read_all(*s).size(), 2u);
}

void directory_empty() {
    temp_dir d;
    write_text(d / "readme.txt", "no images here");
    expect_stream_error([&] { open_stream(d.path().string(), {}); },
                        {d.path().string(), "no image"});
}

void directory_corrupt_frame() {
    temp_dir d;
    write_image(d / "0.png", solid(640, 480, 1, 2, 3));
    write_text(d / "1.png", "garbage");
    auto s = open_stream(d.path().string(), {});
    frame f;
    ASSERT_TRUE(s->next(f));
    expect_stream_error([&] { s->next(f); }, {"1.png", "not an image"});
}

TEST(DirectoryStream, SortedFramesAndErrors) {
    PART(directory_sorted_by_name);
    PART(directory_max_frames);
    PART(directory_empty);
    PART(directory_corrupt_frame);
}

// --- single files ------------------------------------------------------------------------

void file_missing() {
    temp_dir d;
    const std::string p = d / "missing.png";
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "no such file"});
    expect_stream_error([&] { open_stream(p, {}); }, {p, "no such file"});
}

void file_is_a_directory() {
    temp_dir d;
    fs::create_directory(d / "frame.png");
    expect_stream_error([&] { load_frame_file(d / "frame.png", {}); },
                        {d / "frame.png", "not a regular file"});
}

TEST(FrameFile, UnreadableFileIsNamed) {
    temp_dir d;
    const std::string p = d / "locked.png";
    write_image(p, solid(640, 480, 1, 2, 3));
    fs::permissions(p, fs::perms::none);
    // Root (and CAP_DAC_OVERRIDE) reads the file anyway: nothing to test then.
    if (std::ifstream(p, std::ios::binary).good())
        GTEST_SKIP() << "running with the privilege to read a mode-000 file (uid " << geteuid()
                     << "); BadFilesAreNamed covers a path that is no readable file instead";
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "cannot be read"});
}

void file_text_named_png() {
    temp_dir d;
    const std::string p = d / "fake.png";
    write_text(p, "this is plain text, not a PNG\n");
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "not an image"});
}

void file_truncated_png() {
    temp_dir d;
    const std::string p = d / "cut.png";
    // Noise, so the compressed data is large and a cut lands inside the pixel data.
    cv::Mat img(480, 640, CV_8UC3);
    cv::randu(img, 0, 256);
    write_image(p, img);
    truncate_to(p, fs::file_size(p) / 2);
    // libpng's own line is not printed: lnt-sim's error quotes it.
    ::testing::internal::CaptureStderr();
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "not an image", ": libpng error: "});
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

void file_grayscale() {
    temp_dir d;
    const std::string p = d / "grey.png";
    write_image(p, cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "grayscale"});
}

void file_sixteen_bit() {
    temp_dir d;
    const std::string colour = d / "deep.png", grey = d / "deep_grey.png";
    write_image(colour, cv::Mat(480, 640, CV_16UC3, cv::Scalar(1000, 2000, 3000)));
    write_image(grey, cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000)));
    expect_stream_error([&] { load_frame_file(colour, {}); }, {colour, "16-bit"});
    expect_stream_error([&] { load_frame_file(grey, {}); }, {grey, "16-bit"});
}

void file_rgba() {
    temp_dir d;
    const std::string p = d / "alpha.png";
    // Alpha 0 everywhere: the colour must survive, not be premultiplied away.
    write_image(p, cv::Mat(480, 640, CV_8UC4, cv::Scalar(30, 20, 10, 0)));
    std::vector<std::string> warnings;
    stream_options o;
    o.warn = [&](const std::string& w) { warnings.push_back(w); };
    const rgb_image f = load_frame_file(p, o);
    ASSERT_EQ(f.width, 640);
    ASSERT_EQ(f.height, 480);
    ASSERT_EQ(f.px.size(), 640u * 480 * 3);
    EXPECT_TRUE(all_pixels_near(f, 10, 20, 30));
    // The alpha channel is dropped, and said.
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0], p + ": RGBA image: its alpha channel is ignored");
    EXPECT_NO_THROW(load_frame_file(p, {})) << "no warn: nothing said";
}

// A stream says each kind of warning once, for the first frame it concerns.
void directory_warns_once_a_kind() {
    temp_dir d;
    fs::create_directories(d / "in");
    for (const char* name : {"0.png", "1.png", "2.png"})
        write_image(d / (std::string("in/") + name),
                    cv::Mat(480, 640, CV_8UC4, cv::Scalar(30, 20, 10, 255)));
    // A JPEG with two stray bytes before its end-of-image marker: libjpeg decodes it and warns
    // ("Corrupt JPEG data: 1 extraneous bytes before marker 0xd9").
    std::vector<uchar> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", solid(640, 480, 90, 120, 150), jpeg));
    ASSERT_EQ(jpeg[jpeg.size() - 2], 0xFF);
    jpeg.insert(jpeg.end() - 2, {0x00, 0x00});
    ASSERT_EQ(jpeg[jpeg.size() - 1], 0xD9);
    for (const char* name : {"3.jpg", "4.jpg"})
        write_text(d / (std::string("in/") + name), std::string(jpeg.begin(), jpeg.end()));
    std::vector<std::string> warnings;
    stream_options o;
    o.warn = [&](const std::string& w) { warnings.push_back(w); };
    ::testing::internal::CaptureStderr();
    auto s = open_stream(d / "in", o);
    const std::vector<frame> frames = read_all(*s);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "libjpeg's warning got through";
    ASSERT_EQ(frames.size(), 5u);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_EQ(warnings[0], d / "in/0.png" +
                               ": RGBA image: its alpha channel is ignored (said for the first "
                               "such frame only)");
    EXPECT_NE(warnings[1].find(d / "in/3.jpg" + ": the decoder warns: Corrupt JPEG data"),
              std::string::npos)
        << warnings[1];
    EXPECT_NE(warnings[1].find("(said for the first such frame only)"), std::string::npos);
}

void file_wrong_size() {
    temp_dir d;
    const std::string p = d / "small.png";
    write_image(p, solid(320, 200, 1, 2, 3));
    expect_stream_error([&] { load_frame_file(p, {}); }, {p, "320x200", "640x480", "--resize"});
}

void file_other_target_size() {
    temp_dir d;
    const std::string p = d / "small.png";
    write_image(p, solid(320, 240, 1, 2, 3));
    stream_options o;
    o.width = 320;
    o.height = 240;
    const rgb_image f = load_frame_file(p, o);
    EXPECT_EQ(f.width, 320);
    EXPECT_EQ(f.height, 240);
    expect_stream_error([&] { load_frame_file(p, {}); }, {"320x240", "640x480"});
}

TEST(FrameFile, BadFilesAreNamed) {
    PART(file_missing);
    PART(file_is_a_directory);
    PART(file_text_named_png);
    PART(file_truncated_png);
}

// libjpeg only warns ("Premature end of JPEG file") on a truncated JPEG and OpenCV returns the
// image with the missing part grey; read_image() checks for the end-of-image marker instead.
TEST(FrameFile, TruncatedJpegIsAnError) {
    temp_dir d;
    const std::string p = d / "cut.jpg";
    cv::Mat img(480, 640, CV_8UC3);
    cv::randu(img, 0, 256);
    write_image(p, img);
    truncate_to(p, fs::file_size(p) / 2);
    expect_stream_error([&] { load_frame_file(p, {}); }, {p});
}

TEST(FrameFile, FormatAndSizeChecks) {
    PART(file_grayscale);
    PART(file_sixteen_bit);
    PART(file_rgba);
    PART(directory_warns_once_a_kind);
    PART(file_wrong_size);
    PART(file_other_target_size);
}

// --- resize ------------------------------------------------------------------------------

void resize_wide() {
    temp_dir d;
    const std::string p = d / "wide.png";
    // 800x480: the 4:3 crop is the centre 640 columns, so the red 80-column margins go.
    cv::Mat img = solid(800, 480, 0, 0, 255);
    img.colRange(0, 80).setTo(bgr(255, 0, 0));
    img.colRange(720, 800).setTo(bgr(255, 0, 0));
    write_image(p, img);
    const rgb_image f = load_frame_file(p, resized());
    ASSERT_EQ(f.width, 640);
    ASSERT_EQ(f.height, 480);
    EXPECT_TRUE(all_pixels_near(f, 0, 0, 255));
}

void resize_tall() {
    temp_dir d;
    const std::string p = d / "tall.png";
    // 640x600: the crop is the centre 480 rows.
    cv::Mat img = solid(640, 600, 0, 255, 0);
    img.rowRange(0, 60).setTo(bgr(255, 0, 0));
    img.rowRange(540, 600).setTo(bgr(255, 0, 0));
    write_image(p, img);
    const rgb_image f = load_frame_file(p, resized());
    ASSERT_EQ(f.height, 480);
    EXPECT_TRUE(all_pixels_near(f, 0, 255, 0));
}

void resize_layout_and_area_average() {
    temp_dir d;
    const std::string p = d / "hd.png";
    // 1280x720 -> crop 960x720 at x = 160 -> 640x480 (factor 1.5). Inside the crop: left half
    // red, right half blue; outside: green, which must not leak in.
    cv::Mat img = solid(1280, 720, 0, 255, 0);
    img.colRange(160, 640).setTo(bgr(255, 0, 0));
    img.colRange(640, 1120).setTo(bgr(0, 0, 255));
    write_image(p, img);
    const rgb_image f = load_frame_file(p, resized());
    ASSERT_EQ(f.width, 640);
    ASSERT_EQ(f.height, 480);
    for (int y : {0, 240, 479}) {
        const uint8_t* row = f.row(y);
        for (int x = 0; x < 640; ++x) {
            const uint8_t* px = row + std::size_t(x) * 3;
            EXPECT_EQ(px[1], 0) << "green leaked in at (" << x << ", " << y << ")";
            // Output column 320 is crop column 480, where red meets blue.
            EXPECT_EQ(px[0], x < 320 ? 255 : 0) << x;
            EXPECT_EQ(px[2], x < 320 ? 0 : 255) << x;
        }
    }
    // Area averaging, not nearest neighbour: every third column 30, the rest 0. Each output
    // pixel covers 1.5 input columns, half of a 30 one: 10 everywhere (nearest gives 0 or 30).
    cv::Mat stripes(720, 960, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int x = 1; x < 960; x += 3) stripes.col(x).setTo(cv::Scalar(30, 30, 30));
    write_image(p, stripes);
    const rgb_image g = load_frame_file(p, resized());
    EXPECT_TRUE(all_pixels_near(g, 10, 10, 10));
}

void resize_scale_up() {
    temp_dir d;
    const std::string p = d / "tiny.png";
    write_image(p, solid(160, 120, 7, 8, 9));
    const rgb_image f = load_frame_file(p, resized());
    EXPECT_EQ(f.width, 640);
    EXPECT_EQ(f.height, 480);
    EXPECT_TRUE(all_pixels_near(f, 7, 8, 9));
}

void resize_directory_stream() {
    temp_dir d;
    write_image(d / "a.png", solid(800, 600, 5, 5, 5));
    write_image(d / "b.png", solid(1024, 576, 6, 6, 6));
    expect_stream_error(
        [&] {
            auto s = open_stream(d.path().string(), {});
            read_all(*s);
        },
        {"a.png", "800x600", "--resize"});
    auto s = open_stream(d.path().string(), resized());
    const auto frames = read_all(*s);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_TRUE(all_pixels_near(frames[0].image, 5, 5, 5));
    EXPECT_TRUE(all_pixels_near(frames[1].image, 6, 6, 6));
}

TEST(Resize, CentreCropThenAreaResize) {
    PART(resize_wide);
    PART(resize_tall);
    PART(resize_layout_and_area_average);
    PART(resize_scale_up);
    PART(resize_directory_stream);
}

// --- video -------------------------------------------------------------------------------

// Writes `count` solid frames (frame i has grey level 20 + 40 i) as MJPG in an AVI.
std::string write_video(const temp_dir& d, int count, int width = 640, int height = 480) {
    const std::string p = d / "clip.avi";
    cv::VideoWriter w(p, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(width, height));
    if (!w.isOpened()) return {};
    for (int i = 0; i < count; ++i) {
        // A little texture so the frames are not tiny, and truncation cuts inside frames.
        cv::Mat img = solid(width, height, 20 + 40 * i, 20 + 40 * i, 20 + 40 * i);
        cv::Mat noise(height, width, CV_8UC3);
        cv::randu(noise, 0, 3);
        img += noise;
        w.write(img);
    }
    w.release();
    return p;
}

#define WRITE_VIDEO_OR_SKIP(var, ...)                                                              \
    const std::string var = write_video(__VA_ARGS__);                                              \
    if (var.empty()) GTEST_SKIP() << "cv::VideoWriter cannot write MJPG/AVI in this OpenCV build"

void video_in_order() {
    temp_dir d;
    WRITE_VIDEO_OR_SKIP(p, d, 5);
    auto s = open_stream(p, {});
    EXPECT_NE(s->description().find(p), std::string::npos) << s->description();
    const auto frames = read_all(*s);
    ASSERT_EQ(frames.size(), 5u);
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(frames[i].index, i);
        EXPECT_EQ(frames[i].source, "clip.avi#" + std::to_string(i));
        EXPECT_FALSE(frames[i].truth);
        // MJPG is lossy: a tolerance, but tight enough to tell neighbouring frames apart.
        const int v = 20 + 40 * i + 1;
        EXPECT_TRUE(all_pixels_near(frames[i].image, v, v, v, 8)) << "frame " << i;
    }
}

void video_max_frames() {
    temp_dir d;
    WRITE_VIDEO_OR_SKIP(p, d, 5);
    stream_options o;
    o.max_frames = 2;
    auto s = open_stream(p, o);
    EXPECT_EQ(read_all(*s).size(), 2u);
}

void video_wrong_size() {
    temp_dir d;
    WRITE_VIDEO_OR_SKIP(p, d, 2, 320, 180);
    auto s = open_stream(p, {});
    frame f;
    expect_stream_error([&] { s->next(f); }, {p + "#0", "320x180", "--resize"});
    auto r = open_stream(p, resized());
    const auto frames = read_all(*r);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1].image.width, 640);
    EXPECT_EQ(frames[1].image.height, 480);
}

void video_truncated() {
    temp_dir d;
    WRITE_VIDEO_OR_SKIP(p, d, 6);
    // Cut the file in the middle of the frame data: the AVI header still declares 6 frames
    // (the index at the end is gone), so decoding fewer must be reported as truncation.
    truncate_to(p, fs::file_size(p) / 2);
    std::size_t decoded = 0;
    try {
        auto s = open_stream(p, {});
        for (frame f; s->next(f);) ++decoded;
        ADD_FAILURE() << "a half-cut video read silently as " << decoded << " frames";
    } catch (const stream_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(p), std::string::npos) << what;
        EXPECT_NE(what.find("truncated"), std::string::npos) << what;
        EXPECT_LT(decoded, 6u);
    }
}

void video_missing_or_bogus() {
    temp_dir d;
    const std::string missing = d / "none.mp4", bogus = d / "bogus.avi", fake = d / "fake.mp4";
    expect_stream_error([&] { open_stream(missing, {}); }, {missing, "no such file"});
    write_text(bogus, "not a video at all");
    expect_stream_error(
        [&] {
            auto s = open_stream(bogus, {});
            read_all(*s);
        },
        {bogus});
    // FFmpeg's own "moov atom not found" is not printed: the error is the one line. (OpenCV's
    // log of the backends it tried is its own, which lnt-sim's main silences.)
    write_text(fake, "not a video at all");
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    ::testing::internal::CaptureStderr();
    expect_stream_error([&] { open_stream(fake, {}); }, {fake, "cannot be opened as a video"});
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    cv::utils::logging::setLogLevel(level);
    stream_options o;
    o.truth_dir = d.path().string();
    expect_stream_error([&] { open_stream(missing, o); }, {"--truth"});
}

TEST(VideoStream, ReadsFramesInOrder) {
    PART(video_in_order);
    PART(video_max_frames);
    PART(video_wrong_size);
}

// Known bug: a cut past ~60% into the last frame's JPEG data (the AVI index lost too) is
// decoded by FFmpeg with only an "overread" warning: all frames come out, the last one with
// a corrupt bottom, and no error. Enable once the video stream detects it.
void video_cut_inside_last_frame() {
    temp_dir d;
    WRITE_VIDEO_OR_SKIP(p, d, 6);
    // The file ends with the last frame's chunk and the 'idx1' index (16 bytes an entry).
    const std::string bytes = read_bytes(p);
    const std::size_t idx1 = bytes.rfind("idx1");
    const std::size_t last = bytes.rfind("00dc", idx1);
    ASSERT_NE(idx1, std::string::npos);
    ASSERT_NE(last, std::string::npos);
    // With most of the frame there (here 80%) it decodes; at half it does not (and is caught).
    truncate_to(p, last + (idx1 - last) * 4 / 5);
    expect_stream_error(
        [&] {
            auto s = open_stream(p, {});
            read_all(*s);
        },
        {p, "truncated"});
}
TEST(VideoStream, DISABLED_CutInsideTheLastFrameIsAnError) {
    video_cut_inside_last_frame();
}

TEST(VideoStream, TruncatedOrBogusVideoIsAnError) {
    PART(video_missing_or_bogus);
    PART(video_truncated);
}

// --- synthetic ---------------------------------------------------------------------------

void synthetic_deterministic() {
    const synthetic_frame a = render_synthetic(7, 3, 640, 480);
    const synthetic_frame b = render_synthetic(7, 3, 640, 480);
    const synthetic_frame c = render_synthetic(8, 3, 640, 480);
    const synthetic_frame next = render_synthetic(7, 4, 640, 480);
    ASSERT_EQ(a.image.px.size(), 640u * 480 * 3);
    ASSERT_EQ(a.truth.px.size(), 640u * 480);
    EXPECT_TRUE(a.image.px == b.image.px);
    EXPECT_TRUE(a.truth.px == b.truth.px);
    EXPECT_FALSE(a.image.px == c.image.px);
    EXPECT_FALSE(a.image.px == next.image.px) << "consecutive frames must differ";
}

// Counting frames renders them: small frames keep that cheap.
stream_options small_frames() {
    stream_options o;
    o.width = 64;
    o.height = 48;
    return o;
}

void synthetic_default_stream() {
    auto s = open_stream("synthetic", small_frames());
    EXPECT_EQ(s->description(), "synthetic:" + std::to_string(synthetic_default_seed));
    const auto frames = read_all(*s);
    ASSERT_EQ(frames.size(), std::size_t(synthetic_default_frames));
    EXPECT_EQ(synthetic_default_frames, 30);
    EXPECT_EQ(frames[2].source, "synthetic:1#2");
    const synthetic_frame r = render_synthetic(synthetic_default_seed, 2, 64, 48);
    EXPECT_TRUE(frames[2].image.px == r.image.px);
    ASSERT_TRUE(frames[2].truth);
    EXPECT_TRUE(frames[2].truth->px == r.truth.px);
}

void synthetic_seed_and_frames() {
    stream_options o;
    o.max_frames = 4;
    auto s = open_stream("synthetic:42", o);
    const auto frames = read_all(*s);
    ASSERT_EQ(frames.size(), 4u);
    EXPECT_EQ(frames[3].source, "synthetic:42#3");
    EXPECT_TRUE(frames[0].image.px == render_synthetic(42, 0, 640, 480).image.px);
    // More than the default length when asked.
    stream_options more = small_frames();
    more.max_frames = 31;
    auto longer = open_stream("synthetic:42", more);
    frame f;
    int n = 0;
    while (longer->next(f)) ++n;
    EXPECT_EQ(n, 31);
}

void synthetic_other_size() {
    stream_options o;
    o.width = 320;
    o.height = 240;
    o.max_frames = 1;
    auto s = open_stream("synthetic", o);
    frame f;
    ASSERT_TRUE(s->next(f));
    EXPECT_EQ(f.image.width, 320);
    EXPECT_EQ(f.image.height, 240);
    EXPECT_EQ(f.truth->px.size(), 320u * 240);
}

void synthetic_bad_seed_or_truth() {
    for (const char* bad :
         {"synthetic:", "synthetic:abc", "synthetic:-1", "synthetic:1x", "synthetic:1234567890"})
        expect_stream_error([&] { open_stream(bad, {}); }, {bad, "seed"});
    stream_options o;
    o.truth_dir = "/tmp";
    expect_stream_error([&] { open_stream("synthetic", o); }, {"--truth"});
}

TEST(Synthetic, DeterministicSeedsAndLengths) {
    PART(synthetic_deterministic);
    PART(synthetic_default_stream);
    PART(synthetic_seed_and_frames);
    PART(synthetic_other_size);
    PART(synthetic_bad_seed_or_truth);
}

TEST(Synthetic, TruthHasGroundAndObstaclesAndNoNavigableSky) {
    auto s = open_stream("synthetic", {});
    bool any_obstacle_below_horizon = false;
    for (frame f; s->next(f);) {
        const mask_image& t = *f.truth;
        std::size_t navigable = 0;
        for (uint8_t v : t.px) {
            ASSERT_TRUE(v == 0 || v == 255) << "truth values are 0/255";
            navigable += v == 255;
        }
        EXPECT_GT(navigable, t.px.size() / 5) << f.source << ": too little ground";
        EXPECT_LT(navigable, t.px.size()) << f.source << ": no obstacle or sky at all";
        // The horizon never rises above ~27% of the height: the top 100 rows are sky.
        for (int y = 0; y < 100; ++y)
            for (int x = 0; x < t.width; ++x)
                ASSERT_EQ(t.px[std::size_t(y) * t.width + x], 0)
                    << f.source << ": navigable sky at (" << x << ", " << y << ")";
        // Rocks: non-navigable pixels in the bottom rows, where there is no sky.
        for (int x = 0; x < t.width; ++x)
            any_obstacle_below_horizon |= t.px[std::size_t(t.height - 40) * t.width + x] == 0;
    }
    EXPECT_TRUE(any_obstacle_below_horizon) << "no rock near the rover in 30 frames";
}

// --- ROI validity ------------------------------------------------------------------------

void roi_parses() {
    temp_dir d;
    const std::string p = d / "roi.txt";
    write_text(p, "# sensor log\n1\n0\n\n  valid  \ninvalid # dust\r\n\t1\n");
    EXPECT_EQ(read_roi_validity(p), (std::vector<bool>{true, false, true, false, true}));
}

void roi_bad_token() {
    temp_dir d;
    const std::string p = d / "roi.txt";
    write_text(p, "1\n# ok\nyes\n");
    expect_stream_error([&] { read_roi_validity(p); }, {p + ":3", "'yes'"});
    write_text(p, "1\n0 1\n");
    expect_stream_error([&] { read_roi_validity(p); }, {p + ":2", "'0 1'"});
}

void roi_empty_or_missing() {
    temp_dir d;
    const std::string p = d / "roi.txt";
    write_text(p, "# nothing\n\n");
    expect_stream_error([&] { read_roi_validity(p); }, {p, "no frame"});
    expect_stream_error([&] { read_roi_validity(d / "none.txt"); }, {d / "none.txt"});
}

void roi_reaches_frames() {
    temp_dir d;
    const std::string p = d / "roi.txt";
    write_text(p, "valid\ninvalid\n");
    stream_options o;
    o.roi_valid_file = p;
    o.max_frames = 3;
    auto s = open_stream("synthetic", o);
    frame f;
    ASSERT_TRUE(s->next(f));
    EXPECT_TRUE(f.roi_valid);
    ASSERT_TRUE(s->next(f));
    EXPECT_FALSE(f.roi_valid);
    expect_stream_error([&] { s->next(f); }, {p, "frame 2"});
    // A bad file fails at open, before any frame.
    o.roi_valid_file = d / "none.txt";
    expect_stream_error([&] { open_stream("synthetic", o); }, {d / "none.txt"});
}

TEST(RoiValidity, FileParsingAndFrames) {
    PART(roi_parses);
    PART(roi_bad_token);
    PART(roi_empty_or_missing);
    PART(roi_reaches_frames);
}

// --- ground truth ------------------------------------------------------------------------

// input/{a,b}.png with truth/{a,b}.png beside it: left half navigable in a, right half in b.
void make_input_and_truth(const temp_dir& d) {
    fs::create_directory(d / "input");
    fs::create_directory(d / "truth");
    write_image(d / "input/a.png", solid(640, 480, 100, 90, 80));
    write_image(d / "input/b.png", solid(640, 480, 80, 90, 100));
    cv::Mat left(480, 640, CV_8UC1, cv::Scalar(0)), right(480, 640, CV_8UC1, cv::Scalar(0));
    left.colRange(0, 320).setTo(200); // >= 128 counts as navigable
    right.colRange(320, 640).setTo(255);
    write_image(d / "truth/a.png", left);
    write_image(d / "truth/b.bmp", right); // any image extension matches by stem
}

void truth_sibling_of_input() {
    temp_dir d;
    make_input_and_truth(d);
    for (const std::string& src : {d / "input", d / "input/"}) {
        auto s = open_stream(src, {});
        const auto frames = read_all(*s);
        ASSERT_EQ(frames.size(), 2u) << src;
        ASSERT_TRUE(frames[0].truth) << src;
        ASSERT_TRUE(frames[1].truth) << src;
        EXPECT_EQ(frames[0].truth->px[100 * 640 + 10], 255);
        EXPECT_EQ(frames[0].truth->px[100 * 640 + 630], 0);
        EXPECT_EQ(frames[1].truth->px[100 * 640 + 10], 0);
        EXPECT_EQ(frames[1].truth->px[100 * 640 + 630], 255);
    }
}

void truth_only_for_input_or_asked() {
    temp_dir d;
    make_input_and_truth(d);
    fs::rename(d / "input", d / "frames");
    auto plain = open_stream(d / "frames", {});
    EXPECT_FALSE(read_all(*plain)[0].truth);
    stream_options o;
    o.truth_dir = d / "truth";
    auto with = open_stream(d / "frames", o);
    EXPECT_TRUE(read_all(*with)[1].truth);
}

void truth_missing() {
    temp_dir d;
    make_input_and_truth(d);
    fs::remove(d / "truth/b.bmp");
    auto s = open_stream(d / "input", {});
    frame f;
    ASSERT_TRUE(s->next(f));
    expect_stream_error([&] { s->next(f); }, {d / "truth", "b.png"});
    stream_options o;
    o.truth_dir = d / "nowhere";
    expect_stream_error([&] { open_stream(d / "input", o); }, {d / "nowhere"});
}

void truth_wrong_size() {
    temp_dir d;
    make_input_and_truth(d);
    write_image(d / "truth/a.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)));
    auto s = open_stream(d / "input", {});
    frame f;
    expect_stream_error([&] { s->next(f); }, {d / "truth/a.png", "320x240"});
}

TEST(GroundTruth, DetectionAndErrors) {
    PART(truth_sibling_of_input);
    PART(truth_only_for_input_or_asked);
    PART(truth_missing);
    PART(truth_wrong_size);
}

} // namespace
