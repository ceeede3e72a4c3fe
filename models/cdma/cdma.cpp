#include "models/cdma/cdma.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

namespace lnt::models {

cdma::cdma(const sc_core::sc_module_name& name, const config::scope& params)
    : component(name, params), regs_(std::string(this->name())), irq_raised_(counter("irq_raised")),
      register_accesses_(counter("register_accesses")), bursts_(counter("bursts")),
      bytes_copied_(counter("bytes_copied")) {
    m_axi.trace_channels_apart(); // the read and write channels overlap
    burst_beats_ = static_cast<unsigned>(params.get_int(
        "burst_beats", 16, 2, 256,
        "beats per burst (timing-facts: CDMA burst lengths 2-256, DataMover; 16 default)"));
    const int64_t width = params.get_int("data_width_bits", 32, 32, 1024,
                                         "memory-map data width (timing-facts: 32-bit AXI)");
    if (width % 8 != 0 || (width & (width - 1)) != 0)
        throw config::error(params.key("data_width_bits") + ": must be a power of two");
    data_bytes_ = static_cast<unsigned>(width / 8);
    setup_cycles_ = static_cast<uint64_t>(params.get_int(
        "setup_cycles", 8, 0, 1000,
        "cycles from the BTT write to the first read request (estimate: DataMover command "
        "processing)"));
    lite_cycles_ = static_cast<uint64_t>(
        params.get_int("lite_cycles", 2, 0, 100,
                       "register access time in the AXI-Lite slave (estimate; with the "
                       "crossbar this gives timing-facts' 6-9 cycles an access)"));

    regs_.add("CDMACR", CDMACR, 0x00010000).on_write([this](reg& r, uint32_t v) {
        if (v & CR_RESET) {
            abort_ = !idle();
            regs_.reset();
        } else {
            r.value = v;
        }
        update_irq();
    });
    regs_.add("CDMASR", CDMASR, 0x00010002).on_write([this](reg& r, uint32_t v) {
        r.value &= ~(v & (SR_IOC_IRQ | SR_ERR_IRQ));
        update_irq();
    });
    const auto address_reg = [this](reg& r, uint32_t v) {
        if (idle())
            r.value = v;
        else
            raise_error(SR_DMA_INT_ERR);
    };
    regs_.add("SA", SA).on_write(address_reg);
    regs_.add("DA", DA).on_write(address_reg);
    regs_.add("BTT", BTT).on_write([this](reg& r, uint32_t v) {
        auto& sr = sr_->value;
        const uint32_t errors = SR_DMA_INT_ERR | SR_DMA_SLV_ERR | SR_DMA_DEC_ERR;
        if (!idle() || (v & 0x03ffffff) == 0) {
            raise_error(SR_DMA_INT_ERR);
            return;
        }
        if (sr & errors) return; // halted until reset
        r.value = v & 0x03ffffff;
        sr &= ~SR_IDLE;
        start_.notify(access_time_ - sc_core::sc_time_stamp());
    });

    cr_ = &regs_["CDMACR"];
    sr_ = &regs_["CDMASR"];
    sa_ = &regs_["SA"];
    da_ = &regs_["DA"];
    btt_ = &regs_["BTT"];

    s_axi_lite.register_b_transport(this, &cdma::b_transport);
    s_axi_lite.register_transport_dbg(this, &cdma::transport_dbg);
    sc_core::sc_spawn([this] { engine(); }, "engine");
}

void cdma::b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
    access_time_ = sc_core::sc_time_stamp() + delay;
    regs_.access(trans, trans.get_address());
    delay += cycles(lite_cycles_);
    ++register_accesses_;
}

unsigned cdma::transport_dbg(tlm::tlm_generic_payload& trans) {
    return regs_.debug_read(trans); // a debug write must not start a transfer
}

void cdma::update_irq() {
    const uint32_t sr = sr_->value, cr = cr_->value;
    const bool level =
        ((sr & SR_IOC_IRQ) && (cr & CR_IOC_IRQ_EN)) || ((sr & SR_ERR_IRQ) && (cr & CR_ERR_IRQ_EN));
    if (level && !irq_level_) ++irq_raised_;
    irq_level_ = level;
    irq_.write(level);
}

void cdma::raise_error(uint32_t bit) {
    sr_->value |= bit | SR_ERR_IRQ;
    ++counter("errors");
    update_irq();
}

void cdma::plant_fault(uint64_t n, fault kind, unsigned bit, fault_report report) {
    if (bit > 7)
        throw std::invalid_argument(std::string(name()) + ": bit " + std::to_string(bit) +
                                    " of a byte");
    faults_.emplace(n, planted{kind, bit, std::move(report)});
}

void cdma::engine() {
    for (;;) {
        sc_core::wait(start_);
        abort_ = false;
        copy(sa_->value, da_->value, btt_->value);
    }
}

void cdma::copy(uint64_t src, uint64_t dst, uint64_t len) {
    timeline& tl = m_axi.time();
    const sc_core::sc_time begin = tl.now();
    const auto room = [](uint64_t a) { return 4096 - a % 4096; };
    // The data in flight, one buffer for the whole copy (reused across copies).
    staging_.resize(len);
    // Bursts in order, each fitting the burst length and no 4 KB page on either side.
    std::vector<burst>& plan = plan_;
    plan.clear();
    for (uint64_t off = 0; off < len;) {
        const uint64_t n =
            std::min({len - off, uint64_t{burst_bytes()}, room(src + off), room(dst + off)});
        plan.push_back({off, static_cast<unsigned>(n), {}});
        off += n;
    }

    sc_core::sc_time read_free = begin + cycles(setup_cycles_), write_free = read_free;
    uint32_t failed = 0;
    const auto transfer = [&](tlm::tlm_command cmd, burst& b, const sc_core::sc_time& at) {
        sc_core::sc_time end;
        const uint64_t addr = (cmd == tlm::TLM_READ_COMMAND ? src : dst) + b.offset;
        const auto status =
            m_axi.try_issue(cmd, addr, staging_.data() + b.offset, b.bytes, at, end);
        if (status != tlm::TLM_OK_RESPONSE)
            failed = status == tlm::TLM_ADDRESS_ERROR_RESPONSE ? SR_DMA_DEC_ERR : SR_DMA_SLV_ERR;
        return end;
    };
    const auto read = [&](size_t k) {
        plan[k].ready = read_free = transfer(tlm::TLM_READ_COMMAND, plan[k], read_free);
    };
    const uint64_t number = transfers_++;
    bool flip = false;
    unsigned flip_bit = 0;
    for (auto [it, last] = faults_.equal_range(number); it != last; ++it) {
        const planted& f = it->second;
        if (f.kind == fault::drop_last_burst && !plan.empty()) {
            plan.pop_back();
            f.report("transfer " + std::to_string(number) + " dropped its last burst", begin);
        } else if (f.kind == fault::flip_last_byte && len > 0) {
            flip = true, flip_bit = f.bit;
            f.report("transfer " + std::to_string(number) + " flipped bit " +
                         std::to_string(f.bit) + " of its last byte",
                     begin);
        }
    }
    if (!plan.empty()) read(0);
    for (size_t k = 0; k < plan.size() && !failed && !abort_; ++k) {
        if (k + 1 < plan.size()) read(k + 1); // read-ahead overlaps this burst's write
        if (failed) break;
        if (flip && k + 1 == plan.size()) staging_[len - 1] ^= uint8_t(1u << flip_bit);
        write_free = transfer(tlm::TLM_WRITE_COMMAND, plan[k], std::max(plan[k].ready, write_free));
        ++bursts_;
    }
    const sc_core::sc_time end = std::max(read_free, write_free);
    tl.resume_at(end);
    tl.sync();

    add_busy_cycles(cycles_in(end - begin));
    bytes_copied_ += failed ? 0 : len;
    if (trace::enabled(trace::kind::copy))
        trace::global().add(trace::kind::copy, name(), "copy", begin, end,
                            {{"src", hex(src)}, {"dst", hex(dst)}, {"len", std::to_string(len)}});
    if (abort_) return; // reset during the transfer: registers already at reset values
    auto& sr = sr_->value;
    if (failed)
        raise_error(failed);
    else
        sr |= SR_IOC_IRQ;
    sr |= SR_IDLE;
    update_irq();
    done_.notify();
}

} // namespace lnt::models
