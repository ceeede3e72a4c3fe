// Writes the calibration harness's input (harness.cpp): frames of a stream (the synthetic one,
// or images such as ../shared/data's, resized to 640 x 480 as lnt-sim's --resize does), each
// cropped to the source pixels of the ROI (the spec's geometry: decimated rows 176..239,
// columns 96..223, so source rows 352..479 and columns 192..447), whose decimated image is
// then the ROI itself. The crop keeps the MicroBlaze run short (S1, S9 and S10 on a 256 x 128
// frame) while every kernel sees a real frame's colours. Prints each frame's name, a line each.
//
// Usage: make_input SOURCE FRAMES OUT   (SOURCE as lnt-sim's --input: synthetic:SEED, a folder)
#include "streams/streams.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

constexpr int full_width = 640, full_height = 480;
constexpr int crop_row = 2 * 176, crop_col = 2 * 96, crop_height = 2 * 64, crop_width = 2 * 128;

bool parse_int(const char* text, long lo, long hi, long& v) {
    char* end = nullptr;
    v = std::strtol(text, &end, 10);
    return *text && *end == '\0' && v >= lo && v <= hi;
}

} // namespace

int main(int argc, char** argv) {
    long frames = 0;
    if (argc != 4 || !parse_int(argv[2], 1, 1000, frames)) {
        std::fprintf(stderr, "usage: %s SOURCE FRAMES(1..1000) OUT\n", argv[0]);
        return 2;
    }
    std::vector<lnt::streams::frame> taken;
    try {
        lnt::streams::stream_options opts;
        opts.width = full_width;
        opts.height = full_height;
        opts.resize = true;
        opts.max_frames = int(frames);
        const auto stream = lnt::streams::open_stream(argv[1], opts);
        for (lnt::streams::frame f; stream->next(f);) taken.push_back(std::move(f));
    } catch (const lnt::streams::stream_error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    if (taken.size() != std::size_t(frames)) {
        std::fprintf(stderr, "%s: %zu frames, not %ld\n", argv[1], taken.size(), frames);
        return 1;
    }
    const std::string out_path = argv[3], partial = out_path + ".partial";
    std::ofstream out(partial, std::ios::binary);
    char magic[24] = {};
    std::strcpy(magic, "lnt-calibration-input 1");
    const uint32_t dims[4] = {uint32_t(frames), crop_width, crop_height, 0};
    out.write(magic, sizeof magic);
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    for (const lnt::streams::frame& f : taken)
        for (int y = crop_row; y < crop_row + crop_height; ++y)
            out.write(reinterpret_cast<const char*>(f.image.row(y) + crop_col * 3), crop_width * 3);
    out.close();
    if (!out || std::rename(partial.c_str(), out_path.c_str()) != 0) {
        std::remove(partial.c_str());
        std::fprintf(stderr, "%s: cannot write\n", out_path.c_str());
        return 1;
    }
    for (const lnt::streams::frame& f : taken) std::printf("%s\n", f.source.c_str());
    return 0;
}
