// Running the LNT kernels (src/lnt/kernels.hpp) as MicroBlaze firmware.
//
// `pu_ctx` is the kernels' execution context on a PU: each named kernel loop costs its mix in
// the PU's loop table (models/microblaze/loop_costs.cpp), scaled by the PU's calibration of the
// loop's stage; the firmware's own loops cost their table entries (firmware_loop) or the mixes
// it gives, unscaled. `local_view` is a kernel view over an array in a BRAM on the PU's data
// LMB (its own local memory, or port A of a dual-port PS buffer): every element access is one load
// or store instruction. Because those memories are private to the PU (no other master contends on
// that port), each access costs exactly its instruction's cycles, so the accesses are counted
// during a kernel and charged when it returns (flush), which is the same local time as charging one
// by one, at a fraction of the simulation cost. An access costs its instruction plus whatever
// the memory's port adds beyond the one cycle the pipeline's memory stage hides (a slower
// BRAM, or an access wider than the port: `latency_cycles`, `word_bytes`). The data are the
// memory's own bytes (a DMI pointer), so what the kernels compute really flows through the modelled
// memories.
#pragma once

#include "lnt/exec.hpp"
#include "models/memory/bram.hpp"
#include "models/memory/memory.hpp"
#include "models/microblaze/microblaze.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lnt::variants {

struct access_counter {
    uint64_t loads = 0;
    uint64_t stores = 0;
    uint64_t port_cycles = 0; // memory cycles beyond the pipeline's one
};

// A region of a memory as seen from a PU's LMB: the memory's bytes, bounds-checked.
class local_region {
  public:
    // A PU's own local memory, or port A of a dual-port buffer on its LMB.
    local_region(models::lmb_bram& mem, uint64_t offset, uint64_t bytes);
    local_region(models::dual_port_bram& mem, uint64_t offset, uint64_t bytes);
    unsigned char* bytes() const { return bytes_; }
    // Extra cycles an access of `width` bytes (1, 2 or 4) costs on this memory's port.
    uint64_t port_cycles(std::size_t width) const { return extra_[width]; }
    uint64_t size() const { return size_; }
    const std::string& name() const { return name_; }
    [[noreturn]] void out_of_range(uint64_t index, uint64_t width) const;

  private:
    local_region(models::memory& mem, const models::bram_port_timing& port, uint64_t offset,
                 uint64_t bytes);
    unsigned char* bytes_;
    uint64_t size_;
    std::string name_;
    uint64_t extra_[5] = {0, 0, 0, 0, 0};
};

template <class T>
struct local_view {
    unsigned char* base; // the region's bytes from the view's offset
    uint64_t limit;      // bytes from `base` to the region's end
    uint64_t extra;      // port cycles an access of T costs beyond the pipeline's one
    access_counter* counter;
    const local_region* region; // for the out-of-range error
    uint64_t offset;

    T* at(std::size_t i) const {
        const uint64_t pos = uint64_t(i) * sizeof(T);
        if (pos + sizeof(T) > limit) region->out_of_range(offset + pos, sizeof(T));
        return reinterpret_cast<T*>(base + pos);
    }
    T load(std::size_t i) const {
        ++counter->loads;
        counter->port_cycles += extra;
        return *at(i);
    }
    void store(std::size_t i, T v) const {
        ++counter->stores;
        counter->port_cycles += extra;
        *at(i) = v;
    }
};

// `n` elements from `from` (from element `i` on) to `to` (from element `j` on): the loop of
// one load and one store an element it stands for, with the same counts and data, range-checked
// once. When either range does not fit, the loop itself runs, so the error names the first
// element out of range, after the ones before it were copied, as the loop's would.
template <class T>
void copy_elements(const local_view<T>& to, std::size_t j, const local_view<T>& from, std::size_t i,
                   std::size_t n) {
    const uint64_t bytes = uint64_t(n) * sizeof(T);
    const auto loop = [&] {
        for (std::size_t k = 0; k < n; ++k) to.store(j + k, from.load(i + k));
    };
    if (uint64_t(i) * sizeof(T) + bytes > from.limit || uint64_t(j) * sizeof(T) + bytes > to.limit)
        return loop();
    unsigned char* dst = to.base + uint64_t(j) * sizeof(T);
    const unsigned char* src = from.base + uint64_t(i) * sizeof(T);
    // A destination overlapping the source from above is copied forward, as the loop does.
    if (dst > src && dst < src + bytes) return loop();
    std::memmove(dst, src, bytes);
    from.counter->loads += n;
    from.counter->port_cycles += n * from.extra;
    to.counter->stores += n;
    to.counter->port_cycles += n * to.extra;
}

// The same memory as a view of another element type (e.g. the ROI's bytes read a word at a
// time): the access cost is the new width's.
template <class U, class T>
local_view<U> reinterpret(const local_view<T>& v) {
    return {v.base, v.limit, v.region->port_cycles(sizeof(U)), v.counter, v.region, v.offset};
}

// The firmware's own loops: named in the loop table, or mixes in MicroBlaze instruction classes.
using models::firmware_loop;
using models::op;
using models::op_mix;

class pu_ctx {
  public:
    explicit pu_ctx(models::microblaze& pu) : pu_(pu) {}
    void loop(lnt::loop l, uint64_t trips = 1) { pu_.loop(l, trips); }
    void loop(models::firmware_loop l, uint64_t trips = 1) { pu_.loop(l, trips); }
    void charge(const op_mix& mix, uint64_t times = 1) { pu_.charge(mix, times); }
    template <class T>
    local_view<T> view(const local_region& r, uint64_t offset = 0) {
        if (offset > r.size()) r.out_of_range(offset, 0);
        return {
            r.bytes() + offset, r.size() - offset, r.port_cycles(sizeof(T)), &counter_, &r, offset};
    }
    // Charges the counted loads and stores; call after each kernel, before the PU interacts.
    void flush() {
        if (counter_.loads) pu_.charge(op::load, counter_.loads);
        if (counter_.stores) pu_.charge(op::store, counter_.stores);
        if (counter_.port_cycles) pu_.charge_cycles(counter_.port_cycles);
        counter_ = {};
    }
    // Accesses counted elsewhere (a fused loop's), charged at the next flush with these.
    void count(const access_counter& c) {
        counter_.loads += c.loads;
        counter_.stores += c.stores;
        counter_.port_cycles += c.port_cycles;
    }
    // FSL, after charging the accesses counted so far (they come before the put or get).
    void put(unsigned port, uint32_t data, bool control = false) {
        flush();
        pu_.put(port, data, control);
    }
    models::fsl_word get(unsigned port) {
        flush();
        return pu_.get(port);
    }
    // A loop putting `n` words, each after `per_trip` instructions (microblaze::put_stream).
    // The trip's loads and stores are in `per_trip`: read the words with a view's `at`, which
    // does not count, so that they are charged trip by trip before each put.
    void put_stream(unsigned port, const uint32_t* words, std::size_t n, const op_mix& per_trip) {
        flush();
        pu_.put_stream(port, words, n, per_trip);
    }
    models::microblaze& pu() { return pu_; }

  private:
    models::microblaze& pu_;
    access_counter counter_;
};

} // namespace lnt::variants
