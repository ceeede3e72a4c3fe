#include "models/fsl/fsl_link.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace lnt::models {

fsl_link::fsl_link(const sc_core::sc_module_name& name, const config::scope& params)
    : component(name, params), depth_(static_cast<unsigned>(params.get_int(
                                   "depth", 16, 1, 8192,
                                   "FIFO depth in words (timing-facts.md: FSL fsl_v20, depth 16 "
                                   "default)"))),
      latency_(static_cast<unsigned>(params.get_int(
          "latency_cycles", 1, 1, 2,
          "cycles from the start of a put until the word can be read (timing-facts.md: FSL "
          "write->read 1-2 cycles, estimate)"))),
      put_cycles_(static_cast<unsigned>(params.get_int(
          "put_cycles", 1, 1, 16,
          "cycles of a blocking put when not full (timing-facts.md: MicroBlaze FSL put 1)"))),
      get_cycles_(static_cast<unsigned>(params.get_int(
          "get_cycles", 2, 1, 16,
          "cycles of a blocking get with data present (timing-facts.md: MicroBlaze FSL get 2)"))),
      nput_cycles_(static_cast<unsigned>(params.get_int(
          "nput_cycles", 1, 1, 16,
          "cycles of a non-blocking put, success or not (timing-facts.md: MicroBlaze nput 1)"))),
      nget_cycles_(static_cast<unsigned>(params.get_int(
          "nget_cycles", 2, 1, 16,
          "cycles of a non-blocking get, success or not (timing-facts.md: MicroBlaze nget 1-2; "
          "the upper value)"))),
      stall_cycles_(clock_period()), one_cycle_(cycles(1)), fifo_(depth_), freed_(depth_),
      words_(counter("words")), full_stall_(counter("full_stall_cycles")),
      empty_stall_(counter("empty_stall_cycles")), nput_fail_(counter("nput_failures")),
      nget_fail_(counter("nget_failures")) {}

void fsl_link::flip_planted(const sc_core::sc_time& start) {
    const auto f = faults_.find(puts_);
    if (f == faults_.end()) return;
    uint64_t& stored = fifo_.back().word;
    const uint32_t was = static_cast<uint32_t>(stored);
    stored ^= uint64_t{1} << f->second.first;
    char buf[64];
    std::snprintf(buf, sizeof buf, "word %llu: 0x%08x -> 0x%08x",
                  static_cast<unsigned long long>(puts_), was, static_cast<uint32_t>(stored));
    f->second.second(buf, start);
    faults_.erase(f);
}

void fsl_link::wait_for(const sc_core::sc_event& e, timeline& t) {
    // Catch SystemC time up first; the partner may have acted meanwhile, so the caller
    // re-checks before it really waits.
    if (t.offset() != sc_core::SC_ZERO_TIME) {
        t.sync();
    } else {
        ++waiting_;
        sc_core::wait(e);
        --waiting_;
    }
}

void fsl_link::put(fsl_word w, timeline& t) {
    const sc_core::sc_time asked = t.now();
    while (fifo_.size() >= depth_) wait_for(read_, t);
    const sc_core::sc_time start = std::max(t.now(), slot_free());
    push(w, start, asked);
    if (reader_) reader_(); // before the put's cycles may yield: the word is taken at once
    t.advance_to(start + cycles(put_cycles_));
}

void fsl_link::no_reader() const {
    throw std::logic_error(std::string(name()) + ": put_at needs a reader");
}

void fsl_link::take_empty() const {
    throw std::logic_error(std::string(name()) + ": take from an empty FIFO");
}

void fsl_link::bad_burst(std::size_t n) const {
    throw std::logic_error(std::string(name()) + ": put_burst of " + std::to_string(n) +
                           " words needs a burst reader, no fault planted, an empty FIFO and at "
                           "most depth = " +
                           std::to_string(depth_) + " words");
}

fsl_word fsl_link::get(timeline& t) {
    const sc_core::sc_time asked = t.now();
    sc_core::sc_time now = asked; // timeline::now() reads SystemC's time, out of line
    if (fifo_.empty()) {
        while (fifo_.empty()) wait_for(written_, t);
        now = t.now();
    }
    const sc_core::sc_time start = std::max(now, fifo_.front().readable);
    const fsl_word w = pop(start, asked);
    t.advance_to(start + cycles(get_cycles_));
    return w;
}

bool fsl_link::nput(fsl_word w, timeline& t) {
    if (fifo_.size() >= depth_) t.sync(); // let a reader behind us in time catch up
    const sc_core::sc_time now = t.now();
    const bool ok = fifo_.size() < depth_ && slot_free() <= now;
    if (ok)
        push(w, now, now);
    else
        ++nput_fail_;
    if (ok && reader_) reader_();
    t.advance_to(now + cycles(nput_cycles_));
    return ok;
}

bool fsl_link::nget(fsl_word& w, timeline& t) {
    if (fifo_.empty()) t.sync(); // let a writer behind us in time catch up
    const sc_core::sc_time now = t.now();
    const bool ok = !fifo_.empty() && fifo_.front().readable <= now;
    if (ok)
        w = pop(now, now);
    else
        ++nget_fail_;
    t.advance_to(now + cycles(nget_cycles_));
    return ok;
}

sc_core::sc_time fsl_link::offer(fsl_word w, const sc_core::sc_time& ready) {
    // A depth below what the writer leaves for the reader is a configuration this model does
    // not cover: it says which parameter.
    if (fifo_.size() >= depth_)
        throw config::error(params().key("depth") + " = " + std::to_string(depth_) + ": " + name() +
                            " is full and its writer cannot wait (a co-processor's data_out, "
                            "which this model cannot stall; the reader gets the words later): "
                            "use a deeper FIFO");
    const sc_core::sc_time start = std::max(ready, slot_free());
    push(w, start, ready);
    if (reader_) reader_();
    return start;
}

} // namespace lnt::models
