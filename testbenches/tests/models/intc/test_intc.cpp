// AXI interrupt controller (PG099): the register set, level and edge inputs, master and
// hardware enables, the output's latency, and a CDMA completion reaching a master through it.
#include "models/axi/axi_interconnect.hpp"
#include "models/cdma/cdma.hpp"
#include "models/common/initiator.hpp"
#include "models/intc/axi_intc.hpp"
#include "models/memory/bram.hpp"
#include "testbenches/tests/models/common/tlm_helpers.hpp"

#include <functional>
#include <gtest/gtest.h>
#include <memory>

using namespace lnt;
using namespace lnt::models;
using sc_core::sc_time;
using test::call;
using test::ns;

namespace {
uint32_t rd(axi_intc& c, uint32_t r) {
    uint32_t v = 0xdeadbeef;
    const auto res = call(c.s_axi_lite, tlm::TLM_READ_COMMAND, r, &v, 4);
    EXPECT_EQ(res.status, tlm::TLM_OK_RESPONSE) << res.message;
    return v;
}
void wr(axi_intc& c, uint32_t r, uint32_t v) {
    const auto res = call(c.s_axi_lite, tlm::TLM_WRITE_COMMAND, r, &v, 4);
    EXPECT_EQ(res.status, tlm::TLM_OK_RESPONSE) << res.message;
}

// Every change of the controller's output, with its time.
struct output_log {
    std::vector<std::pair<sc_time, bool>> changes;
    explicit output_log(axi_intc& c) {
        sc_core::sc_spawn_options o;
        o.spawn_method();
        o.dont_initialize();
        o.set_sensitivity(&c.irq().value_changed_event());
        sc_core::sc_spawn(
            [this, &c] { changes.emplace_back(sc_core::sc_time_stamp(), c.irq().read()); },
            "irq_log", &o);
    }
};

void at(const sc_time& t) {
    sc_core::wait(t - sc_core::sc_time_stamp());
}

// A master wired straight to the controller's registers; each access starts at SystemC time
// and the thread waits out its lite_cycles, so times in the tests are the schedule's.
class driver : public component {
  public:
    initiator_port port{"port", *this};
    driver(const sc_core::sc_module_name& n, const config::scope& s, axi_intc& c)
        : component(n, s) {
        port.socket.bind(c.s_axi_lite);
    }
    uint32_t rd(uint32_t r) {
        const uint32_t v = port.read32(r);
        port.time().sync();
        return v;
    }
    void wr(uint32_t r, uint32_t v) {
        port.write32(r, v);
        port.time().sync();
    }
};
} // namespace

TEST(intc, registers_follow_pg099_and_answer_in_lite_cycles) {
    config::registry reg;
    axi_intc c("intc", config::scope(reg, "intc"), 4);
    uint32_t v = 0;
    auto r = call(c.s_axi_lite, tlm::TLM_READ_COMMAND, axi_intc::MER, &v, 4, ns(50));
    EXPECT_EQ(r.delay, ns(50) + c.cycles(2)); // lite_cycles 2 at 100 MHz
    EXPECT_EQ(r.delay, ns(70));
    EXPECT_EQ(v, 0u);
    EXPECT_EQ(rd(c, axi_intc::IVR), axi_intc::IVR_NONE);

    wr(c, axi_intc::ISR, 0b1010 | 0x10); // software interrupts (HIE clear); bit 4 does not exist
    EXPECT_EQ(rd(c, axi_intc::ISR), 0b1010u);
    EXPECT_EQ(rd(c, axi_intc::IPR), 0u); // nothing enabled
    wr(c, axi_intc::SIE, 0b0010);
    EXPECT_EQ(rd(c, axi_intc::IER), 0b0010u);
    EXPECT_EQ(rd(c, axi_intc::IPR), 0b0010u);
    EXPECT_EQ(rd(c, axi_intc::IVR), 1u);
    wr(c, axi_intc::SIE, 0b1000);
    EXPECT_EQ(rd(c, axi_intc::IVR), 1u); // bit 0 side has the priority
    wr(c, axi_intc::CIE, 0b0010);
    EXPECT_EQ(rd(c, axi_intc::IER), 0b1000u);
    EXPECT_EQ(rd(c, axi_intc::IVR), 3u);
    wr(c, axi_intc::IAR, 0b1000);
    EXPECT_EQ(rd(c, axi_intc::ISR), 0b0010u);
    EXPECT_EQ(rd(c, axi_intc::IVR), axi_intc::IVR_NONE);
    EXPECT_EQ(rd(c, axi_intc::IAR), 0u); // write-only

    wr(c, axi_intc::MER, axi_intc::MER_ME | axi_intc::MER_HIE);
    wr(c, axi_intc::MER, 0);
    EXPECT_EQ(rd(c, axi_intc::MER), axi_intc::MER_HIE); // HIE stays until reset
    wr(c, axi_intc::ISR, 0b0100);                       // ignored once HIE is set
    EXPECT_EQ(rd(c, axi_intc::ISR), 0b0010u);
    uint32_t w = 1;
    EXPECT_EQ(call(c.s_axi_lite, tlm::TLM_WRITE_COMMAND, axi_intc::IPR, &w, 4).status,
              tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(call(c.s_axi_lite, tlm::TLM_READ_COMMAND, 0x20, &w, 4).status,
              tlm::TLM_ADDRESS_ERROR_RESPONSE); // no fast-interrupt registers
    EXPECT_EQ(c.stat("in1.raised"), 1u);
    EXPECT_EQ(c.stat("in3.raised"), 1u);
    EXPECT_EQ(c.stat("in3.acknowledged"), 1u);
    EXPECT_THROW(axi_intc("too_many", config::scope(reg, "x"), 33), std::logic_error);
}

// A level input: the output rises irq_latency_cycles after the input; acknowledging while the
// source still drives it sets ISR again (raised twice); the output falls after the source is
// cleared and the controller acknowledged.
TEST(intc, level_input_holds_the_output_until_cleared_at_source_and_acknowledged) {
    config::registry reg;
    axi_intc c("intc", config::scope(reg, "intc"), 2);
    c.name_input(0, "dma");
    sc_core::sc_signal<bool> src("src");
    c.intr(0).bind(src);
    output_log log(c);
    driver d("cpu", config::scope(reg, "cpu"), c);
    uint32_t ipr_after_early_ack = 0;
    sc_core::sc_spawn([&] {
        d.wr(axi_intc::IER, 1);
        d.wr(axi_intc::MER, axi_intc::MER_ME | axi_intc::MER_HIE);
        at(ns(100));
        src.write(true);
        at(ns(200));
        d.wr(axi_intc::IAR, 1); // source still high
        ipr_after_early_ack = d.rd(axi_intc::IPR);
        at(ns(300));
        src.write(false);
        sc_core::wait(sc_core::SC_ZERO_TIME); // the source's line drops a delta later
        d.wr(axi_intc::IAR, 1);               // issued at 300 ns
    });
    sc_core::sc_start();
    const sc_time latency = c.cycles(2);
    ASSERT_EQ(log.changes.size(), 2u);
    EXPECT_EQ(log.changes[0], std::make_pair(ns(100) + latency, true));
    EXPECT_EQ(log.changes[1], std::make_pair(ns(300) + latency, false));
    EXPECT_EQ(ipr_after_early_ack, 1u);
    EXPECT_EQ(c.stat("dma.raised"), 2u);
    EXPECT_EQ(c.stat("dma.acknowledged"), 2u);
    EXPECT_EQ(c.stat("in1.raised"), 0u); // unbound input: listed, never raised
    EXPECT_EQ(c.stat("irq_assertions"), 1u);
}

// Input 0 rising edge, input 1 falling edge, input 2 level active low.
TEST(intc, edge_inputs_latch_pulses_and_level_polarity_is_configurable) {
    config::registry reg;
    reg.set("intc.kind_of_intr", "3", "test");
    reg.set("intc.kind_of_edge", "1", "test");
    reg.set("intc.kind_of_lvl", "3", "test");
    reg.set("intc.irq_latency_cycles", "1", "test");
    axi_intc c("intc", config::scope(reg, "intc"), 3);
    sc_core::sc_signal<bool> s0("s0"), s1("s1"), s2("s2", true);
    c.intr(0).bind(s0);
    c.intr(1).bind(s1);
    c.intr(2).bind(s2);
    output_log log(c);
    driver d("cpu", config::scope(reg, "cpu"), c);
    std::vector<uint32_t> isr, ivr;
    sc_time last_ack;
    sc_core::sc_spawn([&] {
        d.wr(axi_intc::IER, 7);
        d.wr(axi_intc::MER, axi_intc::MER_ME | axi_intc::MER_HIE);
        at(ns(100));
        isr.push_back(d.rd(axi_intc::ISR)); // s2 high = inactive
        at(ns(200));
        s0.write(true);
        at(ns(300));
        s0.write(false);
        s1.write(true); // a rising edge on a falling-edge input
        at(ns(400));
        isr.push_back(d.rd(axi_intc::ISR)); // the pulse on s0 stays latched
        s1.write(false);
        at(ns(500));
        isr.push_back(d.rd(axi_intc::ISR));
        s2.write(false);
        at(ns(600));
        isr.push_back(d.rd(axi_intc::ISR));
        ivr.push_back(d.rd(axi_intc::IVR));
        d.wr(axi_intc::IAR, 1);
        ivr.push_back(d.rd(axi_intc::IVR));
        d.wr(axi_intc::IAR, 2);
        ivr.push_back(d.rd(axi_intc::IVR));
        d.wr(axi_intc::IAR, 4); // s2 still low: set again
        ivr.push_back(d.rd(axi_intc::IVR));
        s2.write(true);
        sc_core::wait(sc_core::SC_ZERO_TIME);
        last_ack = sc_core::sc_time_stamp();
        d.wr(axi_intc::IAR, 4);
        ivr.push_back(d.rd(axi_intc::IVR));
    });
    sc_core::sc_start();
    EXPECT_EQ(isr, (std::vector<uint32_t>{0, 1, 3, 7}));
    EXPECT_EQ(ivr, (std::vector<uint32_t>{0, 1, 2, 2, axi_intc::IVR_NONE}));
    ASSERT_EQ(log.changes.size(), 2u);
    EXPECT_EQ(log.changes[0], std::make_pair(ns(200) + c.cycles(1), true));
    EXPECT_EQ(log.changes[1], std::make_pair(last_ack + c.cycles(1), false));
    EXPECT_EQ(c.stat("in0.raised"), 1u);
    EXPECT_EQ(c.stat("in2.raised"), 2u);
}

// Before HIE the input is ignored; HIE alone latches it but ME keeps the output low; ME
// raises it irq_latency_cycles after the MER write.
TEST(intc, hardware_and_master_enables_gate_inputs_and_output) {
    config::registry reg;
    axi_intc c("intc", config::scope(reg, "intc"), 1);
    sc_core::sc_signal<bool> src("src", true);
    c.intr(0).bind(src);
    output_log log(c);
    driver d("cpu", config::scope(reg, "cpu"), c);
    std::vector<uint32_t> isr;
    sc_core::sc_spawn([&] {
        d.wr(axi_intc::IER, 1);
        isr.push_back(d.rd(axi_intc::ISR));
        d.wr(axi_intc::MER, axi_intc::MER_HIE);
        isr.push_back(d.rd(axi_intc::ISR));
        at(ns(100));
        d.wr(axi_intc::MER, axi_intc::MER_ME | axi_intc::MER_HIE);
    });
    sc_core::sc_start();
    EXPECT_EQ(isr, (std::vector<uint32_t>{0, 1}));
    ASSERT_EQ(log.changes.size(), 1u);
    EXPECT_EQ(log.changes[0], std::make_pair(ns(100) + c.cycles(2), true));
}

namespace {
class cpu : public test::programmed_master<cpu> {
  public:
    using programmed_master::programmed_master;
};
} // namespace

// The CDMA's IOC interrupt (enabled in CDMACR) drives input 0; a master sleeping on the
// controller's output wakes irq_latency_cycles after the CDMA's line rises, acknowledges the
// CDMA (W1C) and then the controller, and the output falls.
TEST(intc, cdma_completion_wakes_a_master_through_the_controller) {
    constexpr uint64_t intc_at = 0x4100'0000, dma_at = 0x4400'0000, a_at = 0x4000'0000,
                       b_at = 0x4200'0000;
    config::registry reg;
    axi_interconnect xbar("xbar", config::scope(reg, "xbar"), 2, 4);
    cdma dma("dma", config::scope(reg, "dma"));
    axi_intc intc("intc", config::scope(reg, "intc"), 1);
    axi_bram a("a", config::scope(reg, "a")), b("b", config::scope(reg, "b"));
    cpu c("cpu", config::scope(reg, "cpu"));
    c.port.socket.bind(xbar.master_port(0));
    dma.m_axi.socket.bind(xbar.master_port(1));
    xbar.slave_port(0).bind(dma.s_axi_lite);
    xbar.slave_port(1).bind(intc.s_axi_lite);
    xbar.slave_port(2).bind(a.socket());
    xbar.slave_port(3).bind(b.socket());
    xbar.map(0, dma_at, 0x1000, "cdma");
    xbar.map(1, intc_at, 0x1000, "intc");
    xbar.map(2, a_at, a.size(), "a");
    xbar.map(3, b_at, b.size(), "b");
    intc.intr(0).bind(dma.irq());
    intc.name_input(0, "cdma");
    output_log log(intc);
    sc_time dma_line;
    sc_core::sc_spawn_options o;
    o.spawn_method();
    o.dont_initialize();
    o.set_sensitivity(&dma.irq().posedge_event());
    sc_core::sc_spawn([&] { dma_line = sc_core::sc_time_stamp(); }, "dma_line", &o);
    sc_time woke;
    uint32_t ivr = 0;
    c.program = [&](cpu& m) {
        m.port.write32(intc_at + axi_intc::IER, 1);
        m.port.write32(intc_at + axi_intc::MER, axi_intc::MER_ME | axi_intc::MER_HIE);
        m.port.write32(dma_at + cdma::CDMACR, cdma::CR_IOC_IRQ_EN);
        m.port.write32(dma_at + cdma::SA, uint32_t(a_at));
        m.port.write32(dma_at + cdma::DA, uint32_t(b_at));
        m.port.write32(dma_at + cdma::BTT, 1024);
        m.port.time().sync();
        sc_core::wait(intc.irq().posedge_event());
        woke = sc_core::sc_time_stamp();
        ivr = m.port.read32(intc_at + axi_intc::IVR);
        m.port.write32(dma_at + cdma::CDMASR, cdma::SR_IOC_IRQ); // the source first
        m.port.write32(intc_at + axi_intc::IAR, 1);
    };
    sc_core::sc_start();
    EXPECT_GT(dma_line, sc_core::SC_ZERO_TIME);
    EXPECT_EQ(woke, dma_line + intc.cycles(2));
    EXPECT_EQ(ivr, 0u);
    ASSERT_EQ(log.changes.size(), 2u);
    EXPECT_FALSE(log.changes[1].second);
    EXPECT_EQ(intc.stat("cdma.raised"), 1u);
    EXPECT_EQ(intc.stat("cdma.acknowledged"), 1u);
}
