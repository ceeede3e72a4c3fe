#include "streams/codecs.hpp"

#include "codecs/api.hpp"

#include <dlfcn.h>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <vector>

namespace lnt::codecs {
namespace {

namespace fs = std::filesystem;

// Where the plugin may be: next to the running executable, then where the build put it.
std::vector<std::string> plugin_candidates() {
    std::vector<std::string> places;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) places.push_back((self.parent_path() / LNT_CODECS_FILE_NAME).string());
    if (places.empty() || places.front() != LNT_CODECS_BUILD_PATH)
        places.push_back(LNT_CODECS_BUILD_PATH);
    return places;
}

const plugin_api& load() {
    static const plugin_api* api = nullptr;
    static std::string failure;
    static std::once_flag once;
    std::call_once(once, [] {
        std::string reasons;
        for (const std::string& place : plugin_candidates()) {
            void* handle = ::dlopen(place.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                const char* why = ::dlerror();
                reasons += (reasons.empty() ? "" : "; ") + std::string(why ? why : place);
                continue;
            }
            using entry_fn = const plugin_api* (*)();
            if (auto entry = reinterpret_cast<entry_fn>(::dlsym(handle, LNT_CODECS_ENTRY))) {
                api = entry();
                return; // loaded for the process's lifetime: never dlclose'd
            }
            reasons += (reasons.empty() ? "" : "; ") + place + ": no " + LNT_CODECS_ENTRY;
            ::dlclose(handle);
        }
        failure = "cannot load the image and video codecs (" + reasons + ")";
    });
    if (!api) throw error(failure);
    return *api;
}

} // namespace

cv::Mat read_image(const std::string& path) {
    cv::Mat image;
    load().read_image(path.c_str(), &image);
    return image;
}

video::video(const std::string& path) : handle_(load().video_open(path.c_str())) {}

video::~video() {
    if (handle_) load().video_close(handle_);
}

double video::frame_count() const {
    return handle_ ? load().video_frame_count(handle_) : -1;
}

bool video::read(cv::Mat& frame) {
    return handle_ && load().video_read(handle_, &frame);
}

} // namespace lnt::codecs
