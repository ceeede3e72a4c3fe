// Harness: a `--roi-valid FILE`, parsed and then applied by a stream as `run` applies it: frame
// i gets verdict i, and the frame after the last verdict is an error naming the file.
// Documented failures: streams::stream_error naming the file.
#include "fuzz_support.hpp"
#include "streams/streams.hpp"

#include <algorithm>

using namespace lnt;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_input(data, size, "roi-valid.txt");
    std::vector<bool> verdicts;
    if (!fuzz::expect_only<streams::stream_error>(
            [&] { verdicts = streams::read_roi_validity(path); }, path))
        return 0;
    fuzz::check(!verdicts.empty(), "an ROI-validity file with no verdict was accepted");
    // A small synthetic stream, one frame more than the file has verdicts (at most 4 frames).
    streams::stream_options opts;
    opts.width = 32;
    opts.height = 24;
    opts.roi_valid_file = path;
    const std::size_t frames = std::min<std::size_t>(verdicts.size(), 3);
    opts.max_frames = int(frames) + (frames == verdicts.size() ? 1 : 0);
    std::unique_ptr<streams::frame_stream> s;
    fuzz::check(fuzz::expect_only<streams::stream_error>(
                    [&] { s = streams::open_stream("synthetic:1", opts); }),
                "the stream refused an ROI-validity file read_roi_validity accepted");
    streams::frame f;
    for (std::size_t i = 0; i < frames; ++i) {
        fuzz::check(s->next(f), "the stream ended before --frames");
        fuzz::check(f.roi_valid == verdicts[i],
                    "frame " + std::to_string(i) + " did not get its line's verdict");
    }
    if (frames == verdicts.size())
        fuzz::check(!fuzz::expect_only<streams::stream_error>([&] { s->next(f); }, path),
                    "a frame past the file's last verdict was not an error");
    return 0;
}
