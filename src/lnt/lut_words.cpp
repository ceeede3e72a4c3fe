#include "lnt/lut_words.hpp"

#include <stdexcept>

namespace lnt {

namespace {
void put64(std::vector<uint32_t>& w, int64_t v) {
    w.push_back(uint32_t(uint64_t(v)));
    w.push_back(uint32_t(uint64_t(v) >> 32));
}
int64_t get64(const uint32_t* w) {
    return int64_t(uint64_t(w[0]) | uint64_t(w[1]) << 32);
}
} // namespace

std::vector<uint32_t> serialize_lut(const std::vector<learned_model>& lut) {
    std::vector<uint32_t> w;
    for (const learned_model& l : lut) {
        w.push_back(l.used ? 1 : 0);
        for (int c = 0; c < 3; ++c) w.push_back(uint32_t(l.mu[c]));
        put64(w, l.w);
        for (int64_t a : l.acms.e) put64(w, a);
        const u128 d = static_cast<u128>(l.dcms);
        for (int i = 0; i < 4; ++i) w.push_back(uint32_t(d >> (32 * i)));
        for (int64_t c : l.cms.e) put64(w, c);
    }
    return w;
}

std::vector<learned_model> deserialize_lut(const std::vector<uint32_t>& words, int slots) {
    if (words.size() != std::size_t(slots) * lut_slot_words)
        throw std::invalid_argument("deserialize_lut: wrong word count");
    std::vector<learned_model> lut(static_cast<std::size_t>(slots));
    for (int s = 0; s < slots; ++s) {
        const uint32_t* w = &words[std::size_t(s) * lut_slot_words];
        learned_model& l = lut[std::size_t(s)];
        l.used = w[0] != 0;
        for (int c = 0; c < 3; ++c) l.mu[c] = int32_t(w[1 + c]);
        l.w = get64(w + 4);
        for (int i = 0; i < 6; ++i) l.acms.e[i] = get64(w + 6 + 2 * i);
        u128 d = 0;
        for (int i = 3; i >= 0; --i) d = (d << 32) | w[18 + i];
        l.dcms = static_cast<i128>(d);
        for (int i = 0; i < 6; ++i) l.cms.e[i] = get64(w + 22 + 2 * i);
    }
    return lut;
}

} // namespace lnt
