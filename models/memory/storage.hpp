// Byte storage of a modelled memory, allocated in pages on first touch so a 512 MB DDR costs
// only what the simulation writes. Untouched bytes read as zero.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace lnt::models {

class storage {
  public:
    static constexpr uint64_t page_bytes = 64 * 1024;

    explicit storage(uint64_t size) : size_(size) {}
    uint64_t size() const { return size_; }
    // Callers check bounds; these copy across pages.
    void read(uint64_t offset, void* data, uint64_t len) const;
    void write(uint64_t offset, const void* data, uint64_t len);
    // The page holding `offset` (allocated if needed): its first offset, length and bytes.
    struct page_view {
        uint64_t start;
        uint64_t length;
        unsigned char* bytes;
    };
    page_view page(uint64_t offset);
    uint64_t pages_allocated() const { return pages_.size(); }

  private:
    std::vector<unsigned char>& touch(uint64_t index);
    uint64_t size_;
    std::map<uint64_t, std::vector<unsigned char>> pages_;
};

} // namespace lnt::models
