#include "models/memory/storage.hpp"

#include <algorithm>
#include <cstring>

namespace lnt::models {

std::vector<unsigned char>& storage::touch(uint64_t index) {
    auto& p = pages_[index];
    if (p.empty()) p.assign(std::min(page_bytes, size_ - index * page_bytes), 0);
    return p;
}

void storage::read(uint64_t offset, void* data, uint64_t len) const {
    auto* out = static_cast<unsigned char*>(data);
    while (len > 0) {
        const uint64_t index = offset / page_bytes, in_page = offset % page_bytes;
        const uint64_t n = std::min(len, page_bytes - in_page);
        const auto it = pages_.find(index);
        if (it == pages_.end())
            std::memset(out, 0, n);
        else
            std::memcpy(out, it->second.data() + in_page, n);
        out += n;
        offset += n;
        len -= n;
    }
}

void storage::write(uint64_t offset, const void* data, uint64_t len) {
    const auto* in = static_cast<const unsigned char*>(data);
    while (len > 0) {
        const uint64_t index = offset / page_bytes, in_page = offset % page_bytes;
        const uint64_t n = std::min(len, page_bytes - in_page);
        std::memcpy(touch(index).data() + in_page, in, n);
        in += n;
        offset += n;
        len -= n;
    }
}

storage::page_view storage::page(uint64_t offset) {
    const uint64_t index = offset / page_bytes;
    auto& p = touch(index);
    return {index * page_bytes, p.size(), p.data()};
}

} // namespace lnt::models
