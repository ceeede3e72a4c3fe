// OpenCV's image and video codecs, loaded when first used.
//
// Debian's libopencv_imgcodecs pulls in GDAL and libopencv_videoio FFmpeg and GStreamer: about
// 240 shared libraries, whose loading and relocation cost every process 0.25-0.3 s of CPU at
// start, before main. Most lnt-sim processes never decode a file (a synthetic stream, a sweep
// point, most test cases), so the two libraries live in a plugin (liblnt_codecs.so, built from
// src/codecs/plugin.cpp) that these functions dlopen on their first call. Decoding is OpenCV's
// own either way: these are cv::imread and cv::VideoCapture, nothing added.
//
// The plugin is looked for next to the running executable (where lnt-sim's build puts it), then
// at its path in the build tree. When it cannot be loaded, the calls throw codecs::error naming
// both places and the loader's reasons.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <stdexcept>
#include <string>

namespace lnt::codecs {

class error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// cv::imread(path, cv::IMREAD_UNCHANGED); empty when the file cannot be decoded (a
// cv::Exception from the decoder included).
cv::Mat read_image(const std::string& path);

// cv::VideoCapture on a file.
class video {
  public:
    // Check opened(): a file that is not a video gives a closed one, as cv::VideoCapture does.
    explicit video(const std::string& path);
    ~video();
    video(const video&) = delete;
    video& operator=(const video&) = delete;

    bool opened() const { return handle_ != nullptr; }
    // The container's frame count (CAP_PROP_FRAME_COUNT), 0 or less when it does not say.
    double frame_count() const;
    // The next frame; false at the end or on a frame that cannot be decoded.
    bool read(cv::Mat& frame);

  private:
    void* handle_ = nullptr;
};

} // namespace lnt::codecs
