// Harness: an image as `--input FILE` reads it: streams::open_stream on the file, then its one
// frame through the stream's checks (decodes, 8-bit, colour, size), at a 64x48 frame size,
// exact and with --resize. Documented failures: streams::stream_error naming the file. A frame
// it returns is 64x48 RGB, and the stream then ends.
#include "fuzz_support.hpp"
#include "streams/streams.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

using namespace lnt;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // As lnt-sim's main: OpenCV's own messages silenced (our errors say it). One thread: the
    // machine is shared.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::setNumThreads(1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_input(data, size, "frame.png");
    for (const bool resize : {false, true}) {
        streams::stream_options opts;
        opts.width = 64;
        opts.height = 48;
        opts.resize = resize;
        std::unique_ptr<streams::frame_stream> s;
        streams::frame f;
        bool got = false;
        if (!fuzz::expect_only<streams::stream_error>(
                [&] {
                    s = streams::open_stream(path, opts);
                    got = s->next(f);
                },
                path))
            continue;
        fuzz::check(got, "an image stream without its frame");
        fuzz::check(f.image.width == 64 && f.image.height == 48 &&
                        f.image.px.size() == 64u * 48u * 3u,
                    "a frame of another size than asked");
        fuzz::check(!s->next(f), "a one-image stream with a second frame");
    }
    return 0;
}
