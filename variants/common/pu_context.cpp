#include "variants/common/pu_context.hpp"

namespace lnt::variants {

local_region::local_region(models::memory& mem, uint64_t offset, uint64_t bytes)
    : bytes_(mem.direct_pointer(offset, bytes)), size_(bytes),
      name_(std::string(mem.name()) + "+0x" + [offset] {
          char b[20];
          std::snprintf(b, sizeof b, "%llx", static_cast<unsigned long long>(offset));
          return std::string(b);
      }()) {}

void local_region::out_of_range(uint64_t index, uint64_t width) const {
    throw std::out_of_range("firmware access of " + std::to_string(width) + " bytes at offset " +
                            std::to_string(index) + " outside " + name_ + " (" +
                            std::to_string(size_) + " bytes)");
}

} // namespace lnt::variants
