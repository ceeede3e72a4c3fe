#include "models/mailbox/mailbox.hpp"

#include <cstdio>

namespace lnt::models {
namespace {
std::string hex32(uint32_t v) {
    char b[12];
    std::snprintf(b, sizeof b, "%08x", unsigned(v));
    return b;
}
} // namespace

mailbox::mailbox(const sc_core::sc_module_name& name, const config::scope& params)
    : component(name, params) {
    depth_ = static_cast<unsigned>(params.get_int(
        "depth", 16, 1, 8192, "FIFO depth in words (timing-facts: Mailbox FIFO depth 16)"));
    lite_cycles_ = static_cast<uint64_t>(params.get_int(
        "lite_cycles", 2, 0, 100,
        "register access time in the AXI-Lite slave (estimate; with the crossbar this gives "
        "timing-facts' 6-9 cycles an access)"));
    // Listed in components.csv even when they stay 0.
    for (const char* c : {"words", "write_full_errors", "read_empty_errors"}) counter(c);
    words_ = &counter("words");
    for (unsigned i = 0; i < 2; ++i) {
        const std::string side = "s" + std::to_string(i);
        auto& bank =
            *(regs_[i] = std::make_unique<register_bank>(std::string(this->name()) + "." + side));
        std::deque<uint32_t>& send = fifo_[i];
        std::deque<uint32_t>& receive = fifo_[1 - i];
        bank.add("WRITE", WRITE, 0, reg::access::write_only)
            .on_write([this, i, &send, &bank](reg&, uint32_t v) {
                if (send.size() >= depth_) {
                    bank["ERROR"].value |= ERROR_FULL;
                    bank["IS"].value |= INT_ERR;
                    ++counter("write_full_errors");
                } else {
                    const auto fault = faults_.find(words_written_++);
                    if (fault != faults_.end()) {
                        fault->second("word " + std::to_string(fault->first) + " (0x" + hex32(v) +
                                          ") arrives incremented",
                                      sc_core::sc_time_stamp());
                        ++v;
                    }
                    send.push_back(v);
                    uint64_t& high = *max_level_[i];
                    if (send.size() > high) high = send.size();
                    data_[1 - i].notify(sc_core::SC_ZERO_TIME);
                    ++*words_;
                }
                update_both();
            });
        bank.add("READ", READ, 0, reg::access::read_only)
            .on_read([this, i, &receive, &bank](reg&) -> uint32_t {
                if (receive.empty()) {
                    bank["ERROR"].value |= ERROR_EMPTY;
                    bank["IS"].value |= INT_ERR;
                    ++counter("read_empty_errors");
                    update_both();
                    return 0;
                }
                const uint32_t v = receive.front();
                receive.pop_front();
                space_[1 - i].notify(sc_core::SC_ZERO_TIME);
                update_both();
                return v;
            });
        bank.add("STATUS", STATUS, 0, reg::access::read_only).on_read([this, i](reg&) {
            return status(i);
        });
        bank.add("ERROR", ERROR, 0, reg::access::read_only).on_read([](reg& r) {
            const uint32_t v = r.value;
            r.value = 0;
            return v;
        });
        const auto threshold = [this](reg& r, uint32_t v) {
            r.value = v;
            update_both();
        };
        bank.add("SIT", SIT).on_write(threshold);
        bank.add("RIT", RIT).on_write(threshold);
        bank.add("IS", IS).on_write([this](reg& r, uint32_t v) {
            r.value &= ~v;
            update_both();
        });
        bank.add("IE", IE).on_write([this](reg& r, uint32_t v) {
            r.value = v & (INT_STA | INT_RTA | INT_ERR);
            update_both();
        });
        bank.add("IP", IP, 0, reg::access::read_only).on_read([&bank](reg&) {
            return bank["IS"].value & bank["IE"].value;
        });

        sockets_[i] = std::make_unique<socket_type>(side.c_str());
        sockets_[i]->register_b_transport(this, &mailbox::b_transport, static_cast<int>(i));
        irq_[i] = std::make_unique<sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>>(
            (side + "_irq").c_str());
        irq_raised_[i] = &counter(side + ".irq_raised");
        max_level_[i] = &counter(side + "_to_s" + std::to_string(1 - i) + ".max_level");
        last_status_[i] = status(i);
    }
}

uint32_t mailbox::status(unsigned i) const {
    const size_t sent = fifo_[i].size(), received = fifo_[1 - i].size();
    uint32_t s = 0;
    if (received == 0) s |= STATUS_EMPTY;
    if (sent >= depth_) s |= STATUS_FULL;
    if (sent <= (*regs_[i])["SIT"].value) s |= STATUS_STA;
    if (received > (*regs_[i])["RIT"].value) s |= STATUS_RTA;
    return s;
}

void mailbox::update(unsigned i) {
    register_bank& bank = *regs_[i];
    const uint32_t now = status(i), rising = now & ~last_status_[i];
    last_status_[i] = now;
    if (rising & STATUS_STA) bank["IS"].value |= INT_STA;
    if (rising & STATUS_RTA) bank["IS"].value |= INT_RTA;
    const bool level = (bank["IS"].value & bank["IE"].value) != 0;
    if (level && !irq_level_[i]) ++*irq_raised_[i];
    irq_level_[i] = level;
    irq_[i]->write(level);
}

void mailbox::b_transport(int side, tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
    regs_[side]->access(trans, trans.get_address());
    delay += cycles(lite_cycles_);
    count_transaction(trans.get_data_length());
}

} // namespace lnt::models
