#include "models/coproc/coprocessor.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cstdio>

namespace lnt::models::coproc {

coprocessor::coprocessor(const sc_core::sc_module_name& name, const config::scope& params,
                         const std::vector<dsp48e1::attributes>& slices)
    : component(name, params), regs_(params.sub("dsp")), words_in_(counter("words_in")),
      words_out_(counter("words_out")), idle_cycles_(counter("idle_cycles")),
      out_stall_(counter("fsl_out_stall_cycles")), cycles_in_(clock_period()) {
    in_ = std::make_unique<fsl_link>("fsl_in", params.sub("fsl_in"));
    input_clock_ = in_->clock_period() == clock_period();
    out_ = std::make_unique<fsl_link>("fsl_out", params.sub("fsl_out"));
    slices_.reserve(slices.size());
    for (std::size_t i = 0; i < slices.size(); ++i) {
        const std::string dsp_name = "dsp" + std::to_string(i);
        slices_.emplace_back(regs_.apply(slices[i]), counter(dsp_name + ".ops"));
        utilisation_.push_back(&counter(dsp_name + ".utilisation_permille"));
    }
    in_->attach_reader([this] { take(); });
    in_->attach_burst_reader([this](std::size_t n) { on_burst(n); });
}

void coprocessor::busy_until(uint64_t c) {
    cycle_ = std::max(cycle_, c);
}

void coprocessor::send(uint32_t data, bool end, uint64_t at) {
    const uint64_t want = std::max(at, out_free_);
    // The cycle as a time, stepped from the last word's (results leave a few cycles apart;
    // sc_time::from_value and the conversion back of a far time are out of line or slow).
    if (want != send_cycle_) {
        send_time_ = want > send_cycle_ && want - send_cycle_ < 64
                         ? send_time_ + cycles(want - send_cycle_)
                         : cycles(want);
        send_cycle_ = want;
    }
    const sc_core::sc_time start = out_->offer({data, end}, send_time_);
    const uint64_t sent = start == send_time_ ? want : cycles_in_(start);
    out_stall_ += sent - want;
    out_free_ = sent + 1;
    ++words_out_;
    if (!end) return;
    // The end signal closes the call.
    const uint64_t busy = out_free_ - call_start_;
    add_busy_cycles(busy);
    busy_total_ += busy;
    for (std::size_t i = 0; i < slices_.size(); ++i)
        *utilisation_[i] = slices_[i].ops() * 1000 / busy_total_;
    count_transaction();
    ++calls_;
    if (trace::enabled(trace::kind::call))
        trace::global().add(trace::kind::call, name(), call_name_, cycles(call_start_),
                            cycles(out_free_));
    call_name_ = nullptr;
}

void coprocessor::begin_call(const char* what) {
    if (call_name_)
        throw protocol_error(std::string(name()) + ": command '" + what + "' while '" + call_name_ +
                             "' has not ended");
    call_name_ = what;
    call_start_ = cycle_ - 1; // the command was latched on the edge before
}

void coprocessor::reject(const fsl_word& w, const std::string& state) const {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", w.data);
    throw protocol_error(std::string(name()) + ": unexpected " +
                         (w.control ? "command " : "data word ") + buf + " " + state);
}

} // namespace lnt::models::coproc
