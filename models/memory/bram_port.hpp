// A BRAM port as a custom datapath drives it (V3's processing elements): `width_bytes` wide,
// one access a cycle, read data `latency_cycles` after its access (the BRAM's output register).
// The datapath moves the memory's own bytes, so what the CDMA wrote through the other port and
// any fault planted in the memory is what it computes on; the port's time is its reservation:
// an access asked for at cycle c issues at the first cycle >= c the port is free, and the
// difference is a port conflict. A true dual-port BRAM's two ports are independent, so the
// CDMA filling port B never delays port A (UG363: each port has its own address, data and
// clock).
#pragma once

#include "models/memory/memory.hpp"

#include <cstdint>
#include <cstring>
#include <string>

namespace lnt::models {

class bram_port {
  public:
    // Port `name` of `mem` (a memory of at most one 64 KB storage page: every BRAM is).
    // Throws config::error naming the memory when it is larger or `width_bytes` is not 1, 2,
    // 4 or 8.
    bram_port(memory& mem, std::string name, unsigned width_bytes, unsigned latency_cycles);

    // One access asked for at `at`: the cycle it issues.
    uint64_t access(uint64_t at) {
        const uint64_t issue = at > free_ ? at : free_;
        delayed_ += issue - at;
        free_ = issue + 1;
        ++accesses_;
        return issue;
    }
    // Accesses (aligned words of the port's width) covering [offset, offset + len).
    uint64_t words(uint64_t offset, uint64_t len) const {
        return len == 0 ? 0 : (offset + len - 1) / width_ - offset / width_ + 1;
    }
    // `n` accesses asked for from `at`, one a cycle: the cycle the last issues (`at` - 1 when
    // n = 0). The caller moves the data through `bytes`.
    uint64_t burst(uint64_t at, uint64_t n) {
        if (n == 0) return at - 1;
        const uint64_t first = access(at);
        free_ = first + n;
        accesses_ += n - 1;
        return first + n - 1;
    }
    // Reads [offset, offset + len) into `out` in its words' accesses from `at`: the cycle the
    // last word's data is available.
    uint64_t read(uint64_t offset, void* out, uint64_t len, uint64_t at) {
        std::memcpy(out, bytes(offset, len), len);
        return burst(at, words(offset, len)) + latency_;
    }
    template <class T>
    T read(uint64_t offset, uint64_t at, uint64_t& ready) {
        T v;
        ready = read(offset, &v, sizeof v, at);
        return v;
    }
    // Writes [offset, offset + len) from `in`: the cycle the last word is written.
    uint64_t write(uint64_t offset, const void* in, uint64_t len, uint64_t at) {
        std::memcpy(bytes(offset, len), in, len);
        return burst(at, words(offset, len));
    }
    template <class T>
    uint64_t write(uint64_t offset, const T& v, uint64_t at) {
        return write(offset, &v, sizeof v, at);
    }
    // The memory's bytes [offset, offset + len); throws std::out_of_range naming the memory
    // and the port when outside it.
    unsigned char* bytes(uint64_t offset, uint64_t len) {
        if (offset > size_ || len > size_ - offset) outside(offset, len);
        return base_ + offset;
    }

    const std::string& name() const { return name_; }
    memory& mem() const { return *mem_; }
    unsigned width_bytes() const { return width_; }
    unsigned latency() const { return latency_; }
    // First cycle the port is free.
    uint64_t free_cycle() const { return free_; }
    uint64_t accesses() const { return accesses_; }
    // Cycles accesses waited for the port, summed over accesses (port conflicts).
    uint64_t delayed_cycles() const { return delayed_; }

  private:
    [[noreturn]] void outside(uint64_t offset, uint64_t len) const;

    memory* mem_;
    std::string name_;
    unsigned width_, latency_;
    unsigned char* base_;
    uint64_t size_;
    uint64_t free_ = 0;
    uint64_t accesses_ = 0;
    uint64_t delayed_ = 0;
};

} // namespace lnt::models
