// DDR3: burst timing from the parameters, row model, sparse 512 MB, bounds.
#include "models/memory/ddr.hpp"
#include "testbenches/tests/models/common/tlm_helpers.hpp"

#include <gtest/gtest.h>
#include <numeric>

using namespace lnt;
using namespace lnt::models;
using test::call;
using tlm::TLM_READ_COMMAND;
using tlm::TLM_WRITE_COMMAND;

TEST(ddr, burst_read_takes_first_word_plus_a_beat_per_word) {
    config::registry reg;
    reg.set("d.read_latency_cycles", "23", "test");
    ddr mem("ddr", config::scope(reg, "d"));
    const auto& t = mem.timing();
    std::vector<uint8_t> data(64);
    std::iota(data.begin(), data.end(), 0);
    mem.poke(0x1000, data.data(), data.size());
    std::vector<uint8_t> out(64);
    const auto res = call(mem.socket(), TLM_READ_COMMAND, 0x1000, out.data(), 64);
    ASSERT_EQ(res.status, tlm::TLM_OK_RESPONSE);
    const uint64_t beats = 64 / t.beat_bytes;
    EXPECT_EQ(t.read_latency_cycles, 23u);
    EXPECT_EQ(res.delay, mem.cycles(t.read_latency_cycles + beats - 1));
    EXPECT_EQ(out, data);
    EXPECT_EQ(mem.stat("busy_cycles"), t.read_latency_cycles + beats - 1);
}

TEST(ddr, controller_serialises_masters) {
    config::registry reg;
    ddr mem("ddr", config::scope(reg, "d"));
    std::vector<uint8_t> buf(64);
    const auto first = call(mem.socket(), TLM_WRITE_COMMAND, 0, buf.data(), 64);
    const auto second = call(mem.socket(), TLM_READ_COMMAND, 4096, buf.data(), 64);
    EXPECT_EQ(first.delay, mem.cycles(mem.nominal_cycles(TLM_WRITE_COMMAND, 64)));
    EXPECT_EQ(second.delay, first.delay + mem.cycles(mem.nominal_cycles(TLM_READ_COMMAND, 64)));
    EXPECT_EQ(mem.stat("stall_cycles"), mem.nominal_cycles(TLM_WRITE_COMMAND, 64));
}

TEST(ddr, row_model_adds_miss_penalty) {
    config::registry reg;
    reg.set("d.row_model", "true", "test");
    ddr mem("ddr", config::scope(reg, "d"));
    const auto& t = mem.timing();
    uint32_t v = 0;
    const auto at = [&](uint64_t k) { return mem.cycles(1000 * k); }; // far apart: no queueing
    const uint64_t single = mem.nominal_cycles(TLM_READ_COMMAND, 4);
    auto r = call(mem.socket(), TLM_READ_COMMAND, 0, &v, 4, at(1));
    EXPECT_EQ(r.delay, at(1) + mem.cycles(single + t.row_miss_cycles)); // closed bank
    r = call(mem.socket(), TLM_READ_COMMAND, 64, &v, 4, at(2));
    EXPECT_EQ(r.delay, at(2) + mem.cycles(single)); // same row: hit
    // Same bank, another row.
    r = call(mem.socket(), TLM_READ_COMMAND, t.row_bytes * t.banks, &v, 4, at(3));
    EXPECT_EQ(r.delay, at(3) + mem.cycles(single + t.row_miss_cycles));
    EXPECT_EQ(mem.stat("row_misses"), 2u);
}

TEST(ddr, sparse_512mb_and_bounds) {
    config::registry reg;
    ddr mem("ddr", config::scope(reg, "d"));
    EXPECT_EQ(mem.size(), 512ull << 20);
    uint32_t v = 0x12345678, r = 0;
    auto res = call(mem.socket(), TLM_WRITE_COMMAND, mem.size() - 4, &v, 4);
    EXPECT_EQ(res.status, tlm::TLM_OK_RESPONSE);
    call(mem.socket(), TLM_READ_COMMAND, mem.size() - 4, &r, 4);
    EXPECT_EQ(r, v);
    call(mem.socket(), TLM_READ_COMMAND, 0x100000, &r, 4);
    EXPECT_EQ(r, 0u); // untouched memory reads as zero
    res = call(mem.socket(), TLM_READ_COMMAND, mem.size(), &r, 4);
    EXPECT_EQ(res.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_NE(res.message.find("ddr"), std::string::npos);
    EXPECT_NE(res.message.find("0x20000000"), std::string::npos) << res.message;
}
