#include "models/microblaze/microblaze.hpp"

#include "models/common/tlm_error.hpp"
#include "models/common/trace.hpp"

#include <cmath>
#include <cstring>

namespace lnt::models {
namespace {

constexpr uint64_t milli = microblaze::milli_per_cycle;

uint64_t to_milli(double cycles) {
    return static_cast<uint64_t>(std::llround(cycles * milli));
}

microblaze::config_values read_params(const config::scope& p,
                                      const std::vector<int>& kernel_stages) {
    microblaze::config_values c{};
    c.pipeline = p.get_string("pipeline", "5", {"5", "3"},
                              "pipeline stages: 5 (C_AREA_OPTIMIZED=0) or 3 (=1), nothing else; "
                              "instruction costs from timing-facts.md MicroBlaze table") == "5"
                     ? 5
                     : 3;
    c.use_hw_mul = p.get_bool("use_hw_mul", true,
                              "hardware multiplier (C_USE_HW_MUL); timing-facts.md mul 1 / 3");
    c.use_barrel = p.get_bool("use_barrel", true,
                              "barrel shifter (C_USE_BARREL); timing-facts.md barrel shift 1 / 2");
    c.use_div = p.get_bool("use_div", false,
                           "hardware divider (C_USE_DIV); timing-facts.md idiv 34 / 35; selects "
                           "the loop table measured with mb-gcc's -mno-xl-soft-div (option set "
                           "divider) instead of the firmware set's");
    // The loop tables were measured with the barrel shifter and the multiplier (libgcc and
    // newlib are built with them): without one, its instructions in the table are re-costed as
    // their software sequences (soft_shift_amount, soft_mul_cycles), an estimate.
    c.option_set = c.use_div ? "divider" : "firmware";
    c.load_use_stall = p.get_real(
        "load_use_stall", 0.5, 0.0, 1.0,
        "average stall cycles per LMB load in the 5-stage pipeline (timing-facts.md: +1 if "
        "the next instruction uses it; estimate: half of the loads do)");
    c.mul_use_stall = p.get_real(
        "mul_use_stall", 1.0, 0.0, 2.0,
        "average stall cycles per hardware mul in the 5-stage pipeline (timing-facts.md: "
        "+1-2 if used next; estimate: 1)");
    c.soft_shift_amount = p.get_real(
        "soft_shift_amount", 4.0, 1.0, 31.0,
        "without the barrel shifter (use_barrel = false; no effect with it): the cycles of each "
        "shift instruction, as the average amount of a shift done by single-bit shifts "
        "(timing-facts.md: a shift by n costs n instructions; estimate of n: the loop table's "
        "shifts are by 1 to 10)");
    c.soft_mul_cycles = static_cast<uint64_t>(
        p.get_int("soft_mul_cycles", 40, 1, 10000,
                  "cycles of the software multiply routine without C_USE_HW_MUL (timing-facts.md: "
                  "tens of cycles, estimate)"));
    c.soft_div_cycles = static_cast<uint64_t>(
        p.get_int("soft_div_cycles", 100, 1, 10000,
                  "cycles of the software divide routine without C_USE_DIV (estimate: 32-step "
                  "shift-subtract loop, ~3 cycles a step, plus call and return)"));
    c.axi_issue_cycles = static_cast<uint64_t>(p.get_int(
        "axi_issue_cycles", 2, 0, 100,
        "cycles from the load/store instruction to its address on M_AXI_DP (estimate, so that "
        "a single access through the crossbar lands in timing-facts.md M_AXI_DP 6-9 cycles)"));
    c.axi_response_cycles = static_cast<uint64_t>(
        p.get_int("axi_response_cycles", 1, 0, 100,
                  "cycles from the AXI response to the instruction completing (estimate, as "
                  "axi_issue_cycles)"));
    c.delay_slot_filled = p.get_real(
        "delay_slot_filled", 1.0, 0.0, 1.0,
        "fraction of the taken branches that have an instruction for their delay slot whose slot "
        "the compiler fills: 2 cycles filled, 3 not (timing-facts.md 'branch taken, no delay "
        "slot / with delay slot' 3 / 2); estimate 1: mb-gcc -O2 fills delay slots (GCC's "
        "delayed-branch pass); branches with no instruction for the slot are "
        "branch_taken_unfilled, 3");
    c.irq_entry_cycles = static_cast<uint64_t>(p.get_int(
        "irq_entry_cycles", 3, 0, 1000,
        "cycles from the interrupt to the handler: the taken branch to the vector "
        "(timing-facts.md branch taken 3); the handler's own code is the firmware's charge"));
    c.stage_scale.fill(1.0);
    for (int s : kernel_stages) {
        if (s < 1 || s > microblaze::stages)
            throw std::invalid_argument(p.prefix() + ": kernel stage " + std::to_string(s) +
                                        " is not one of 1..10");
        const std::string n = std::to_string(s);
        c.runs_stage[std::size_t(s - 1)] = true;
        c.stage_scale[std::size_t(s - 1)] = p.get_real(
            "scale.S" + n, 1.0, 0.1, 10.0,
            "calibration of S" + n + " on this PU: multiplies the cycles of S" + n +
                "'s kernel-loop mixes (models/microblaze/loop_costs.cpp, measured); view "
                "accesses, bus transfers and firmware loops are not scaled");
    }
    return c;
}

} // namespace

microblaze::microblaze(const sc_core::sc_module_name& name, const config::scope& params,
                       const std::vector<int>& kernel_stages)
    : component(name, params), irq("irq"), cfg_(read_params(params, kernel_stages)),
      loops_(loop_costs(cfg_.option_set)), lmb_("lmb", params.sub("lmb")),
      lmb_port_("lmb_port", *this), dp_("M_AXI_DP", *this), instructions_(counter("instructions")),
      lmb_accesses_(counter("lmb_accesses")), axi_reads_(counter("axi_reads")),
      axi_writes_(counter("axi_writes")), axi_cycles_(counter("axi_cycles")),
      axi_stall_(counter("axi_stall_cycles")), fsl_stall_(counter("fsl_stall_cycles")),
      hazard_stall_(counter("hazard_stall_cycles")), irq_waits_(counter("irq_waits")),
      wait_cycles_(counter("wait_cycles")), end_cycles_(counter("cycles")),
      cycles_of_(clock_period()) {
    const bool five = cfg_.pipeline == 5;
    load_use_milli_ = to_milli(cfg_.load_use_stall);
    mul_use_milli_ = to_milli(cfg_.mul_use_stall);
    const auto set = [&](op o, double cycles) {
        cost_[static_cast<std::size_t>(o)] = to_milli(cycles);
    };
    // timing-facts.md "MicroBlaze": 5-stage / 3-stage.
    set(op::alu, 1);
    set(op::load, five ? 1 + cfg_.load_use_stall : 2);
    set(op::store, five ? 1 : 2);
    if (cfg_.use_hw_mul)
        set(op::mul, five ? 1 + cfg_.mul_use_stall : 3);
    else
        set(op::mul, static_cast<double>(cfg_.soft_mul_cycles));
    // Without the barrel shifter: that many single-bit shifts, one ALU cycle each.
    set(op::bshift, cfg_.use_barrel ? (five ? 1 : 2) : cfg_.soft_shift_amount);
    set(op::div, cfg_.use_div ? (five ? 34 : 35) : static_cast<double>(cfg_.soft_div_cycles));
    // The delay-slot instruction itself is one of the mix's, costed by its own class.
    set(op::branch_taken, 3 - cfg_.delay_slot_filled);
    set(op::branch_taken_unfilled, 3);
    set(op::branch_not_taken, 1);
    set(op::fsl_put, 1);
    set(op::fsl_get, 2);
    for (int s = 0; s < stages; ++s)
        for (std::size_t i = 0; i < op_count; ++i)
            stage_cost_[std::size_t(s)][i] = static_cast<uint64_t>(
                std::llround(double(cost_[i]) * cfg_.stage_scale[std::size_t(s)]));
    for (std::size_t i = 0; i < op_count; ++i) {
        const std::string n = op_name(static_cast<op>(i));
        instr_[i] = &counter("instr." + n);
        op_cycles_[i] = &counter("cycles." + n);
    }
    // The pipeline's memory stage hides the LMB's first cycle; a slower LMB adds the rest.
    lmb_extra_milli_ = (lmb_.timing().latency_cycles - 1) * milli;
    lmb_port_.socket.bind(lmb_.socket());
    lmb_port_.enable_dmi(true);

    sc_core::sc_spawn_options thread_opts;
    sc_core::sc_spawn([this] { thread(); }, "firmware", &thread_opts);
    sc_core::sc_spawn_options method_opts;
    method_opts.spawn_method();
    method_opts.dont_initialize();
    method_opts.set_sensitivity(&irq_event_);
    sc_core::sc_spawn([this] { latch_irq(); }, "irq_latch", &method_opts);
}

void microblaze::run(firmware fw) {
    if (fw_) throw firmware_error(std::string(name()) + ": firmware already given");
    fw_ = std::move(fw);
    start_event_.notify(sc_core::SC_ZERO_TIME);
}

void microblaze::thread() {
    if (!fw_) sc_core::wait(start_event_);
    fw_(*this);
    end_cycles_ = cycle();
    time_.sync(); // SystemC time reaches the end of the firmware
    finished_ = true;
    finished_event_.notify(sc_core::SC_ZERO_TIME);
}

void microblaze::connect_fsl_master(unsigned i, fsl_link& link) {
    fsl_masters_.at(i) = &link;
}
void microblaze::connect_fsl_slave(unsigned i, fsl_link& link) {
    fsl_slaves_.at(i) = &link;
}

void microblaze::raise_interrupt(const sc_core::sc_time& delay) {
    irq_event_.notify(delay);
}

void microblaze::latch_irq() {
    irq_pending_ = true;
    irq_latched_event_.notify();
}

uint64_t microblaze::cycle() const {
    return time_.now().value() / clock_period().value();
}

void microblaze::spend(uint64_t m) {
    milli_ += m;
    const uint64_t whole = milli_ / milli;
    milli_ %= milli;
    if (whole) {
        add_busy_cycles(whole);
        time_.advance(cycles(whole));
    }
}

void microblaze::advance_to(const sc_core::sc_time& t) {
    if (t > time_.now()) add_busy_cycles(cycles_in(t - time_.now()));
    time_.advance_to(t);
}

void microblaze::count(op o, uint64_t n, uint64_t m) {
    const auto i = static_cast<std::size_t>(o);
    *instr_[i] += n;
    instructions_ += n;
    class_milli_[i] += m * n;
    *op_cycles_[i] = class_milli_[i] / milli;
}

void microblaze::add_hazard(uint64_t m) {
    hazard_milli_ += m;
    hazard_stall_ = hazard_milli_ / milli;
}

void microblaze::loop(lnt::loop l, uint64_t trips) {
    const int stage = lnt::info(l).stage;
    if (!cfg_.runs_stage[std::size_t(stage - 1)])
        throw firmware_error(std::string(name()) + ": kernel loop " + lnt::info(l).name +
                             " belongs to S" + std::to_string(stage) +
                             ", which is not one of this PU's kernel stages");
    const loop_cost& cost = loops_[static_cast<std::size_t>(l)];
    charge(cost.mix, trips, stage_cost_[std::size_t(stage - 1)]);
    charge(cost.per_report, 1, stage_cost_[std::size_t(stage - 1)]);
}

void microblaze::charge(const op_mix& mix, uint64_t times) {
    charge(mix, times, cost_);
}

void microblaze::charge(const op_mix& mix, uint64_t times, const cost_table& cost) {
    spend(count_mix(mix, times, cost));
}

uint64_t microblaze::count_mix(const op_mix& mix, uint64_t times, const cost_table& cost) {
    uint64_t total = 0;
    for (std::size_t i = 0; i < op_count; ++i) {
        const uint64_t n = uint64_t{mix.n[i]} * times;
        if (!n) continue;
        count(static_cast<op>(i), n, cost[i]);
        total += n * cost[i];
    }
    if (cfg_.pipeline == 5)
        add_hazard(hazard_milli(uint64_t{mix[op::load]} * times, uint64_t{mix[op::mul]} * times));
    return total;
}

uint64_t microblaze::hazard_milli(uint64_t loads, uint64_t muls) const {
    // 5-stage only: load-use, and multiply-use where the hardware multiplier is.
    if (cfg_.pipeline != 5) return 0;
    return loads * load_use_milli_ + (cfg_.use_hw_mul ? muls * mul_use_milli_ : 0);
}

uint64_t microblaze::milli_of(const op_mix& mix) const {
    uint64_t total = 0;
    for (std::size_t i = 0; i < op_count; ++i) total += uint64_t{mix.n[i]} * cost_[i];
    return total;
}

microblaze::trip_time microblaze::trip_time_of(const op_mix& mix) const {
    const uint64_t m = milli_of(mix), whole = m / milli;
    return {whole, m % milli, cycles(whole), cycles(whole + 1)};
}

void microblaze::count_charge(const op_mix& mix, uint64_t times) {
    count_mix(mix, times, cost_);
}

void microblaze::count_fsl(op o, uint64_t n, uint64_t m, uint64_t stall) {
    const auto i = static_cast<std::size_t>(o);
    *instr_[i] += n;
    instructions_ += n;
    class_milli_[i] += m;
    *op_cycles_[i] = class_milli_[i] / milli;
    fsl_stall_ += stall;
    add_stall_cycles(stall);
}

void microblaze::settle(const sc_core::sc_time& now, uint64_t fraction, uint64_t busy) {
    milli_ = fraction;
    add_busy_cycles(busy);
    time_.advance_to(now);
}

void microblaze::charge(op o, uint64_t n) {
    // charge() of a one-class mix, without the loop over the classes (pu_ctx::flush charges
    // the counted loads and stores this way before every FSL access).
    if (!n) return;
    const uint64_t cost = cost_[static_cast<std::size_t>(o)];
    count(o, n, cost);
    if (o == op::load || o == op::mul)
        add_hazard(hazard_milli(o == op::load ? n : 0, o == op::mul ? n : 0));
    spend(n * cost);
}

void microblaze::charge_shift(unsigned amount, uint64_t n) {
    const uint64_t each =
        cfg_.use_barrel ? cost_[static_cast<std::size_t>(op::bshift)] : uint64_t{amount} * milli;
    count(op::bshift, n, each);
    spend(each * n);
}

void microblaze::charge_cycles(uint64_t n) {
    spend(n * milli);
}

void microblaze::access_lmb(tlm::tlm_command cmd, uint32_t addr, void* data, unsigned len) {
    if (addr % len)
        throw firmware_error(std::string(name()) + ": unaligned " + std::to_string(len * 8) +
                             "-bit LMB access at " + hex(addr));
    // DMI answers at once with the LMB's latency; the instruction's cost replaces it.
    lmb_port_.issue(cmd, addr, data, len, sc_core::sc_time_stamp());
    ++lmb_accesses_;
    const op o = cmd == tlm::TLM_READ_COMMAND ? op::load : op::store;
    const uint64_t m = cost_[static_cast<std::size_t>(o)] + lmb_extra_milli_;
    count(o, 1, m);
    if (o == op::load && cfg_.pipeline == 5) add_hazard(load_use_milli_);
    spend(m);
}

void microblaze::access_axi(tlm::tlm_command cmd, uint32_t addr, void* data, unsigned len) {
    if (addr % len)
        throw firmware_error(std::string(name()) + ": unaligned " + std::to_string(len * 8) +
                             "-bit M_AXI_DP access at " + hex(addr));
    const sc_core::sc_time start = time_.now();
    const sc_core::sc_time issue = start + cycles(cfg_.axi_issue_cycles);
    // One outstanding transaction: the instruction completes only with the response.
    const sc_core::sc_time response = dp_.issue(cmd, addr, data, len, issue);
    // The crossbar may have waited inside b_transport: resume from the absolute response time.
    time_.resume_at(response + cycles(cfg_.axi_response_cycles));
    const uint64_t took = cycles_in(time_.now() - start);
    add_busy_cycles(took); // waiting for the response is not idle time
    const bool read = cmd == tlm::TLM_READ_COMMAND;
    ++(read ? axi_reads_ : axi_writes_);
    axi_cycles_ += took;
    // The instruction's own cycle is not a stall.
    const uint64_t stall = took > 0 ? took - 1 : 0;
    axi_stall_ += stall;
    add_stall_cycles(stall);
    count(read ? op::load : op::store, 1, took * milli);
}

void microblaze::axi_read_block(uint32_t addr, void* dst, uint32_t bytes, unsigned width) {
    auto* out = static_cast<unsigned char*>(dst);
    for (uint32_t off = 0; off < bytes; off += width) {
        uint32_t v = 0;
        access_axi(tlm::TLM_READ_COMMAND, addr + off, &v, width);
        std::memcpy(out + off, &v, width);
        loop(firmware_loop::copy_element);
    }
}

void microblaze::axi_write_block(uint32_t addr, const void* src, uint32_t bytes, unsigned width) {
    const auto* in = static_cast<const unsigned char*>(src);
    for (uint32_t off = 0; off < bytes; off += width) {
        uint32_t v = 0;
        std::memcpy(&v, in + off, width);
        access_axi(tlm::TLM_WRITE_COMMAND, addr + off, &v, width);
        loop(firmware_loop::copy_element);
    }
}

void microblaze::axi_to_lmb(uint32_t axi_addr, uint32_t lmb_addr, uint32_t bytes, unsigned width) {
    for (uint32_t off = 0; off < bytes; off += width) {
        uint32_t v = 0;
        access_axi(tlm::TLM_READ_COMMAND, axi_addr + off, &v, width);
        access_lmb(tlm::TLM_WRITE_COMMAND, lmb_addr + off, &v, width);
        loop(firmware_loop::copy_element);
    }
}

void microblaze::lmb_to_axi(uint32_t lmb_addr, uint32_t axi_addr, uint32_t bytes, unsigned width) {
    for (uint32_t off = 0; off < bytes; off += width) {
        uint32_t v = 0;
        access_lmb(tlm::TLM_READ_COMMAND, lmb_addr + off, &v, width);
        access_axi(tlm::TLM_WRITE_COMMAND, axi_addr + off, &v, width);
        loop(firmware_loop::copy_element);
    }
}

uint32_t microblaze::poll32(uint32_t addr, uint32_t mask, uint32_t want) {
    for (;;) {
        const uint32_t v = axi_load32(addr);
        loop(firmware_loop::poll_round);
        if ((v & mask) == want) return v;
    }
}

fsl_link& microblaze::fsl_port(std::array<fsl_link*, 16>& ports, unsigned i, const char* kind) {
    if (i >= ports.size() || !ports[i])
        throw firmware_error(std::string(name()) + ": FSL " + kind + " port " + std::to_string(i) +
                             " is not connected");
    return *ports[i];
}

void microblaze::after_fsl(op o, const sc_core::sc_time& start, unsigned nominal_cycles) {
    const uint64_t took = cycles_of_(time_.now() - start);
    count_fsl(o, 1, took * milli, took > nominal_cycles ? took - nominal_cycles : 0);
    add_busy_cycles(took);
}

void microblaze::put(unsigned port, uint32_t data, bool control) {
    fsl_link& link = fsl_port(fsl_masters_, port, "master");
    const sc_core::sc_time start = time_.now();
    link.put({data, control}, time_);
    after_fsl(op::fsl_put, start, link.put_cycles());
}

void microblaze::put_stream(unsigned port, const uint32_t* words, std::size_t n,
                            const op_mix& per_trip) {
    fsl_link& link = fsl_port(fsl_masters_, port, "master");
    // The trip's instructions are counted once for all trips; their time goes before each put.
    count_mix(per_trip, n, cost_);
    if (!link.has_reader()) {
        const uint64_t body = milli_of(per_trip);
        for (std::size_t k = 0; k < n; ++k) {
            spend(body);
            put(port, words[k]);
        }
        return;
    }
    // The reader takes each word as it is put, so no put waits in simulation order: the loop
    // keeps its time itself and hands it to the timeline once, as a long charge would.
    const uint64_t put_cycles = link.put_cycles();
    const sc_core::sc_time put_time = cycles(put_cycles);
    sc_core::sc_time now = time_.now();
    uint64_t busy = 0, stall = 0, put_milli = 0;
    // The trip's instructions before a put, and the put's own cycles after it.
    const trip_time trip = trip_time_of(per_trip);
    uint64_t fraction = milli_;
    const auto before_put = [&] { trip.step(now, fraction, busy); };
    const auto after_put = [&](const sc_core::sc_time& start) {
        if (start != now) {
            const uint64_t waited = cycles_of_(start - now);
            stall += waited;
            put_milli += waited * milli;
        }
        put_milli += put_cycles * milli;
        now = start + put_time;
    };
    if (link.takes_bursts()) {
        // At most a FIFO's depth at once, the reader's FSM stepping through them in one loop.
        for (std::size_t k = 0; k < n;) {
            const std::size_t m = std::min<std::size_t>(n - k, link.depth());
            before_put();
            link.put_burst(words + k, m, now, [&](std::size_t j, const sc_core::sc_time& start) {
                after_put(start);
                if (j + 1 < m) before_put();
                return now;
            });
            k += m;
        }
    } else {
        for (std::size_t k = 0; k < n; ++k) {
            before_put();
            after_put(link.put_at({words[k], false}, now));
        }
    }
    count_fsl(op::fsl_put, n, put_milli, stall);
    settle(now, fraction, busy + n * put_cycles + stall);
}

fsl_word microblaze::get(unsigned port) {
    fsl_link& link = fsl_port(fsl_slaves_, port, "slave");
    const sc_core::sc_time start = time_.now();
    const fsl_word w = link.get(time_);
    after_fsl(op::fsl_get, start, link.get_cycles());
    return w;
}

bool microblaze::nput(unsigned port, uint32_t data, bool control) {
    fsl_link& link = fsl_port(fsl_masters_, port, "master");
    const sc_core::sc_time start = time_.now();
    const bool ok = link.nput({data, control}, time_);
    const uint64_t took = cycles_in(time_.now() - start);
    count(op::fsl_put, 1, took * milli);
    add_busy_cycles(took);
    return ok;
}

bool microblaze::nget(unsigned port, fsl_word& w) {
    fsl_link& link = fsl_port(fsl_slaves_, port, "slave");
    const sc_core::sc_time start = time_.now();
    const bool ok = link.nget(w, time_);
    const uint64_t took = cycles_in(time_.now() - start);
    count(op::fsl_get, 1, took * milli);
    add_busy_cycles(took);
    return ok;
}

void microblaze::waited(const sc_core::sc_time& from) {
    wait_cycles_ += cycles_in(time_.now() - from);
}

uint64_t microblaze::wait_interrupt() {
    time_.sync();
    end_cycles_ = cycle(); // a firmware that waits for work forever ends here, if nothing comes
    const sc_core::sc_time from = time_.now();
    const auto level = [&] { return irq.size() > 0 && irq->read(); };
    while (!irq_pending_ && !level()) {
        if (irq.size() > 0)
            sc_core::wait(irq_latched_event_ | irq->posedge_event());
        else
            sc_core::wait(irq_latched_event_);
    }
    irq_pending_ = false;
    ++irq_waits_;
    waited(from);
    charge_cycles(cfg_.irq_entry_cycles);
    return cycle();
}

void microblaze::wait_event(const sc_core::sc_event& e) {
    time_.sync();
    end_cycles_ = cycle();
    const sc_core::sc_time from = time_.now();
    sc_core::wait(e);
    waited(from);
}

uint64_t microblaze::begin_span(const std::string& span_name) {
    open_spans_.push_back({span_name, cycle(), 0});
    return open_spans_.back().start_cycle;
}

span_record microblaze::end_span() {
    if (open_spans_.empty())
        throw firmware_error(std::string(name()) + ": end_span without begin_span");
    span_record s = open_spans_.back();
    open_spans_.pop_back();
    s.end_cycle = cycle();
    ++spans_closed_;
    if (trace::enabled(trace::kind::stage))
        trace::global().add(trace::kind::stage, name(), s.name, cycles(s.start_cycle),
                            cycles(s.end_cycle));
    return s;
}

} // namespace lnt::models
