// FSL link (fsl_v20): a unidirectional FIFO of 32-bit words with a control bit, between a master
// (writer) and a slave (reader), e.g. a MicroBlaze and a co-processor.
//
// Time under temporal decoupling. The link has no process of its own; each side calls it from
// its thread with its `timeline`, whose local time may be ahead of SystemC time. Every word
// carries the time it becomes readable (put time + write-to-read latency) and every slot the
// time it was freed (get time + 1 cycle), so:
//   - get number k starts at max(reader's local time, readable time of word k);
//   - put number k starts at max(writer's local time, free time of the slot get k-depth left).
// These hold whichever side runs first in simulation order, so blocking transfers cost no
// context switch. Only when the FIFO is empty (get) or full (put) in simulation order does the
// caller sync its timeline and wait for the other side's event. Non-blocking nget/nput first
// sync when the FIFO looks empty/full, so that a partner running behind in time has done its
// transfers up to the caller's time; they then fail if the word is not yet readable (or the slot
// not yet free) at the caller's time. Results depend only on call order and times: deterministic.
#pragma once

#include "config/params.hpp"
#include "models/common/component.hpp"
#include "models/common/fault.hpp"
#include "models/common/initiator.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <systemc>
#include <vector>

namespace lnt::models {

// Whole cycles of a clock in a time, rounded up, as component::cycles_in gives them, without
// its 64-bit division (tens of cycles): the word path converts a short wait on every word.
// Below 2^32 (4 ms) a multiply by the reciprocal is exact (Lemire, Kaser, Kurz 2019: with
// c = ceil(2^64 / p), floor(n / p) = floor(c n / 2^64) for every 32-bit n and p); beyond,
// an estimate in double corrected to the exact count.
class cycle_counter {
  public:
    explicit cycle_counter(const sc_core::sc_time& period)
        : period_(period.value()),
          reciprocal_(period_ > 1 && period_ < limit_ ? ~uint64_t{0} / period_ + 1 : 0),
          inverse_(1.0 / double(period_)) {}
    uint64_t operator()(const sc_core::sc_time& t) const {
        const uint64_t rounded = t.value() + period_ - 1;
        if (rounded < limit_ && reciprocal_) {
            // The high word of reciprocal * rounded, from 32-bit halves (no overflow).
            const uint64_t high = (reciprocal_ >> 32) * rounded,
                           low = (reciprocal_ & 0xffffffff) * rounded;
            return (high + (low >> 32)) >> 32;
        }
        const uint64_t v = t.value();
        if (v >= uint64_t{1} << 52) return rounded / period_; // beyond a double's precision
        // Within one of the quotient (signed conversions: one instruction each way).
        uint64_t n = static_cast<uint64_t>(static_cast<int64_t>(double(int64_t(v)) * inverse_));
        while (n * period_ < v) ++n;
        while (n > 0 && (n - 1) * period_ >= v) --n;
        return n;
    }

  private:
    static constexpr uint64_t limit_ = uint64_t{1} << 32;
    uint64_t period_;
    uint64_t reciprocal_; // 0: no exact reciprocal (period 1, or 2^32 ps and longer)
    double inverse_;
};

struct fsl_word {
    uint32_t data = 0;
    bool control = false; // the FSL control bit (cput/cget)
    bool operator==(const fsl_word& o) const { return data == o.data && control == o.control; }
};

class fsl_link : public component {
  public:
    // Parameters under `params`: depth, latency_cycles, put_cycles, get_cycles, nput_cycles,
    // nget_cycles (and clock_mhz from component).
    fsl_link(const sc_core::sc_module_name& name, const config::scope& params);

    // Blocking put: stalls (local time, and SystemC time if full in simulation order) until a
    // slot is free; `t` ends after the put's cycles.
    void put(fsl_word w, timeline& t);
    // Blocking get: stalls until a word is readable.
    fsl_word get(timeline& t);
    // Non-blocking: false (FIFO full / no readable word at the caller's time) leaves the FIFO
    // unchanged; either way `t` advances by the instruction's cycles. This is MicroBlaze's
    // nput/nget with the carry bit (MSR[C]) set on failure.
    bool nput(fsl_word w, timeline& t);
    bool nget(fsl_word& w, timeline& t);

    // A reader that is not a thread (a co-processor's FSM): called after every put, in the
    // writer's thread, to take the word with `take`. With a reader the FIFO never fills in
    // simulation order, so the writer never yields; a full FIFO in time still stalls the
    // writer until the reader's take freed the slot.
    void attach_reader(std::function<void()> reader) { reader_ = std::move(reader); }
    // With an attached reader, a put from a writer whose time is `ready` (no timeline: a
    // stream of puts advances its own); returns the put's start. The reader has the word when
    // this returns, so the FIFO cannot be full in simulation order and nothing waits.
    sc_core::sc_time put_at(fsl_word w, const sc_core::sc_time& ready);
    bool has_reader() const { return bool(reader_); }
    // A reader that also takes a burst of words at once: `burst(n)` takes the n oldest, as n
    // calls of the reader would (a co-processor's FSM running them in one loop).
    void attach_burst_reader(std::function<void(std::size_t)> burst) {
        burst_reader_ = std::move(burst);
    }
    // Whether put_burst may be used now: a burst reader, and no fault planted (its report comes
    // between two words).
    bool takes_bursts() const { return bool(burst_reader_) && faults_.empty(); }
    // With takes_bursts(): `n` <= depth() puts in turn, the first at writer time `ready` and
    // each next at `next(k, start of put k)` (called for every put; after the last, its value
    // is not used), then the reader takes them all.
    // The same times, words and counts as n put_at() calls: with the reader taking every word
    // as it is put, put k's slot was freed by a take before the burst (n <= depth), so no put
    // depends on a take of the same burst.
    template <class Next>
    void put_burst(const uint32_t* words, std::size_t n, sc_core::sc_time ready, Next&& next);
    // For the attached reader: takes the oldest word, at the later of `ready` (when the reader
    // can take it) and the time it is readable; `taken` receives that time. The reader is
    // charged no instruction cycles (a co-processor latches data_in on the edge).
    fsl_word take(const sc_core::sc_time& ready, sc_core::sc_time& taken);

    // A loop that steps writer and attached reader itself, word by word (a PU's loop with its
    // co-processor, variants/common/fused_loop.hpp): each word is handed over by the loop, so the
    // FIFO stays empty and only the slots' free times and the statistics are kept. The times
    // are put_at()'s and take()'s, the counts theirs. Whether it may be used now: a reader, no
    // fault planted (its report needs the word in the FIFO), nothing in the FIFO, nobody waiting.
    bool takes_direct() const {
        return bool(reader_) && faults_.empty() && fifo_.empty() && !waiting_;
    }
    // The start of a put asked at `ready` (put_at's); the word is readable `latency_cycles`
    // later.
    sc_core::sc_time direct_put(const sc_core::sc_time& ready);
    // The reader's take at `ready` of the word readable at `readable` (take()'s); returns when,
    // and in `waited` how many of this link's cycles after `ready` that is (its empty stall).
    sc_core::sc_time direct_take(const sc_core::sc_time& readable, const sc_core::sc_time& ready,
                                 uint64_t& waited);
    // For a writer that is not a thread (a co-processor's data_out): puts at `ready` or when
    // a slot is free, whichever is later, and returns that time. Throws config::error naming
    // the `depth` parameter when the FIFO is full in simulation order: the reader has not
    // taken the words, and a thread-less writer cannot wait for it (the firmware must get
    // results before it sends more work than the FIFO holds).
    sc_core::sc_time offer(fsl_word w, const sc_core::sc_time& ready);

    // Fault injection: word number `n` (0 = the first put) has data bit `bit` flipped on its
    // way through; `report` is called when it is.
    void plant_flip(uint64_t n, unsigned bit, fault_report report) {
        faults_.emplace(n, std::make_pair(bit, std::move(report)));
    }

    unsigned depth() const { return depth_; }
    // Words in the FIFO in simulation order (some may not be readable yet at a reader's time).
    std::size_t size() const { return fifo_.size(); }

    unsigned put_cycles() const { return put_cycles_; }
    unsigned get_cycles() const { return get_cycles_; }
    unsigned latency_cycles() const { return latency_; }

    // Statistics: transactions/bytes (words put), "words", "full_stall_cycles",
    // "empty_stall_cycles", "nput_failures", "nget_failures"; stall_cycles is the sum.
    uint64_t words() const { return stat("words"); }
    uint64_t full_stall_cycles() const { return stat("full_stall_cycles"); }
    uint64_t empty_stall_cycles() const { return stat("empty_stall_cycles"); }

  private:
    // The word as one 64-bit value (data, control bit at 32), stored and loaded whole: a
    // word written as its fields and read back as one (struct copies do that) stalls the load
    // until the stores retire, on the path every word takes. Words pass by value for the same
    // reason.
    struct entry {
        uint64_t word;
        sc_core::sc_time readable;
    };
    static uint64_t pack(fsl_word w) { return uint64_t{w.data} | uint64_t{w.control} << 32; }
    static fsl_word unpack(uint64_t v) { return {static_cast<uint32_t>(v), ((v >> 32) & 1) != 0}; }
    // Earliest start of the next put: the free time of the slot it takes.
    sc_core::sc_time slot_free() const;
    // The word path (push, pop, put_at, take) is inline, after the class: a co-processor's
    // row takes hundreds of thousands of words a frame.
    void push(fsl_word w, const sc_core::sc_time& start, const sc_core::sc_time& asked);
    fsl_word pop(const sc_core::sc_time& start, const sc_core::sc_time& asked);
    // A put's counts (put number puts_, started at `start`, asked at `asked`), and a get's
    // freed slot and stall: what the FIFO path and the direct one share.
    void counted_put(const sc_core::sc_time& start, const sc_core::sc_time& asked);
    uint64_t freed_by_get(const sc_core::sc_time& start, const sc_core::sc_time& asked);
    void flip_planted(const sc_core::sc_time& start); // the fault planted for this put, if any
    [[noreturn]] void no_reader() const;
    [[noreturn]] void take_empty() const;
    [[noreturn]] void bad_burst(std::size_t n) const;
    void wait_for(const sc_core::sc_event& e, timeline& t);

    unsigned depth_;
    unsigned latency_;
    unsigned put_cycles_, get_cycles_, nput_cycles_, nget_cycles_;
    // A FIFO of at most `capacity` elements in a fixed array (a deque's allocation per block
    // costs more than the link's own work on the word path).
    template <class T>
    class ring {
      public:
        explicit ring(std::size_t capacity) {
            std::size_t n = 1;
            while (n < capacity) n <<= 1;
            items_.resize(n);
            mask_ = n - 1;
        }
        std::size_t size() const { return std::size_t(tail_ - head_); }
        bool empty() const { return tail_ == head_; }
        T& front() { return items_[head_ & mask_]; }
        const T& front() const { return items_[head_ & mask_]; }
        T& back() { return items_[(tail_ - 1) & mask_]; }
        void push_back(const T& v) { items_[tail_++ & mask_] = v; }
        void pop_front() { ++head_; }

      private:
        std::vector<T> items_;
        uint64_t mask_ = 0; // size - 1, kept: no size computation on every access
        uint64_t head_ = 0, tail_ = 0;
    };
    cycle_counter stall_cycles_; // the link's clock
    sc_core::sc_time one_cycle_; // cycles(1), on the word path
    ring<entry> fifo_;
    ring<sc_core::sc_time> freed_; // free times of slots not yet reused, oldest first
    uint64_t puts_ = 0;
    std::function<void()> reader_;
    std::function<void(std::size_t)> burst_reader_;
    std::map<uint64_t, std::pair<unsigned, fault_report>> faults_;
    unsigned waiting_ = 0; // threads waiting on written_/read_: notify only then
    sc_core::sc_event written_, read_;
    uint64_t& words_;
    uint64_t& full_stall_;
    uint64_t& empty_stall_;
    uint64_t& nput_fail_;
    uint64_t& nget_fail_;
};

inline sc_core::sc_time fsl_link::slot_free() const {
    // Put number k reuses the slot that get number k - depth freed.
    return puts_ >= depth_ ? freed_.front() : sc_core::SC_ZERO_TIME;
}

inline void fsl_link::push(fsl_word w, const sc_core::sc_time& start,
                           const sc_core::sc_time& asked) {
    if (puts_ >= depth_) freed_.pop_front();
    fifo_.push_back({pack(w), start + cycles(latency_)});
    if (!faults_.empty()) flip_planted(start);
    counted_put(start, asked);
    if (waiting_) written_.notify();
}

inline uint64_t fsl_link::freed_by_get(const sc_core::sc_time& start,
                                       const sc_core::sc_time& asked) {
    freed_.push_back(start + one_cycle_); // the read edge frees the slot
    if (start == asked) return 0;
    const uint64_t stall = stall_cycles_(start - asked);
    empty_stall_ += stall;
    add_stall_cycles(stall);
    return stall;
}

inline fsl_word fsl_link::pop(const sc_core::sc_time& start, const sc_core::sc_time& asked) {
    const fsl_word w = unpack(fifo_.front().word);
    fifo_.pop_front();
    freed_by_get(start, asked);
    if (waiting_) read_.notify();
    return w;
}

inline void fsl_link::counted_put(const sc_core::sc_time& start, const sc_core::sc_time& asked) {
    ++puts_;
    ++words_;
    count_transaction(4);
    if (start == asked) return;
    const uint64_t stall = stall_cycles_(start - asked);
    full_stall_ += stall;
    add_stall_cycles(stall);
}

inline sc_core::sc_time fsl_link::direct_put(const sc_core::sc_time& ready) {
    sc_core::sc_time start = ready;
    if (puts_ >= depth_) {
        start = std::max(start, freed_.front());
        freed_.pop_front();
    }
    counted_put(start, ready);
    return start;
}

inline sc_core::sc_time fsl_link::direct_take(const sc_core::sc_time& readable,
                                              const sc_core::sc_time& ready, uint64_t& waited) {
    const sc_core::sc_time taken = std::max(ready, readable);
    waited = freed_by_get(taken, ready);
    return taken;
}

inline sc_core::sc_time fsl_link::put_at(fsl_word w, const sc_core::sc_time& ready) {
    if (!reader_) no_reader();
    const sc_core::sc_time start = std::max(ready, slot_free());
    push(w, start, ready);
    reader_();
    return start;
}

template <class Next>
void fsl_link::put_burst(const uint32_t* words, std::size_t n, sc_core::sc_time ready,
                         Next&& next) {
    if (!takes_bursts() || n > depth_ || !fifo_.empty()) bad_burst(n);
    // push() for each word, its counts kept in locals (the counters are references the
    // compiler must store on every word) and added once.
    const sc_core::sc_time latency = cycles(latency_);
    uint64_t stall = 0;
    for (std::size_t k = 0; k < n; ++k, ++puts_) {
        sc_core::sc_time start = ready;
        if (puts_ >= depth_) {
            const sc_core::sc_time free = freed_.front();
            freed_.pop_front();
            if (free > start) {
                start = free;
                stall += stall_cycles_(start - ready);
            }
        }
        fifo_.push_back({pack({words[k], false}), start + latency});
        ready = next(k, start);
    }
    words_ += n;
    for (std::size_t k = 0; k < n; ++k) count_transaction(4);
    full_stall_ += stall;
    add_stall_cycles(stall);
    if (waiting_) written_.notify();
    burst_reader_(n);
}

inline fsl_word fsl_link::take(const sc_core::sc_time& ready, sc_core::sc_time& taken) {
    if (fifo_.empty()) take_empty();
    taken = std::max(ready, fifo_.front().readable);
    return pop(taken, ready);
}

} // namespace lnt::models
