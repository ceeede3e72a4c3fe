// liblnt_codecs.so: OpenCV's imgcodecs and videoio behind the table of api.hpp, so that only
// the processes that decode a file load them (see streams/codecs.hpp).
#include "codecs/api.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace {

bool read_image(const char* path, cv::Mat* out) {
    try {
        *out = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        out->release();
    }
    return !out->empty();
}

void* video_open(const char* path) {
    auto* capture = new cv::VideoCapture;
    try {
        if (capture->open(path) && capture->isOpened()) return capture;
    } catch (const cv::Exception&) {
    }
    delete capture;
    return nullptr;
}

void video_close(void* video) {
    delete static_cast<cv::VideoCapture*>(video);
}

double video_frame_count(void* video) {
    return static_cast<cv::VideoCapture*>(video)->get(cv::CAP_PROP_FRAME_COUNT);
}

bool video_read(void* video, cv::Mat* frame) {
    try {
        return static_cast<cv::VideoCapture*>(video)->read(*frame) && !frame->empty();
    } catch (const cv::Exception&) {
        return false;
    }
}

const lnt::codecs::plugin_api api = {read_image, video_open, video_close, video_frame_count,
                                     video_read};

} // namespace

extern "C" const lnt::codecs::plugin_api* lnt_codecs_plugin_api() {
    return &api;
}
