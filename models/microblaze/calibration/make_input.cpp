// Writes the calibration harness's input (harness.cpp): frames of the synthetic stream, each
// cropped to the source pixels of the ROI (the spec's geometry: decimated rows 176..239,
// columns 96..223, so source rows 352..479 and columns 192..447), whose decimated image is
// then the ROI itself. The crop keeps the MicroBlaze run short (S1, S9 and S10 on a 256 x 128
// frame) while every kernel sees a real frame's colours.
//
// Usage: make_input SEED FRAMES OUT
#include "streams/streams.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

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
    long seed = 0, frames = 0;
    if (argc != 4 || !parse_int(argv[1], 0, UINT32_MAX, seed) ||
        !parse_int(argv[2], 1, 1000, frames)) {
        std::fprintf(stderr, "usage: %s SEED(0..2^32-1) FRAMES(1..1000) OUT\n", argv[0]);
        return 2;
    }
    const std::string out_path = argv[3], partial = out_path + ".partial";
    std::ofstream out(partial, std::ios::binary);
    char magic[24] = {};
    std::strcpy(magic, "lnt-calibration-input 1");
    const uint32_t dims[4] = {uint32_t(frames), crop_width, crop_height, 0};
    out.write(magic, sizeof magic);
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    for (int f = 0; f < frames; ++f) {
        const lnt::streams::synthetic_frame frame =
            lnt::streams::render_synthetic(uint32_t(seed), f, full_width, full_height);
        for (int y = crop_row; y < crop_row + crop_height; ++y)
            out.write(reinterpret_cast<const char*>(frame.image.row(y) + crop_col * 3),
                      crop_width * 3);
    }
    out.close();
    if (!out || std::rename(partial.c_str(), out_path.c_str()) != 0) {
        std::remove(partial.c_str());
        std::fprintf(stderr, "%s: cannot write\n", out_path.c_str());
        return 1;
    }
    return 0;
}
