// BRAM timing, data, bounds, dual-port independence, debug transport and DMI.
#include "models/common/initiator.hpp"
#include "models/memory/bram.hpp"
#include "testbenches/tests/models/common/tlm_helpers.hpp"

#include <gtest/gtest.h>
#include <numeric>

using namespace lnt;
using namespace lnt::models;
using test::call;
using tlm::TLM_READ_COMMAND;
using tlm::TLM_WRITE_COMMAND;

TEST(lmb_bram, one_cycle_a_word_and_data_kept) {
    config::registry reg;
    lmb_bram mem("lmb", config::scope(reg, "lmb"));
    EXPECT_EQ(mem.size(), 64u * 1024);
    uint32_t w = 0xdeadbeef, r = 0;
    auto res = call(mem.socket(), TLM_WRITE_COMMAND, 0x100, &w, 4);
    ASSERT_EQ(res.status, tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(res.delay, mem.cycles(mem.timing().latency_cycles));
    // The next access at the same time waits for the port.
    res = call(mem.socket(), TLM_READ_COMMAND, 0x100, &r, 4);
    EXPECT_EQ(r, w);
    EXPECT_EQ(res.delay, mem.cycles(2 * mem.timing().latency_cycles));
    // 8 words later in time: latency plus one cycle per further word.
    uint8_t block[32] = {};
    res = call(mem.socket(), TLM_READ_COMMAND, 0x0, block, 32, mem.cycles(10));
    EXPECT_EQ(res.delay, mem.cycles(10 + mem.timing().latency_cycles + 7));
    EXPECT_EQ(mem.stat("transactions"), 3u);
    EXPECT_EQ(mem.stat("bytes"), 40u);
}

TEST(lmb_bram, out_of_range_names_memory_and_address) {
    config::registry reg;
    reg.set("lmb.size_bytes", "4096", "test");
    lmb_bram mem("lmb0", config::scope(reg, "lmb"));
    uint32_t v = 0;
    auto res = call(mem.socket(), TLM_READ_COMMAND, 0x1000, &v, 4);
    EXPECT_EQ(res.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_NE(res.message.find("lmb0"), std::string::npos) << res.message;
    EXPECT_NE(res.message.find("0x1000"), std::string::npos) << res.message;
    // Straddling the end is also outside.
    res = call(mem.socket(), TLM_WRITE_COMMAND, 0xffe, &v, 4);
    EXPECT_EQ(res.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_THROW(mem.poke(0xffe, &v, 4), std::out_of_range);
    EXPECT_NO_THROW(mem.poke(0xffc, &v, 4));
}

TEST(axi_bram, controller_latency_then_a_word_a_cycle) {
    config::registry reg;
    reg.set("m.latency_cycles", "3", "test");
    axi_bram mem("m", config::scope(reg, "m"));
    std::vector<uint8_t> in(64), out(64);
    std::iota(in.begin(), in.end(), 1);
    auto res = call(mem.socket(), TLM_WRITE_COMMAND, 0x40, in.data(), 64);
    EXPECT_EQ(res.delay, mem.cycles(3 + 15));
    res = call(mem.socket(), TLM_READ_COMMAND, 0x40, out.data(), 64, mem.cycles(100));
    EXPECT_EQ(res.delay, mem.cycles(100 + 3 + 15));
    EXPECT_EQ(in, out);
}

TEST(dual_port_bram, ports_are_independent_and_timed_separately) {
    config::registry reg;
    dual_port_bram mem("ma", config::scope(reg, "ma"));
    const auto a = mem.timing(0).latency_cycles, b = mem.timing(1).latency_cycles;
    uint32_t v = 42, r = 0;
    auto ra = call(mem.port_a(), TLM_WRITE_COMMAND, 0x10, &v, 4);
    auto rb = call(mem.port_b(), TLM_READ_COMMAND, 0x10, &r, 4);
    EXPECT_EQ(ra.delay, mem.cycles(a));
    EXPECT_EQ(rb.delay, mem.cycles(b)); // not delayed by port A's access
    EXPECT_EQ(r, 42u);
    // Port A contends with itself.
    ra = call(mem.port_a(), TLM_READ_COMMAND, 0x10, &r, 4);
    EXPECT_EQ(ra.delay, mem.cycles(2 * a));
}

TEST(memory, debug_transport_untimed_and_clipped) {
    config::registry reg;
    reg.set("bb.size_bytes", "4096", "test");
    axi_bram mem("bb", config::scope(reg, "bb"));
    tlm::tlm_generic_payload t;
    uint8_t buf[16] = {1, 2, 3};
    t.set_command(TLM_WRITE_COMMAND);
    t.set_address(4090);
    t.set_data_ptr(buf);
    t.set_data_length(16);
    EXPECT_EQ(mem.socket().get_base_export()->transport_dbg(t), 6u);
    t.set_address(5000);
    EXPECT_EQ(mem.socket().get_base_export()->transport_dbg(t), 0u);
    uint8_t back[3];
    mem.peek(4090, back, 3);
    EXPECT_EQ(back[2], 3);
    EXPECT_EQ(mem.stat("transactions"), 0u);
}

namespace {
class master : public component {
  public:
    initiator_port port{"port", *this};
    master(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {}
};
} // namespace

TEST(lmb_bram, dmi_gives_same_data_and_latency) {
    config::registry reg;
    master m("pu", config::scope(reg, "pu"));
    lmb_bram mem("lmb", config::scope(reg, "lmb"));
    m.port.socket.bind(mem.socket());
    m.port.enable_dmi(true);
    sc_core::sc_time end;
    uint32_t sum = 0;
    sc_core::sc_spawn([&] {
        for (uint32_t i = 0; i < 100; ++i) m.port.write32(4 * i, i);
        for (uint32_t i = 0; i < 100; ++i) sum += m.port.read32(4 * i);
        end = m.port.time().now();
    });
    sc_core::sc_start();
    EXPECT_EQ(sum, 4950u);
    EXPECT_EQ(m.port.dmi_hits(), 200u);
    EXPECT_EQ(end, mem.cycles(200 * mem.timing().latency_cycles));
    EXPECT_EQ(mem.stat("transactions"), 0u); // DMI bypasses the transport path
}

// Port A's width: a 32-bit access takes 4 / word_bytes words, one cycle each after the first.
class port_a_width : public ::testing::TestWithParam<int> {};
TEST_P(port_a_width, a_32_bit_access_costs_one_cycle_per_port_word) {
    const auto wb = static_cast<uint64_t>(GetParam());
    config::registry reg;
    reg.set("ma.a.word_bytes", std::to_string(wb), "test");
    dual_port_bram mem("ma", config::scope(reg, "ma"));
    const uint64_t a = mem.timing(0).latency_cycles;
    uint32_t v = 7;
    const auto r = call(mem.port_a(), TLM_WRITE_COMMAND, 0x20, &v, 4);
    EXPECT_EQ(r.delay, mem.cycles(a + 4 / wb - 1));
    EXPECT_EQ(mem.timing(0).cycles(4), a + 4 / wb - 1); // what a PU's local view charges
    EXPECT_EQ(mem.timing(0).cycles(1), a);
}
INSTANTIATE_TEST_SUITE_P(dual_port_bram, port_a_width, ::testing::Values(1, 2, 4));

TEST(dual_port_bram, port_a_width_other_than_1_2_4_is_an_error_naming_it) {
    for (const char* bad : {"3", "8"}) {
        config::registry reg;
        reg.set("mb.a.word_bytes", bad, "test");
        try {
            dual_port_bram mem("mb", config::scope(reg, "mb"));
            ADD_FAILURE() << "word_bytes " << bad << " accepted";
        } catch (const config::error& e) {
            EXPECT_NE(std::string(e.what()).find("mb.a.word_bytes"), std::string::npos) << e.what();
        }
    }
}

// The memory times its own TLM accesses in its clock; on a unit's local bus that clock must be
// the unit's, which check_unit_clock enforces naming both parameters.
TEST(lmb_bram, clock_times_tlm_accesses_and_must_match_its_unit) {
    config::registry reg;
    reg.set("lmb.clock_mhz", "50", "test");
    lmb_bram mem("lmb", config::scope(reg, "lmb"));
    uint32_t v = 0;
    EXPECT_EQ(call(mem.socket(), TLM_READ_COMMAND, 0, &v, 4).delay,
              sc_core::sc_time(20, sc_core::SC_NS));   // 1 cycle at 50 MHz
    lmb_bram unit("unit", config::scope(reg, "unit")); // any component at 100 MHz
    try {
        check_unit_clock(mem, unit);
        ADD_FAILURE() << "clock mismatch accepted";
    } catch (const config::error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("lmb.clock_mhz"), std::string::npos) << m;
        EXPECT_NE(m.find("unit.clock_mhz"), std::string::npos) << m;
    }
    reg.set("lmb2.clock_mhz", "100", "test");
    lmb_bram same("lmb2", config::scope(reg, "lmb2"));
    check_unit_clock(same, unit);
}
