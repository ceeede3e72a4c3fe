// A variant's system address map as a table: each region has a name, an AXI base address, a
// size and the crossbar slave port it decodes to. The platform wires the crossbar from it, the
// firmware looks addresses up in it by name (it is the firmware header), and the testbench
// reads results through it. Slave ports are numbered in the order regions are added, so no
// code computes a slave index.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace lnt::variants {

struct region {
    std::string name; // hierarchical, e.g. "ddr", "cdma", "pu1.m", "mb_pu0_pu1.s0"
    uint64_t base = 0;
    uint64_t size = 0;
    unsigned slave = 0; // crossbar slave port
    uint64_t end() const { return base + size; }
};

class address_map {
  public:
    // Adds a region on the next slave port. Names are unique and regions never overlap.
    const region& add(const std::string& name, uint64_t base, uint64_t size) {
        if (size == 0) throw std::logic_error("address map: region " + name + " is empty");
        for (const region& r : regions_) {
            if (r.name == name) throw std::logic_error("address map: " + name + " twice");
            if (base < r.end() && r.base < base + size)
                throw std::logic_error("address map: " + name + " overlaps " + r.name);
        }
        regions_.push_back({name, base, size, unsigned(regions_.size())});
        return regions_.back();
    }
    const region& at(const std::string& name) const {
        for (const region& r : regions_)
            if (r.name == name) return r;
        throw std::logic_error("address map: no region " + name);
    }
    bool has(const std::string& name) const {
        for (const region& r : regions_)
            if (r.name == name) return true;
        return false;
    }
    uint64_t base(const std::string& name) const { return at(name).base; }
    // The region holding `address`, or nullptr.
    const region* find(uint64_t address) const {
        for (const region& r : regions_)
            if (address >= r.base && address < r.end()) return &r;
        return nullptr;
    }
    const std::vector<region>& regions() const { return regions_; }
    unsigned slaves() const { return unsigned(regions_.size()); }

  private:
    std::vector<region> regions_;
};

} // namespace lnt::variants
