// AXI crossbar: forward latency, address translation, arbitration, contention, DECERR, bursts.
#include "models/axi/axi_interconnect.hpp"
#include "models/common/initiator.hpp"
#include "models/memory/bram.hpp"
#include "models/memory/ddr.hpp"

#include <gtest/gtest.h>
#include <memory>
#include <numeric>

using namespace lnt;
using namespace lnt::models;
using sc_core::sc_time;

namespace {

struct job {
    uint64_t start_cycle;
    uint64_t addr;
    unsigned len;
};

class master : public component {
  public:
    initiator_port port{"port", *this};
    std::vector<job> jobs;
    std::vector<sc_time> done;
    std::vector<std::vector<uint8_t>> data;
    master(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {
        sc_core::sc_spawn([this] {
            for (const auto& j : jobs) {
                port.time().advance_to(cycles(j.start_cycle));
                data.emplace_back(j.len);
                port.read(j.addr, data.back().data(), j.len);
                done.push_back(port.time().now());
            }
        });
    }
};

constexpr uint64_t bram_base = 0x4000'0000, ddr_base = 0x8000'0000;

// Masters m0..m(n-1), slave 0 an AXI BRAM, slave 1 the DDR.
struct bench {
    config::registry reg;
    std::vector<std::unique_ptr<master>> masters;
    std::unique_ptr<axi_interconnect> xbar;
    std::unique_ptr<axi_bram> bram;
    std::unique_ptr<ddr> dram;

    explicit bench(unsigned n, const std::string& arbitration = "round_robin",
                   int arbitration_cycles = 2) {
        reg.set("xbar.arbitration", arbitration, "test");
        reg.set("xbar.arbitration_cycles", std::to_string(arbitration_cycles), "test");
        xbar = std::make_unique<axi_interconnect>("xbar", config::scope(reg, "xbar"), n, 2);
        bram = std::make_unique<axi_bram>("m", config::scope(reg, "m"));
        dram = std::make_unique<ddr>("ddr", config::scope(reg, "ddr"));
        for (unsigned i = 0; i < n; ++i) {
            const std::string name = "cpu" + std::to_string(i);
            masters.push_back(std::make_unique<master>(name.c_str(), config::scope(reg, name)));
            masters.back()->port.socket.bind(xbar->master_port(i));
            xbar->name_master(i, name);
        }
        xbar->slave_port(0).bind(bram->socket());
        xbar->slave_port(1).bind(dram->socket());
        xbar->map(0, bram_base, bram->size(), "m");
        xbar->map(1, ddr_base, dram->size(), "ddr");
    }
    uint64_t at(unsigned m, unsigned k) const { return xbar->cycles_in(masters[m]->done.at(k)); }
};

} // namespace

TEST(axi, single_burst_latency_and_translation) {
    bench s(1);
    std::vector<uint8_t> pattern(64);
    std::iota(pattern.begin(), pattern.end(), 7);
    s.bram->poke(0x100, pattern.data(), 64);
    s.masters[0]->jobs = {{0, bram_base + 0x100, 64}, {100, ddr_base + 0x2000, 64}};
    sc_core::sc_start();
    const auto& t = s.xbar->timing();
    EXPECT_EQ(s.xbar->beats(64), 16u);
    EXPECT_EQ(s.at(0, 0), t.addr_cycles + s.bram->timing().cycles(64) + t.r_cycles);
    EXPECT_EQ(s.at(0, 1),
              100 + t.addr_cycles + s.dram->nominal_cycles(tlm::TLM_READ_COMMAND, 64) + t.r_cycles);
    EXPECT_EQ(s.masters[0]->data[0], pattern);
    EXPECT_EQ(s.xbar->stat("slave.m.bytes"), 64u);
    EXPECT_EQ(s.xbar->stat("slave.ddr.transactions"), 1u);
}

TEST(axi, two_masters_on_one_slave_serialise) {
    bench s(2);
    s.masters[0]->jobs = {{0, bram_base, 64}};
    s.masters[1]->jobs = {{0, bram_base + 64, 64}};
    sc_core::sc_start();
    const auto& t = s.xbar->timing();
    const uint64_t mem = s.bram->timing().cycles(64);
    // Round-robin starts at m0. m1 is granted after m0's beats and the arbitration bubbles,
    // then also waits at the BRAM port if m0's burst still occupies it.
    const uint64_t m0_end = t.addr_cycles + mem + t.r_cycles;
    const uint64_t m1_grant = t.arbitration_cycles + 16;
    const uint64_t m1_at_bram = std::max(m1_grant + t.addr_cycles, t.addr_cycles + mem);
    EXPECT_EQ(s.at(0, 0), m0_end);
    EXPECT_EQ(s.at(1, 0), m1_at_bram + mem + t.r_cycles);
    EXPECT_GT(s.at(1, 0), m0_end);
    EXPECT_EQ(s.xbar->stat("cpu1.wait_cycles"), m1_grant);
    EXPECT_EQ(s.xbar->stat("cpu0.wait_cycles"), 0u);
}

TEST(axi, different_slaves_do_not_contend) {
    bench s(2);
    s.masters[0]->jobs = {{0, bram_base, 64}};
    s.masters[1]->jobs = {{0, ddr_base, 64}};
    sc_core::sc_start();
    const auto& t = s.xbar->timing();
    EXPECT_EQ(s.at(0, 0), t.addr_cycles + s.bram->timing().cycles(64) + t.r_cycles);
    EXPECT_EQ(s.at(1, 0),
              t.addr_cycles + s.dram->nominal_cycles(tlm::TLM_READ_COMMAND, 64) + t.r_cycles);
}

// m1 holds the slave; m0 and m2 both wait. Round-robin continues after m1 (m2 first);
// fixed priority serves the lowest index (m0 first).
static void three_waiters(const std::string& policy, unsigned expected_first) {
    bench s(3, policy);
    s.masters[1]->jobs = {{0, ddr_base, 64}};
    s.masters[0]->jobs = {{1, ddr_base + 64, 4}};
    s.masters[2]->jobs = {{1, ddr_base + 128, 4}};
    sc_core::sc_start();
    const unsigned other = expected_first == 0 ? 2 : 0;
    EXPECT_LT(s.at(expected_first, 0), s.at(other, 0));
    const auto& t = s.xbar->timing();
    // The second waiter is granted one arbitration (bubbles + 1 beat) after the first.
    const uint64_t first_grant = t.arbitration_cycles + 16;
    EXPECT_EQ(s.xbar->stat(s.masters[expected_first]->basename() + std::string(".wait_cycles")),
              first_grant - 1);
    EXPECT_EQ(s.xbar->stat(s.masters[other]->basename() + std::string(".wait_cycles")),
              first_grant + t.arbitration_cycles + 1 - 1);
}

TEST(axi, round_robin_serves_next_after_last_grant) {
    three_waiters("round_robin", 2);
}
TEST(axi, fixed_priority_serves_lowest_index) {
    three_waiters("fixed_priority", 0);
}

TEST(axi, decode_miss_is_decerr) {
    bench s(1);
    std::string what;
    sc_core::sc_spawn([&] {
        uint32_t v;
        try {
            s.masters[0]->port.read(0x1000'0000, &v, 4);
        } catch (const bus_error& e) {
            what = e.what();
            EXPECT_EQ(e.status(), tlm::TLM_ADDRESS_ERROR_RESPONSE);
        }
    });
    sc_core::sc_start();
    EXPECT_NE(what.find("DECERR"), std::string::npos) << what;
    EXPECT_NE(what.find("0x10000000"), std::string::npos) << what;
    EXPECT_EQ(s.xbar->stat("cpu0.decode_errors"), 1u);
}

TEST(axi, long_or_4k_crossing_bursts_rejected_and_slave_errors_pass_through) {
    bench s(1);
    std::vector<tlm::tlm_response_status> status;
    std::string beyond;
    sc_core::sc_spawn([&] {
        std::vector<uint8_t> buf(2048);
        auto& p = s.masters[0]->port;
        sc_time end;
        status.push_back(p.try_issue(tlm::TLM_READ_COMMAND, ddr_base, buf.data(), 1028,
                                     p.time().now(), end)); // 257 beats
        status.push_back(p.try_issue(tlm::TLM_READ_COMMAND, ddr_base + 4092, buf.data(), 8,
                                     p.time().now(), end)); // crosses 4 KB
        status.push_back(p.try_issue(tlm::TLM_READ_COMMAND, ddr_base, buf.data(), 1024,
                                     p.time().now(), end)); // 256 beats: fine
        // A burst running past the end of the BRAM's window.
        status.push_back(p.try_issue(tlm::TLM_READ_COMMAND, bram_base + s.bram->size() - 4,
                                     buf.data(), 8, p.time().now(), end, &beyond));
    });
    sc_core::sc_start();
    ASSERT_EQ(status.size(), 4u);
    EXPECT_EQ(status[0], tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(status[1], tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(status[2], tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(status[3], tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_NE(beyond.find("'m'"), std::string::npos) << beyond;
}

TEST(axi, overlapping_map_rejected) {
    config::registry reg;
    axi_interconnect x("x", config::scope(reg, "x"), 1, 3);
    x.map(0, 0x1000, 0x1000, "a");
    EXPECT_THROW(x.map(1, 0x1800, 0x1000, "b"), std::logic_error);
    EXPECT_THROW(x.map(0, 0x8000, 0x1000, "a2"), std::logic_error);
    EXPECT_NO_THROW(x.map(1, 0x2000, 0x1000, "b"));
    try {
        x.map(2, 0x0, 0x1001, "c");
        FAIL() << "overlap accepted";
    } catch (const std::logic_error& e) {
        EXPECT_NE(std::string(e.what()).find("overlaps 'a'"), std::string::npos) << e.what();
    }
}

// arbitration_cycles are the bubbles between two grants on one slave port: the second of two
// simultaneous masters waits beats + arbitration_cycles, and (once the bubbles outlast the
// BRAM's own occupancy) completes that much later.
class arbitration_bubbles : public ::testing::TestWithParam<int> {};
TEST_P(arbitration_bubbles, delay_the_second_master_by_exactly_the_parameter) {
    bench b(2, "round_robin", GetParam());
    b.masters[0]->jobs = {{0, bram_base, 64}};
    b.masters[1]->jobs = {{0, bram_base + 64, 64}};
    sc_core::sc_start();
    const auto arb = static_cast<uint64_t>(GetParam());
    const auto& t = b.xbar->timing();
    ASSERT_EQ(t.arbitration_cycles, arb);
    const uint64_t mem = b.bram->timing().cycles(64);
    EXPECT_EQ(b.xbar->stat("cpu1.wait_cycles"), 16 + arb);
    const uint64_t at_bram = std::max(16 + arb + t.addr_cycles, t.addr_cycles + mem);
    EXPECT_EQ(b.at(1, 0), at_bram + mem + t.r_cycles);
}
INSTANTIATE_TEST_SUITE_P(axi, arbitration_bubbles, ::testing::Values(0, 2, 5, 9));

// A request alone at its time, at a free port, with no other process left to run then, is
// granted without the arbitration's delta cycles; with a bystander process running at the
// same times it takes the waiting path. Both give the formula's cycles: three reads, the
// formula's latency each, from cycles 0, 100 and 200.
class lone_request : public ::testing::TestWithParam<bool> {};
TEST_P(lone_request, is_granted_at_the_same_cycles_with_or_without_the_delta_wait) {
    const bool bystander = GetParam();
    bench s(1);
    s.masters[0]->jobs = {{0, bram_base, 64}, {100, bram_base + 64, 64}, {200, ddr_base, 4}};
    if (bystander)
        sc_core::sc_spawn([&] {
            // Runnable at each start and for three deltas after: the crossbar cannot prove
            // the request alone.
            for (uint64_t c : {0, 100, 200}) {
                sc_core::wait(s.xbar->cycles(c) - sc_core::sc_time_stamp());
                for (int d = 0; d < 3; ++d) sc_core::wait(sc_core::SC_ZERO_TIME);
            }
        });
    sc_core::sc_start();
    const auto& t = s.xbar->timing();
    const uint64_t bram = t.addr_cycles + s.bram->timing().cycles(64) + t.r_cycles;
    EXPECT_EQ(s.at(0, 0), bram);
    EXPECT_EQ(s.at(0, 1), 100 + bram);
    EXPECT_EQ(s.at(0, 2),
              200 + t.addr_cycles + s.dram->nominal_cycles(tlm::TLM_READ_COMMAND, 4) + t.r_cycles);
    EXPECT_EQ(s.xbar->stat("cpu0.wait_cycles"), 0u);
    // Each timed wake is a delta cycle: the start and the master's three resumes make four.
    // The waiting path adds at least one a transaction (its wait before the grant).
    if (!bystander) {
        EXPECT_LE(sc_core::sc_delta_count(), 4u);
    }
}
INSTANTIATE_TEST_SUITE_P(axi, lone_request, ::testing::Bool());
