// Harness: a ground-truth mask (`--truth DIR`'s files) through streams::load_truth_file, at a
// 64x48 frame size, exact and with --resize. Documented failures: streams::stream_error naming
// the file. A mask it returns has the frame's size and only 0 and 255.
#include "fuzz_support.hpp"
#include "streams/streams.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>

using namespace lnt;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // As lnt-sim's main: OpenCV's own messages silenced (our errors say it). One thread: the
    // machine is shared.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::setNumThreads(1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_input(data, size, "mask.png");
    for (const bool resize : {false, true}) {
        mask_image m;
        if (!fuzz::expect_only<streams::stream_error>(
                [&] { m = streams::load_truth_file(path, 64, 48, resize); }, path))
            continue;
        fuzz::check(m.width == 64 && m.height == 48 && m.px.size() == 64u * 48u,
                    "a mask of another size than the frame's");
        fuzz::check(
            std::all_of(m.px.begin(), m.px.end(), [](uint8_t v) { return v == 0 || v == 255; }),
            "a mask with values other than 0 and 255");
    }
    return 0;
}
