#include "models/intc/axi_intc.hpp"

#include <cstring>
#include <stdexcept>
#include <sysc/kernel/sc_dynamic_processes.h>

namespace lnt::models {

axi_intc::axi_intc(const sc_core::sc_module_name& name, const config::scope& params,
                   unsigned inputs)
    : component(name, params), regs_(std::string(this->name())),
      irq_assertions_(counter("irq_assertions")), register_accesses_(counter("register_accesses")) {
    if (inputs < 1 || inputs > 32)
        throw std::logic_error(std::string(this->name()) + ": " + std::to_string(inputs) +
                               " interrupt inputs; the controller has 1-32 (PG099)");
    mask_ = inputs == 32 ? 0xFFFFFFFFu : (1u << inputs) - 1;
    const auto bits = [&](const char* key, int64_t def, const char* doc) {
        return static_cast<uint32_t>(params.get_int(key, def, 0, 0xFFFFFFFFLL, doc)) & mask_;
    };
    edge_ = bits("kind_of_intr", 0,
                 "per input: 1 edge, 0 level (PG099 C_KIND_OF_INTR; PG099's default is edge, "
                 "level here because every source holds its line until acknowledged at the "
                 "source)");
    rising_ = bits("kind_of_edge", 0xFFFFFFFFLL,
                   "per edge input: 1 rising, 0 falling (PG099 C_KIND_OF_EDGE, default rising)");
    high_ = bits("kind_of_lvl", 0xFFFFFFFFLL,
                 "per level input: 1 active high, 0 active low (PG099 C_KIND_OF_LVL, default "
                 "high)");
    latency_cycles_ = static_cast<uint64_t>(params.get_int(
        "irq_latency_cycles", 2, 0, 100,
        "cycles from an input or register change to the output (estimate: the input is "
        "registered into ISR on one edge, the output on the next)"));
    lite_cycles_ = static_cast<uint64_t>(
        params.get_int("lite_cycles", 2, 0, 100,
                       "register access time in the AXI-Lite slave (estimate, as the CDMA's; "
                       "with the crossbar timing-facts' 6-9 cycles an access)"));

    for (unsigned i = 0; i < inputs; ++i) {
        const std::string n = "intr" + std::to_string(i);
        inputs_.push_back({std::make_unique<input_port>(n.c_str()), "in" + std::to_string(i)});
    }

    using access = reg::access;
    regs_.add("ISR", ISR).on_write([this](reg&, uint32_t v) {
        if (!(value("MER") & MER_HIE)) raise(v & mask_, access_time_); // software interrupts
    });
    regs_.add("IPR", IPR, 0, access::read_only).on_read([this](reg&) {
        return value("ISR") & value("IER");
    });
    regs_.add("IER", IER).on_write([this](reg& r, uint32_t v) {
        r.value = v & mask_;
        changed(access_time_);
    });
    regs_.add("IAR", IAR, 0, access::write_only).on_write([this](reg&, uint32_t v) {
        uint32_t& isr = value("ISR");
        const uint32_t acked = v & isr & mask_;
        isr &= ~acked;
        uint32_t again = 0;
        for (unsigned i = 0; i < inputs_.size(); ++i) {
            if (!(acked >> i & 1)) continue;
            ++*counters(inputs_[i]).acknowledged;
            if ((value("MER") & MER_HIE) && !(edge_ >> i & 1) && active(i)) again |= 1u << i;
        }
        raise(again, access_time_);
        changed(access_time_);
    });
    regs_.add("SIE", SIE, 0, access::write_only).on_write([this](reg&, uint32_t v) {
        value("IER") |= v & mask_;
        changed(access_time_);
    });
    regs_.add("CIE", CIE, 0, access::write_only).on_write([this](reg&, uint32_t v) {
        value("IER") &= ~v;
        changed(access_time_);
    });
    regs_.add("IVR", IVR, IVR_NONE, access::read_only).on_read([this](reg&) {
        const uint32_t pending = value("ISR") & value("IER");
        for (unsigned i = 0; i < inputs_.size(); ++i)
            if (pending >> i & 1) return static_cast<uint32_t>(i);
        return uint32_t{IVR_NONE};
    });
    regs_.add("MER", MER).on_write([this](reg& r, uint32_t v) {
        const bool hie_before = (r.value & MER_HIE) != 0;
        r.value = (v & (MER_ME | MER_HIE)) | (r.value & MER_HIE);
        if (!hie_before && (r.value & MER_HIE)) {
            // Level inputs already active are seen from now on.
            uint32_t already = 0;
            for (unsigned i = 0; i < inputs_.size(); ++i)
                if (!(edge_ >> i & 1) && active(i)) already |= 1u << i;
            raise(already, access_time_);
        }
        changed(access_time_);
    });

    s_axi_lite.register_b_transport(this, &axi_intc::b_transport);
    s_axi_lite.register_transport_dbg(this, &axi_intc::transport_dbg);
    sc_core::sc_spawn_options out;
    out.spawn_method();
    out.dont_initialize();
    out.set_sensitivity(&update_);
    sc_core::sc_spawn([this] { drive_output(); }, "drive_irq", &out);
}

axi_intc::input& axi_intc::counters(input& x) {
    // Bound on first use (labels are final by then), so unit tests without elaboration work.
    if (!x.raised) {
        x.raised = &counter(x.label + ".raised");
        x.acknowledged = &counter(x.label + ".acknowledged");
    }
    return x;
}

void axi_intc::end_of_elaboration() {
    // Ports are bound by now: one process samples every connected input when it changes
    // (and once at start, for inputs already active).
    sc_core::sc_spawn_options in;
    in.spawn_method();
    for (auto& x : inputs_) {
        counters(x);
        if (x.port->size() == 0) continue;
        x.last = (*x.port)->read();
        in.set_sensitivity(&(*x.port)->value_changed_event());
    }
    sc_core::sc_spawn([this] { sample(); }, "sample_inputs", &in);
}

bool axi_intc::active(unsigned i) const {
    const input& x = inputs_[i];
    return x.port->size() > 0 && (*x.port)->read() == ((high_ >> i & 1) != 0);
}

void axi_intc::sample() {
    const bool hardware = (value("MER") & MER_HIE) != 0;
    uint32_t bits = 0;
    for (unsigned i = 0; i < inputs_.size(); ++i) {
        input& x = inputs_[i];
        if (x.port->size() == 0) continue;
        const bool v = (*x.port)->read();
        if (edge_ >> i & 1) {
            const bool active_edge = (rising_ >> i & 1) != 0;
            if (v != x.last && v == active_edge) bits |= 1u << i;
        } else if (active(i)) {
            bits |= 1u << i;
        }
        x.last = v;
    }
    if (hardware) raise(bits, sc_core::sc_time_stamp());
}

void axi_intc::raise(uint32_t bits, const sc_core::sc_time& at) {
    uint32_t& isr = value("ISR");
    const uint32_t fresh = bits & ~isr;
    if (!fresh) return;
    for (unsigned i = 0; i < inputs_.size(); ++i)
        if (fresh >> i & 1) ++*counters(inputs_[i]).raised;
    isr |= fresh;
    changed(at);
}

void axi_intc::changed(const sc_core::sc_time& at) {
    // An earlier pending notification wins; it evaluates the state then, which includes this
    // change (state is applied in call order, as everywhere under loose timing).
    const sc_core::sc_time when = at + cycles(latency_cycles_);
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    update_.notify(when > now ? when - now : sc_core::SC_ZERO_TIME);
}

void axi_intc::drive_output() {
    const bool level = (value("MER") & MER_ME) && (value("ISR") & value("IER"));
    if (level && !level_) ++irq_assertions_;
    level_ = level;
    irq_.write(level);
}

void axi_intc::b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
    access_time_ = sc_core::sc_time_stamp() + delay;
    regs_.access(trans, trans.get_address());
    delay += cycles(lite_cycles_);
    ++register_accesses_;
}

unsigned axi_intc::transport_dbg(tlm::tlm_generic_payload& trans) {
    return regs_.debug_read(trans); // a debug write must not acknowledge an interrupt
}

} // namespace lnt::models
