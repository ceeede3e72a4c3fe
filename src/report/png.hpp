// PNG files of 8-bit grey or RGB pixels, written without OpenCV's codecs: a run writes a mask
// (and an overlay) a frame, and loading OpenCV's imgcodecs for that loads about 220 shared
// libraries (0.3 CPU-s a process, more under a sanitizer). Decoding stays with OpenCV.
#pragma once

#include <cstdint>
#include <string>

namespace lnt::report {

// The PNG file of a `width` x `height` image of `channels` (1: grey, 3: RGB) interleaved bytes,
// rows top to bottom. Throws std::invalid_argument for a size PNG cannot hold.
std::string encode_png(int width, int height, int channels, const uint8_t* pixels);

} // namespace lnt::report
