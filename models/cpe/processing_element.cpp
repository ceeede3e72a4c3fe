#include "models/cpe/processing_element.hpp"

#include "models/common/trace.hpp"
#include "models/memory/bram.hpp"

#include <stdexcept>

namespace lnt::models::cpe {

processing_element::processing_element(const sc_core::sc_module_name& name,
                                       const config::scope& params)
    : component(name, params), regs_(params.sub("dsp")), idle_cycles_(counter("idle_cycles")),
      jobs_(&counter("jobs")) {}

void processing_element::run(std::function<void()> fsm) {
    if (fsm_) throw std::logic_error(std::string(name()) + ": control FSM already given");
    fsm_ = std::move(fsm);
    // Spawned here, not in the constructor: an element without a control FSM (a unit test's)
    // leaves no process behind. Called during elaboration, the process is a child of the
    // module being built, hence the element's name in its own.
    sc_core::sc_spawn_options opts;
    sc_core::sc_spawn([this] { fsm_(); }, (std::string(basename()) + "_control").c_str(), &opts);
}

mailbox_link& processing_element::add_mailbox(const std::string& name, mailbox& box,
                                              unsigned side) {
    links_.emplace_back(name, *this, box, side, &waiting_);
    return links_.back();
}

void processing_element::wait_until(uint64_t c) {
    const sc_core::sc_time t = cycles(c);
    if (t > sc_core::sc_time_stamp()) sc_core::wait(t - sc_core::sc_time_stamp());
}

std::size_t processing_element::add_slice(const dsp48e1::attributes& a) {
    const std::string n = "dsp" + std::to_string(slices_.size());
    slices_.emplace_back(regs_.apply(a), counter(n + ".ops"));
    slice_utilisation_.push_back(&counter(n + ".utilisation_permille"));
    return slices_.size() - 1;
}

bram_port& processing_element::add_port(const std::string& name, memory& mem, unsigned width,
                                        unsigned latency, const std::string& why_default) {
    const config::scope s = params().sub("port").sub(name);
    // On a dual-port buffer the element is port A: the buffer's own port A parameters
    // (`a.word_bytes`, `a.latency_cycles`) are the defaults, so either key sets the port.
    std::string why = why_default;
    if (const auto* dp = dynamic_cast<const dual_port_bram*>(&mem)) {
        width = dp->timing(0).word_bytes;
        latency = unsigned(dp->timing(0).latency_cycles);
        why = "default: " + std::string(mem.name()) + ".a.word_bytes and .a.latency_cycles";
    }
    const auto w = unsigned(s.get_int("width_bytes", width, 1, 8,
                                      "width of the port on " + std::string(mem.basename()) +
                                          " in bytes, 1, 2, 4 or 8 (" + why + ")"));
    const auto l = unsigned(s.get_int("latency_cycles", latency, 1, 4,
                                      "cycles from an access on " + std::string(mem.basename()) +
                                          " to its data (" + why + ")"));
    if (w != 1 && w != 2 && w != 4 && w != 8)
        throw config::error(s.key("width_bytes") + " = " + std::to_string(w) +
                            ": a BRAM port is 1, 2, 4 or 8 bytes wide");
    ports_.emplace_back(mem, name, w, l);
    const std::string n = "port." + name;
    port_accesses_.push_back(&counter(n + ".accesses"));
    port_delayed_.push_back(&counter(n + ".delayed_cycles"));
    port_utilisation_.push_back(&counter(n + ".utilisation_permille"));
    return ports_.back();
}

void processing_element::begin_job(uint64_t start) {
    if (in_job_) throw std::logic_error(std::string(name()) + ": a job started inside a job");
    if (start < last_end_)
        throw std::logic_error(std::string(name()) + ": a job started at cycle " +
                               std::to_string(start) + ", before the last ended (" +
                               std::to_string(last_end_) + ")");
    in_job_ = true;
    idle_cycles_ += start - last_end_;
    job_start_ = start;
}

void processing_element::end_job(const std::string& what, uint64_t end) {
    if (!in_job_) throw std::logic_error(std::string(name()) + ": a job ended that never began");
    if (end < job_start_) end = job_start_;
    in_job_ = false;
    last_end_ = end;
    ++*jobs_;
    add_busy_cycles(end - job_start_);
    busy_total_ += end - job_start_;
    const uint64_t busy = busy_total_ ? busy_total_ : 1;
    for (std::size_t i = 0; i < slices_.size(); ++i)
        *slice_utilisation_[i] = slices_[i].ops() * 1000 / busy;
    for (std::size_t i = 0; i < ports_.size(); ++i) {
        *port_accesses_[i] = ports_[i].accesses();
        *port_delayed_[i] = ports_[i].delayed_cycles();
        *port_utilisation_[i] = ports_[i].accesses() * 1000 / busy;
    }
    if (trace::enabled(trace::kind::stage))
        trace::global().add(trace::kind::stage, name(),
                            frame_ < 0 ? what : what + " f" + std::to_string(frame_),
                            cycles(job_start_), cycles(end));
}

void processing_element::module_span(const std::string& module, const std::string& what,
                                     uint64_t start, uint64_t end) const {
    if (trace::enabled(trace::kind::module))
        trace::global().add(trace::kind::module, std::string(name()) + "." + module, what,
                            cycles(start), cycles(end));
}

} // namespace lnt::models::cpe
