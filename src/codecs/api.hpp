// The table liblnt_codecs.so (plugin.cpp) hands to its loader (streams/codecs.cpp). Both are
// built together from this header, so its layout needs no versioning beyond the symbol's name.
// No exception crosses it: the plugin catches OpenCV's.
#pragma once

#include <opencv2/core.hpp>

namespace lnt::codecs {

struct plugin_api {
    bool (*read_image)(const char* path, cv::Mat* out);
    void* (*video_open)(const char* path); // nullptr when it cannot be opened
    void (*video_close)(void* video);
    double (*video_frame_count)(void* video);
    bool (*video_read)(void* video, cv::Mat* frame);
};

} // namespace lnt::codecs

// The plugin's one exported symbol.
#define LNT_CODECS_ENTRY "lnt_codecs_plugin_api"
extern "C" const lnt::codecs::plugin_api* lnt_codecs_plugin_api();
