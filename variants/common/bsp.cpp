#include "variants/common/bsp.hpp"

#include "config/params.hpp"
#include "models/cdma/cdma.hpp"
#include "models/common/trace.hpp"
#include "models/mailbox/mailbox.hpp"
#include "variants/common/distribution_layout.hpp"

#include <algorithm>
#include <cstdio>

namespace lnt::variants {

using models::cdma;
using models::firmware_error;
using models::mailbox;

const local_region& pu_board::local(const std::string& name) const {
    const auto it = lmb.find(name);
    if (it == lmb.end())
        throw std::logic_error(std::string(pu.name()) + ": no local region " + name);
    return it->second;
}

const irq_source& pu_board::irq(const std::string& device) const {
    const auto it = irqs.find(device);
    if (it == irqs.end())
        throw std::logic_error(std::string(pu.name()) + ": no interrupt from " + device);
    return it->second;
}

unit_interrupts::unit_interrupts(const std::string& unit, const config::scope& s, unsigned inputs)
    : intc((unit + "_intc").c_str(), s.sub(unit + "_intc"), inputs) {}

void unit_interrupts::connect(const std::string& device, sc_core::sc_signal_in_if<bool>& line,
                              uint64_t ack_address, uint32_t ack_value, const std::string& what) {
    const unsigned input = unsigned(sources.size());
    if (input >= intc.inputs())
        throw std::logic_error(std::string(intc.name()) + ": more than " +
                               std::to_string(intc.inputs()) + " interrupt sources");
    intc.intr(input).bind(line);
    intc.name_input(input, device);
    sources[device] = {input, ack_address, ack_value, what};
}

void enable_interrupts(pu_board& board) {
    board.intc_base = uint32_t(board.map.base(board.intc));
    board.log.watch(board.pu.basename(), &board.waiting);
    const uint32_t base = board.intc_base;
    uint32_t used = 0;
    for (const auto& [device, src] : board.irqs) used |= 1u << src.input;
    board.pu.axi_store32(base + models::axi_intc::IER, used);
    board.pu.axi_store32(base + models::axi_intc::MER,
                         models::axi_intc::MER_ME | models::axi_intc::MER_HIE);
}

void sleep_on(pu_board& board, const irq_source& device, const std::string* what) {
    models::microblaze& pu = board.pu;
    board.waiting = what ? what : &device.what;
    pu.wait_interrupt(); // pays the entry
    board.waiting = nullptr;
    pu.loop(models::firmware_loop::irq_context);
    // As XIntc's handler: the pending inputs once (IPR), each cleared at its device, then all
    // acknowledged at once; an input that rises meanwhile keeps the output up and re-enters.
    const uint32_t base = board.intc_base;
    const uint32_t pending = pu.axi_load32(base + models::axi_intc::IPR);
    for (const auto& [name, src] : board.irqs) {
        if (!(pending >> src.input & 1)) {
            pu.loop(models::firmware_loop::irq_source_scan); // visited, not cleared
            continue;
        }
        pu.loop(models::firmware_loop::irq_dispatch);
        pu.axi_store32(uint32_t(src.ack_address), src.ack_value);
    }
    if (pending) pu.axi_store32(base + models::axi_intc::IAR, pending);
}

// ---- CDMA -------------------------------------------------------------------------------------

cdma_driver::cdma_driver(pu_board& board)
    : board_(board), base_(uint32_t(board.map.base("cdma"))), irq_(board.irq("cdma")) {
    board.pu.axi_store32(base_ + cdma::CDMACR, cdma::CR_IOC_IRQ_EN | cdma::CR_ERR_IRQ_EN);
}

uint64_t cdma_driver::copy(uint64_t src, uint64_t dst, uint32_t len) {
    wait_idle();
    board_.pu.axi_store32(base_ + cdma::SA, uint32_t(src));
    board_.pu.axi_store32(base_ + cdma::DA, uint32_t(dst));
    board_.pu.axi_store32(base_ + cdma::BTT, len);
    return ++submitted_;
}

void cdma_driver::wait_idle() {
    for (;;) {
        const uint32_t sr = board_.pu.axi_load32(base_ + cdma::CDMASR);
        if (sr & (cdma::SR_DMA_INT_ERR | cdma::SR_DMA_SLV_ERR | cdma::SR_DMA_DEC_ERR)) {
            char text[160];
            std::snprintf(text, sizeof text, "%s: the CDMA reported %s%s%s(CDMASR = 0x%08x)",
                          board_.pu.name(), sr & cdma::SR_DMA_INT_ERR ? "an internal error " : "",
                          sr & cdma::SR_DMA_SLV_ERR ? "a slave error " : "",
                          sr & cdma::SR_DMA_DEC_ERR ? "a decode error " : "", unsigned(sr));
            throw firmware_error(text);
        }
        if (sr & cdma::SR_IDLE) break;
        sleep_on(board_, irq_);
    }
    completed_ = submitted_;
}

// ---- Mailbox ----------------------------------------------------------------------------------

mailbox_end::mailbox_end(pu_board& board, int peer) : board_(board) {
    const auto it = board.mailbox_to.find(peer);
    if (it == board.mailbox_to.end())
        throw std::logic_error(std::string(board.pu.name()) + ": no mailbox to unit " +
                               std::to_string(peer));
    name_ = it->second;
    const unsigned side = board.mailbox_side.at(peer);
    base_ = board.map.base(name_ + ".s" + std::to_string(side));
    irq_ = &board.irq(name_);
    word_ = "a word in " + name_ + " (receive)";
    room_ = "room in " + name_ + " (send)";
    // Interrupt when a word arrives (RTA: level > 0) or room appears (STA: level <= depth-1).
    board.pu.axi_store32(uint32_t(base_ + mailbox::RIT), 0);
    board.pu.axi_store32(uint32_t(base_ + mailbox::SIT), board.mailbox_depth.at(name_) - 1);
    board.pu.axi_store32(uint32_t(base_ + mailbox::IE), mailbox::INT_RTA | mailbox::INT_STA);
}

void mailbox_end::send(uint32_t word) {
    const sc_core::sc_time start = board_.pu.now();
    for (;;) {
        if (!(board_.pu.axi_load32(uint32_t(base_ + mailbox::STATUS)) & mailbox::STATUS_FULL))
            break;
        sleep_on(board_, *irq_, &room_);
    }
    board_.pu.axi_store32(uint32_t(base_ + mailbox::WRITE), word);
    trace_word("send", word, start);
}

uint32_t mailbox_end::receive() {
    const sc_core::sc_time start = board_.pu.now();
    for (;;) {
        if (!(board_.pu.axi_load32(uint32_t(base_ + mailbox::STATUS)) & mailbox::STATUS_EMPTY))
            break;
        sleep_on(board_, *irq_, &word_);
    }
    const uint32_t word = board_.pu.axi_load32(uint32_t(base_ + mailbox::READ));
    trace_word("receive", word, start);
    return word;
}

uint32_t mailbox_end::expect(uint32_t tag) {
    const uint32_t w = receive();
    if ((w & distribution::tag_mask) != tag) {
        char text[200];
        std::snprintf(text, sizeof text, "%s: expected message %u on %s, got word 0x%08x",
                      board_.pu.name(), unsigned(tag >> 24), name_.c_str(), unsigned(w));
        throw firmware_error(text);
    }
    return w & ~distribution::tag_mask;
}

uint32_t mailbox_end::expect_buffer(uint32_t tag, uint32_t buffers) {
    const uint32_t w = expect(tag);
    if ((w & 0xff) >= buffers) {
        char text[200];
        std::snprintf(text, sizeof text, "%s: message %u on %s names buffer %u of %u (word 0x%08x)",
                      board_.pu.name(), unsigned(tag >> 24), name_.c_str(), unsigned(w & 0xff),
                      unsigned(buffers), unsigned(tag | w));
        throw firmware_error(text);
    }
    return w;
}

// A span on this end's track of the mailbox (`<mailbox>.<pu>`: the two ends' waits overlap,
// and spans on one track must nest): which word was sent or received, waiting included.
void mailbox_end::trace_word(const char* what, uint32_t word, const sc_core::sc_time& start) const {
    if (!models::trace::enabled(models::trace::kind::mailbox)) return;
    char text[48];
    std::snprintf(text, sizeof text, "%s %s 0x%08x", board_.pu.basename(), what, word);
    const std::string pu = board_.pu.name();
    models::trace::global().add(models::trace::kind::mailbox,
                                pu.substr(0, pu.rfind('.') + 1) + name_ + "." +
                                    board_.pu.basename(),
                                text, start, board_.pu.now());
}

// ---- Local memory layout ----------------------------------------------------------------------

uint64_t local_layout::data_bytes() const {
    uint64_t n = 0;
    for (const item& i : items) n += i.bytes;
    return n;
}

void local_layout::check(uint64_t lmb_bytes, const std::string& size_key) const {
    for (const item& i : items) {
        if (i.offset + i.bytes > lmb_bytes)
            throw config::error(size_key + " = " + std::to_string(lmb_bytes) + " cannot hold " +
                                i.name + " (" + std::to_string(i.bytes) + " bytes at offset " +
                                std::to_string(i.offset) + ")");
        for (const item& j : items)
            if (&i != &j && i.offset < j.offset + j.bytes && j.offset < i.offset + i.bytes)
                throw config::error(size_key + ": " + i.name + " (" + std::to_string(i.bytes) +
                                    " bytes) overlaps " + j.name + " in the local memory layout");
    }
    if (data_bytes() + code_bytes > lmb_bytes)
        throw config::error(size_key + " = " + std::to_string(lmb_bytes) + " cannot hold the " +
                            std::to_string(data_bytes()) + " bytes of data and the estimated " +
                            std::to_string(code_bytes) + " bytes of code");
}

void local_layout::check_and_report(models::microblaze& pu, const std::string& size_key) const {
    const uint64_t size = pu.lmb().size();
    check(size, size_key);
    pu.counter("lmb.data_bytes") = data_bytes();
    pu.counter("lmb.code_bytes_estimate") = code_bytes;
    pu.counter("lmb.free_bytes") = size - data_bytes() - code_bytes;
}

} // namespace lnt::variants
