// Common base: component clock and statistics, reservations, registers, initiator (the trace:
// testbenches/tests/testbench/test_trace.cpp).
#include "models/common/component.hpp"
#include "models/common/initiator.hpp"
#include "models/common/register_bank.hpp"
#include "models/common/reservation.hpp"

#include <gtest/gtest.h>
#include <sstream>
#include <tlm_utils/simple_target_socket.h>

using namespace lnt;
using namespace lnt::models;
using sc_core::SC_NS;
using sc_core::sc_time;

namespace {

class plain : public component {
  public:
    plain(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {}
};

// A target answering every access after a fixed delay, failing above `limit`.
class echo_target : public component {
  public:
    tlm_utils::simple_target_socket<echo_target> socket{"socket"};
    uint64_t limit = 0x1000;
    unsigned latency = 3;
    std::vector<uint8_t> mem = std::vector<uint8_t>(0x1000);

    echo_target(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {
        socket.register_b_transport(this, &echo_target::b_transport);
    }
    void b_transport(tlm::tlm_generic_payload& t, sc_time& delay) {
        if (t.get_address() + t.get_data_length() > limit) {
            fail(t, tlm::TLM_ADDRESS_ERROR_RESPONSE,
                 std::string(name()) + ": address " + hex(t.get_address()) + " out of range");
            return;
        }
        if (t.is_read())
            std::memcpy(t.get_data_ptr(), &mem[t.get_address()], t.get_data_length());
        else
            std::memcpy(&mem[t.get_address()], t.get_data_ptr(), t.get_data_length());
        delay += cycles(latency);
        t.set_response_status(tlm::TLM_OK_RESPONSE);
    }
};

class master : public component {
  public:
    initiator_port port{"port", *this};
    master(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {}
};

} // namespace

TEST(component, clock_parameter_scales_cycles) {
    config::registry reg;
    reg.set("fast.clock_mhz", "200", "test");
    plain slow("slow", config::scope(reg, "slow"));
    plain fast("fast", config::scope(reg, "fast"));
    EXPECT_EQ(slow.cycles(3), sc_time(30, SC_NS));
    EXPECT_EQ(fast.cycles(3), sc_time(15, SC_NS));
    EXPECT_EQ(slow.cycles_in(sc_time(31, SC_NS)), 4u);
    EXPECT_NO_THROW(reg.check_all_used());
}

TEST(component, statistics_by_name_and_export) {
    config::registry reg;
    plain b("b", config::scope(reg, "b"));
    plain a("a", config::scope(reg, "a"));
    a.count_transaction(64);
    a.count_transaction(4);
    a.add_busy_cycles(10);
    a.counter("irqs") += 2;
    EXPECT_EQ(a.stat("transactions"), 2u);
    EXPECT_EQ(a.stat("bytes"), 68u);
    EXPECT_EQ(a.stat("busy_cycles"), 10u);
    EXPECT_EQ(a.stat("irqs"), 2u);
    EXPECT_THROW(a.stat("nope"), std::out_of_range);
    std::ostringstream csv;
    write_statistics_csv(csv);
    const std::string text = csv.str();
    EXPECT_EQ(text.rfind("component,stat,value\na,transactions,2\n", 0), 0u) << text;
    EXPECT_NE(text.find("a,irqs,2\n"), std::string::npos);
    EXPECT_LT(text.find("a,irqs"), text.find("b,transactions")); // sorted by component
}

TEST(reservation, serialises_and_fills_gaps) {
    reservation r;
    const sc_time c(10, SC_NS);
    EXPECT_EQ(r.reserve(sc_time(100, SC_NS), 3 * c), sc_time(100, SC_NS));
    // Overlapping arrival waits for the end of the first booking.
    EXPECT_EQ(r.reserve(sc_time(110, SC_NS), 2 * c), sc_time(130, SC_NS));
    // A request earlier in simulated time (from a master behind in time) fits the gap before.
    EXPECT_EQ(r.reserve(sc_time(0, SC_NS), 5 * c), sc_time(0, SC_NS));
    // Too long for the gap [50, 100): goes after everything.
    EXPECT_EQ(r.reserve(sc_time(50, SC_NS), 6 * c), sc_time(150, SC_NS));
    EXPECT_EQ(r.busy_until(), sc_time(210, SC_NS));
    EXPECT_EQ(r.conflicts(), 2u);
    EXPECT_EQ(r.total_wait(), sc_time(20 + 100, SC_NS));
}

TEST(register_bank, hooks_modes_and_errors) {
    register_bank bank("dev");
    int writes = 0;
    bank.add("ctrl", 0x0, 0x10).on_write([&](reg& r, uint32_t v) {
        r.value = v & 0xff;
        ++writes;
    });
    bank.add("status", 0x4, 0x2, reg::access::read_only).on_read([](reg& r) {
        return r.value | 0x100;
    });
    EXPECT_THROW(bank.add("dup", 0x4), std::logic_error);
    EXPECT_EQ(bank.read(0x0), 0x10u);
    bank.write(0x0, 0x1234);
    EXPECT_EQ(bank["ctrl"].value, 0x34u);
    EXPECT_EQ(bank.read(0x4), 0x102u);

    tlm::tlm_generic_payload t;
    error_info info;
    t.set_extension(&info);
    uint32_t data = 7;
    t.set_command(tlm::TLM_WRITE_COMMAND);
    t.set_data_ptr(reinterpret_cast<unsigned char*>(&data));
    t.set_data_length(4);
    t.set_streaming_width(4);
    bank.access(t, 0x4);
    EXPECT_EQ(t.get_response_status(), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_NE(info.message.find("status"), std::string::npos) << info.message;
    info.message.clear();
    bank.access(t, 0x8);
    EXPECT_EQ(t.get_response_status(), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_NE(info.message.find("dev"), std::string::npos);
    bank.access(t, 0x0);
    EXPECT_EQ(t.get_response_status(), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(writes, 2);
    bank.reset();
    EXPECT_EQ(bank["ctrl"].value, 0x10u);
    t.clear_extension(&info);
}

// Writes then reads 64 words with compute time in between; returns end time and data read.
static void run_initiator(unsigned quantum_ns, sc_time& end, std::vector<uint8_t>& seen) {
    config::registry reg;
    reg.set("sim.quantum_ns", std::to_string(quantum_ns), "test");
    master m("m", config::scope(reg, "m"));
    echo_target t("t", config::scope(reg, "t"));
    m.port.socket.bind(t.socket);
    sc_core::sc_spawn([&] {
        for (uint32_t i = 0; i < 64; ++i) {
            m.port.write32(4 * i, i * 3);
            m.port.time().advance(m.cycles(7));
        }
        for (uint32_t i = 0; i < 64; ++i)
            seen.push_back(static_cast<uint8_t>(m.port.read32(4 * i)));
        end = m.port.time().now();
        EXPECT_LE(m.port.time().offset(), sc_time(quantum_ns, SC_NS));
    });
    sc_core::sc_start();
    EXPECT_EQ(m.stat("transactions"), 128u);
    EXPECT_EQ(m.stat("port.bus_cycles"), 128u * 3);
}

// Both quantum tests compare with the same closed form (one sc_start per process): 64 writes
// of 3 cycles + 7 compute cycles each, then 64 reads of 3 cycles.
TEST(initiator, large_quantum_results) {
    sc_time end_big;
    std::vector<uint8_t> big;
    run_initiator(1000, end_big, big);
    const sc_time expected = sc_time(10, SC_NS) * double(64 * (3 + 7) + 64 * 3);
    EXPECT_EQ(end_big, expected);
    ASSERT_EQ(big.size(), 64u);
    for (unsigned i = 0; i < 64; ++i) EXPECT_EQ(big[i], uint8_t(i * 3));
}

TEST(initiator, small_quantum_same_results) {
    sc_time end;
    std::vector<uint8_t> seen;
    run_initiator(10, end, seen);
    EXPECT_EQ(end, sc_time(10, SC_NS) * double(64 * (3 + 7) + 64 * 3));
    ASSERT_EQ(seen.size(), 64u);
    for (unsigned i = 0; i < 64; ++i) EXPECT_EQ(seen[i], uint8_t(i * 3));
}

TEST(initiator, error_names_address_and_target) {
    config::registry reg;
    master m("m", config::scope(reg, "m"));
    echo_target t("mem", config::scope(reg, "mem"));
    m.port.socket.bind(t.socket);
    std::string what;
    sc_core::sc_spawn([&] {
        try {
            m.port.read32(0x2000);
        } catch (const bus_error& e) {
            what = e.what();
            EXPECT_EQ(e.status(), tlm::TLM_ADDRESS_ERROR_RESPONSE);
        }
    });
    sc_core::sc_start();
    EXPECT_NE(what.find("m.port: read of 4 bytes at 0x2000"), std::string::npos) << what;
    EXPECT_NE(what.find("mem: address 0x2000 out of range"), std::string::npos) << what;
}
