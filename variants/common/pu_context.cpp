#include "variants/common/pu_context.hpp"

namespace lnt::variants {

local_region::local_region(models::lmb_bram& mem, uint64_t offset, uint64_t bytes)
    : local_region(mem, mem.timing(), offset, bytes) {}

local_region::local_region(models::dual_port_bram& mem, uint64_t offset, uint64_t bytes)
    : local_region(mem, mem.timing(0), offset, bytes) {}

local_region::local_region(models::memory& mem, const models::bram_port_timing& port,
                           uint64_t offset, uint64_t bytes)
    : bytes_(mem.direct_pointer(offset, bytes)), size_(bytes),
      name_(std::string(mem.name()) + "+0x" + [offset] {
          char b[20];
          std::snprintf(b, sizeof b, "%llx", static_cast<unsigned long long>(offset));
          return std::string(b);
      }()) {
    for (unsigned width : {1u, 2u, 4u}) extra_[width] = port.cycles(width) - 1;
}

void local_region::out_of_range(uint64_t index, uint64_t width) const {
    throw std::out_of_range("firmware access of " + std::to_string(width) + " bytes at offset " +
                            std::to_string(index) + " outside " + name_ + " (" +
                            std::to_string(size_) + " bytes)");
}

} // namespace lnt::variants
