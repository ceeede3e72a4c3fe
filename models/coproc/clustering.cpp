#include "models/coproc/clustering.hpp"

#include "models/dsp48e1/four12.hpp"

#include <string>

namespace lnt::models::coproc {

uint32_t clustering_coprocessor::open_call(const fsl_word& w, bool idle, uint8_t op,
                                           const char* what) {
    if (!idle || opcode_of(w.data) != op)
        reject(w, std::string("(expected ") + what + " when idle)");
    const uint32_t depth = count_of(w.data);
    if (depth < 1 || depth > max_depth)
        throw protocol_error(std::string(name()) + ": " + what + " depth " + std::to_string(depth) +
                             " is not in 1.." + std::to_string(max_depth));
    begin_call(what);
    loaded_ = 0;
    return depth;
}

void clustering_coprocessor::take_config(uint32_t data) {
    const unsigned k = data & 0x1f, bits = (data >> 8) & 0xf;
    if (k < min_k || k > max_k || bits < 1 || bits > 8 || (data & ~0xf1fu))
        throw protocol_error(std::string(name()) + ": config word K = " + std::to_string(k) +
                             ", bits = " + std::to_string(bits) + " (K 2..16, bits 1..8)");
    k_ = k;
    bits_ = bits;
}

bool clustering_coprocessor::take_centroid(uint32_t data) {
    centroid_[loaded_] =
        dsp48e1::four12_lanes(data & 0xff, (data >> 8) & 0xff, (data >> 16) & 0xff);
    return ++loaded_ == k_;
}

uint64_t clustering_coprocessor::key_lanes(uint32_t key) const {
    const uint32_t m = (1u << bits_) - 1;
    return dsp48e1::four12_lanes(key & m, (key >> bits_) & m, key >> (2 * bits_));
}

} // namespace lnt::models::coproc
