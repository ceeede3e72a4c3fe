#include "report/png.hpp"

#include <zlib.h>

#include <limits>
#include <stdexcept>
#include <vector>

namespace lnt::report {

namespace {

void put_u32(std::string& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(char((v >> shift) & 0xff));
}

// A chunk: length, type, data, and the CRC-32 of type and data (PNG spec, section 5.3).
void put_chunk(std::string& out, const char type[4], const std::string& data) {
    put_u32(out, uint32_t(data.size()));
    const std::size_t type_at = out.size();
    out.append(type, 4);
    out += data;
    const auto* crc_from = reinterpret_cast<const Bytef*>(out.data() + type_at);
    put_u32(out, uint32_t(crc32(crc32(0, nullptr, 0), crc_from, uInt(4 + data.size()))));
}

} // namespace

std::string encode_png(int width, int height, int channels, const uint8_t* pixels) {
    if (channels != 1 && channels != 3)
        throw std::invalid_argument("PNG: " + std::to_string(channels) +
                                    " channels (1 or 3 are written)");
    if (width <= 0 || height <= 0)
        throw std::invalid_argument("PNG: empty image (" + std::to_string(width) + " x " +
                                    std::to_string(height) + ")");
    const std::size_t row_bytes = std::size_t(width) * std::size_t(channels);
    const std::size_t raw_bytes = (row_bytes + 1) * std::size_t(height);
    if (raw_bytes > std::numeric_limits<uLong>::max() / 2)
        throw std::invalid_argument("PNG: image too large");

    // Each row is its filter type (0, none) and its bytes; the whole is one zlib stream.
    std::vector<Bytef> raw(raw_bytes);
    for (int y = 0; y < height; ++y) {
        Bytef* row = &raw[std::size_t(y) * (row_bytes + 1)];
        row[0] = 0;
        std::copy(pixels + std::size_t(y) * row_bytes, pixels + std::size_t(y + 1) * row_bytes,
                  row + 1);
    }
    uLongf packed_bytes = compressBound(uLong(raw_bytes));
    std::string packed(packed_bytes, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_bytes, raw.data(),
                  uLong(raw_bytes), Z_DEFAULT_COMPRESSION) != Z_OK)
        throw std::runtime_error("PNG: zlib could not compress the image");
    packed.resize(packed_bytes);

    std::string header;
    put_u32(header, uint32_t(width));
    put_u32(header, uint32_t(height));
    header.push_back(8);                     // bits a sample
    header.push_back(channels == 1 ? 0 : 2); // colour type: grey or RGB
    header.append(3, '\0');                  // deflate, adaptive filtering, no interlace
    std::string out("\x89PNG\r\n\x1a\n", 8);
    put_chunk(out, "IHDR", header);
    put_chunk(out, "IDAT", packed);
    put_chunk(out, "IEND", "");
    return out;
}

} // namespace lnt::report
