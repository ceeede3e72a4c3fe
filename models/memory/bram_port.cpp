#include "models/memory/bram_port.hpp"

#include "models/memory/storage.hpp"

#include <stdexcept>

namespace lnt::models {

bram_port::bram_port(memory& mem, std::string name, unsigned width_bytes, unsigned latency_cycles)
    : mem_(&mem), name_(std::move(name)), width_(width_bytes), latency_(latency_cycles),
      size_(mem.size()) {
    if (width_ != 1 && width_ != 2 && width_ != 4 && width_ != 8)
        throw config::error(std::string(mem.name()) + " port " + name_ + ": " +
                            std::to_string(width_) + " bytes wide; a BRAM port is 1, 2, 4 or 8");
    if (size_ > storage::page_bytes)
        throw config::error(std::string(mem.name()) + ": " + std::to_string(size_) +
                            " bytes; a BRAM port's memory is at most " +
                            std::to_string(storage::page_bytes));
    base_ = mem.direct_pointer(0, size_);
}

void bram_port::outside(uint64_t offset, uint64_t len) const {
    throw std::out_of_range(std::string(mem_->name()) + " port " + name_ + ": [" +
                            std::to_string(offset) + ", " + std::to_string(offset + len) +
                            ") is outside its " + std::to_string(size_) + " bytes");
}

} // namespace lnt::models
