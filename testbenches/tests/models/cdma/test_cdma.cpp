// AXI CDMA simple mode: data, completion time from the parameters, throughput, errors, IRQ.
#include "models/axi/axi_interconnect.hpp"
#include "models/cdma/cdma.hpp"
#include "models/common/initiator.hpp"
#include "models/memory/bram.hpp"

#include "testbenches/tests/models/common/tlm_helpers.hpp"
#include <functional>

#include <gtest/gtest.h>
#include <memory>

using namespace lnt;
using namespace lnt::models;
using sc_core::sc_time;

namespace {

class cpu : public test::programmed_master<cpu> {
  public:
    using programmed_master::programmed_master;
    uint32_t rd(uint64_t a) { return port.read32(a); }
    void wr(uint64_t a, uint32_t v) { port.write32(a, v); }
};

constexpr uint64_t regs = 0x4400'0000, src = 0x4000'0000, dst = 0x4200'0000;

// cpu and CDMA as masters; CDMA registers, source BRAM and destination BRAM as slaves.
struct bench {
    config::registry reg;
    std::unique_ptr<axi_interconnect> xbar;
    std::unique_ptr<cdma> dma;
    std::unique_ptr<cpu> cpu0;
    std::unique_ptr<axi_bram> a, b;

    explicit bench(unsigned burst_beats = 16, const std::string& prefix = "") {
        reg.set(prefix + "dma.burst_beats", std::to_string(burst_beats), "test");
        const auto sc = [&](const std::string& n) { return config::scope(reg, prefix + n); };
        xbar = std::make_unique<axi_interconnect>((prefix + "xbar").c_str(), sc("xbar"), 2, 3);
        dma = std::make_unique<cdma>((prefix + "dma").c_str(), sc("dma"));
        cpu0 = std::make_unique<cpu>((prefix + "cpu").c_str(), sc("cpu"));
        a = std::make_unique<axi_bram>((prefix + "a").c_str(), sc("a"));
        b = std::make_unique<axi_bram>((prefix + "b").c_str(), sc("b"));
        cpu0->port.socket.bind(xbar->master_port(0));
        dma->m_axi.socket.bind(xbar->master_port(1));
        xbar->slave_port(0).bind(dma->s_axi_lite);
        xbar->slave_port(1).bind(a->socket());
        xbar->slave_port(2).bind(b->socket());
        xbar->map(0, regs, 0x1000, "cdma");
        xbar->map(1, src, a->size(), "a");
        xbar->map(2, dst, b->size(), "b");
    }

    // Cycles a copy of `len` bytes takes from the BTT write reaching the CDMA to the last
    // write response, computed from the parameters like the engine schedules it: burst k+1
    // is read while burst k is written; a write waits for its data and the previous write.
    uint64_t expected_copy_cycles(uint64_t len) const {
        const auto& x = xbar->timing();
        const unsigned bytes = dma->burst_bytes();
        uint64_t read_free =
            dma->params().reg().get_int(dma->params().key("setup_cycles"), 8, 0, 1000, "");
        uint64_t write_free = read_free;
        for (uint64_t off = 0; off < len; off += bytes) {
            const unsigned n = static_cast<unsigned>(std::min<uint64_t>(bytes, len - off));
            const uint64_t ready = read_free + x.addr_cycles + a->timing().cycles(n) + x.r_cycles;
            read_free = ready;
            write_free = std::max(ready, write_free) + x.addr_cycles + x.w_cycles +
                         b->timing().cycles(n) + x.b_cycles;
        }
        return std::max(read_free, write_free);
    }
};

// Programs a copy; returns the time the BTT write reached the CDMA (after the crossbar's
// AW + W forwarding).
sc_time start_copy(bench& s, cpu& c, uint64_t from, uint64_t to, uint32_t len, uint32_t cr) {
    c.wr(regs + cdma::CDMACR, cr);
    c.wr(regs + cdma::SA, static_cast<uint32_t>(from));
    c.wr(regs + cdma::DA, static_cast<uint32_t>(to));
    const sc_time before = c.port.time().now();
    c.wr(regs + cdma::BTT, len);
    return before + s.xbar->cycles(s.xbar->timing().addr_cycles + s.xbar->timing().w_cycles);
}

} // namespace

TEST(cdma, copies_4kb_in_the_expected_cycles_with_interrupt) {
    bench s;
    std::vector<uint8_t> pattern(4096);
    for (size_t i = 0; i < pattern.size(); ++i) pattern[i] = static_cast<uint8_t>(i * 7 + 3);
    s.a->poke(0x100, pattern.data(), pattern.size());
    sc_time started, irq_at;
    uint32_t sr_busy = 0, sr_done = 0, sr_cleared = 0;
    s.cpu0->program = [&](cpu& c) {
        started = start_copy(s, c, src + 0x100, dst + 0x40, 4096, cdma::CR_IOC_IRQ_EN);
        sr_busy = c.rd(regs + cdma::CDMASR);
        c.port.time().sync();
        sc_core::wait(s.dma->irq().posedge_event());
        irq_at = sc_core::sc_time_stamp();
        sr_done = c.rd(regs + cdma::CDMASR);
        c.wr(regs + cdma::CDMASR, cdma::SR_IOC_IRQ); // write 1 to clear
        sr_cleared = c.rd(regs + cdma::CDMASR);
        EXPECT_FALSE(s.dma->irq().read());
    };
    sc_core::sc_start();
    std::vector<uint8_t> out(4096);
    s.b->peek(0x40, out.data(), out.size());
    EXPECT_EQ(out, pattern);
    EXPECT_EQ(sr_busy & cdma::SR_IDLE, 0u);
    EXPECT_EQ(sr_done & (cdma::SR_IDLE | cdma::SR_IOC_IRQ), cdma::SR_IDLE | cdma::SR_IOC_IRQ);
    EXPECT_EQ(sr_cleared & cdma::SR_IOC_IRQ, 0u);
    const uint64_t expected = s.expected_copy_cycles(4096);
    EXPECT_EQ(irq_at - started, s.dma->cycles(expected));
    EXPECT_EQ(s.dma->stat("bursts"), 4096u / s.dma->burst_bytes());
    // Throughput: 4096 bytes at 4 bytes a cycle would take 1024 cycles. With 16-beat bursts,
    // each write pays AW + W + BRAM latency + B around its 16 beats, which lands near PG034's
    // ~70 % (timing-facts) without any efficiency figure in the model.
    const double efficiency = 1024.0 / static_cast<double>(expected);
    EXPECT_GT(efficiency, 0.65);
    EXPECT_LT(efficiency, 0.80);
    RecordProperty("efficiency_burst16", std::to_string(efficiency));
}

TEST(cdma, longer_bursts_are_more_efficient) {
    bench s16(16, "p16_"), s64(64, "p64_");
    sc_time start16, end16, start64, end64;
    const auto run = [](bench& s, sc_time& start, sc_time& end) {
        s.cpu0->program = [&](cpu& c) {
            start = start_copy(s, c, src, dst, 8192, 0);
            while (!(c.rd(regs + cdma::CDMASR) & cdma::SR_IDLE))
                c.port.time().advance(c.cycles(10));
            end = c.port.time().now();
        };
    };
    run(s16, start16, end16);
    run(s64, start64, end64);
    sc_core::sc_start();
    const double e16 = 2048.0 / static_cast<double>(s16.expected_copy_cycles(8192));
    const double e64 = 2048.0 / static_cast<double>(s64.expected_copy_cycles(8192));
    EXPECT_GT(e64, e16 + 0.1);
    // PG034 reaches 99 % at burst 64; the model stays near 90 % as it keeps one write in
    // flight (README: approximations).
    EXPECT_GT(e64, 0.85);
    // Polling sees completion no earlier than the engine's end.
    EXPECT_GE(end16 - start16, s16.dma->cycles(s16.expected_copy_cycles(8192)));
    EXPECT_GE(end64 - start64, s64.dma->cycles(s64.expected_copy_cycles(8192)));
}

TEST(cdma, programming_while_busy_is_an_internal_error) {
    bench s;
    uint32_t sr = 0;
    s.cpu0->program = [&](cpu& c) {
        start_copy(s, c, src, dst, 4096, cdma::CR_ERR_IRQ_EN);
        c.wr(regs + cdma::BTT, 64); // still busy
        sr = c.rd(regs + cdma::CDMASR);
        EXPECT_TRUE(s.dma->irq().read());
    };
    sc_core::sc_start();
    EXPECT_NE(sr & cdma::SR_DMA_INT_ERR, 0u);
    EXPECT_NE(sr & cdma::SR_ERR_IRQ, 0u);
    EXPECT_EQ(sr & cdma::SR_IDLE, 0u);
    EXPECT_EQ(s.dma->stat("bytes_copied"), 4096u); // the running transfer finishes
}

TEST(cdma, zero_btt_is_an_internal_error_until_reset) {
    bench s;
    uint32_t sr_err = 0, sr_refused = 0, sr_reset = 0;
    s.cpu0->program = [&](cpu& c) {
        start_copy(s, c, src, dst, 0, 0);
        sr_err = c.rd(regs + cdma::CDMASR);
        c.wr(regs + cdma::BTT, 64); // refused while the error stands
        sr_refused = c.rd(regs + cdma::CDMASR);
        c.wr(regs + cdma::CDMACR, cdma::CR_RESET);
        sr_reset = c.rd(regs + cdma::CDMASR);
        start_copy(s, c, src, dst, 64, 0);
        while (!(c.rd(regs + cdma::CDMASR) & cdma::SR_IDLE)) c.port.time().advance(c.cycles(10));
    };
    sc_core::sc_start();
    EXPECT_EQ(sr_err & (cdma::SR_DMA_INT_ERR | cdma::SR_IDLE | cdma::SR_ERR_IRQ),
              cdma::SR_DMA_INT_ERR | cdma::SR_IDLE | cdma::SR_ERR_IRQ);
    EXPECT_NE(sr_refused & cdma::SR_IDLE, 0u); // nothing started
    EXPECT_EQ(sr_reset, 0x00010002u);          // reset value: idle, no errors
    EXPECT_EQ(s.dma->stat("bytes_copied"), 64u);
    EXPECT_FALSE(s.dma->irq().read()); // Err_IrqEn was never set
}

TEST(cdma, unmapped_source_is_a_decode_error) {
    bench s;
    uint32_t sr = 0;
    s.cpu0->program = [&](cpu& c) {
        start_copy(s, c, 0x1000'0000, dst, 256, cdma::CR_ERR_IRQ_EN);
        c.port.time().sync();
        sc_core::wait(s.dma->done_event());
        sr = c.rd(regs + cdma::CDMASR);
    };
    sc_core::sc_start();
    EXPECT_NE(sr & cdma::SR_DMA_DEC_ERR, 0u);
    EXPECT_NE(sr & cdma::SR_IDLE, 0u);
    EXPECT_TRUE(s.dma->irq().read());
    EXPECT_EQ(s.dma->stat("bytes_copied"), 0u);
}

// The interrupt output is exactly (IOC_Irq & IOC_IrqEn) | (Err_Irq & Err_IrqEn): a completion
// or an error without its enable sets the SR bit only; enabling afterwards raises the line,
// W1C or disabling drops it. Each rise is counted.
TEST(cdma, interrupt_line_follows_status_bits_and_enables) {
    bench s;
    std::vector<std::pair<uint32_t, bool>> steps; // SR and the line after each step
    s.cpu0->program = [&](cpu& c) {
        const auto step = [&] {
            c.port.time().sync();
            sc_core::wait(sc_core::SC_ZERO_TIME); // the line updates a delta after the write
            steps.emplace_back(c.rd(regs + cdma::CDMASR) & (cdma::SR_IOC_IRQ | cdma::SR_ERR_IRQ),
                               s.dma->irq().read());
        };
        start_copy(s, c, src, dst, 64, 0); // no enables
        c.port.time().sync();
        sc_core::wait(s.dma->done_event());
        step(); // IOC set, line low
        c.wr(regs + cdma::CDMACR, cdma::CR_IOC_IRQ_EN);
        step(); // enabled: line high
        c.wr(regs + cdma::CDMASR, cdma::SR_IOC_IRQ);
        step(); // W1C: low
        c.wr(regs + cdma::CDMACR, cdma::CR_ERR_IRQ_EN);
        c.wr(regs + cdma::BTT, 0); // DMAIntErr
        step();                    // Err_Irq with its enable: high
        c.wr(regs + cdma::CDMACR, 0);
        step(); // disabled: low, bit kept
        c.wr(regs + cdma::CDMACR, cdma::CR_ERR_IRQ_EN);
        step(); // re-enabled: high
        c.wr(regs + cdma::CDMASR, cdma::SR_ERR_IRQ);
        step(); // W1C: low
    };
    sc_core::sc_start();
    const uint32_t ioc = cdma::SR_IOC_IRQ, err = cdma::SR_ERR_IRQ;
    const std::vector<std::pair<uint32_t, bool>> want = {
        {ioc, false}, {ioc, true}, {0, false}, {err, true}, {err, false}, {err, true}, {0, false}};
    EXPECT_EQ(steps, want);
    EXPECT_EQ(s.dma->stat("irq_raised"), 3u);
}
