// The V3 elements' base: the timed BRAM port (one access a cycle of its width, read data after
// its latency, conflicts delay), the element's jobs and statistics, its parameters, and the
// control FSM's mailbox link (a simulating test: each case runs in its own process).
#include "models/common/initiator.hpp"
#include "models/cpe/processing_element.hpp"
#include "models/memory/bram.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace lnt;
using lnt::models::bram_port;
using lnt::models::dual_port_bram;

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// An element with one multiplying slice and a port on `mem`, its jobs driven by the test.
class test_element : public models::cpe::processing_element {
  public:
    test_element(const sc_core::sc_module_name& name, const config::scope& s, models::memory& mem)
        : processing_element(name, s), port_(add_port("m", mem, 4, 1, "estimate")) {
        models::dsp48e1::attributes a;
        a.use_mult = models::dsp48e1::mult_usage::multiply;
        slice_ = add_slice(a);
    }
    // n multiply-accumulates of a[i]*b[i], one a cycle from `start`: the sum, and the end (the
    // last result after the slice's latency).
    uint64_t mac(uint64_t start, const std::vector<int>& a, const std::vector<int>& b,
                 int64_t& sum) {
        begin_job(start);
        uint64_t ready = start;
        for (std::size_t i = 0; i < a.size(); ++i) {
            models::dsp48e1::inputs op;
            op.a = uint32_t(a[i]) & 0x3fffffff;
            op.b = uint32_t(b[i]) & 0x3ffff;
            op.opmode = i == 0 ? 0x05 : 0x25; // X:Y = M, Z = 0 then P
            sum = slice(slice_).issue(op, start + i, ready).p_signed();
        }
        end_job("mac", ready);
        return ready;
    }
    bram_port& port() { return port_; }
    using processing_element::begin_job;
    using processing_element::end_job;

  private:
    bram_port& port_;
    std::size_t slice_ = 0;
};

struct bench {
    config::registry reg;
    models::unit_bram mem; // on no bus: nothing to bind before simulating
    explicit bench(std::initializer_list<std::pair<const char*, const char*>> sets = {})
        : reg(with(sets)), mem("mem", config::scope(reg, "mem"), 32768, "test memory") {}
    static config::registry with(std::initializer_list<std::pair<const char*, const char*>> sets) {
        config::registry r;
        for (const auto& [k, v] : sets) r.set(k, v, "test");
        return r;
    }
};

} // namespace

TEST(bram_port, an_access_a_cycle_and_a_conflict_waits) {
    bench b;
    bram_port p(b.mem, "a", 4, 1);
    EXPECT_EQ(p.access(10), 10u);
    EXPECT_EQ(p.access(10), 11u); // the port is busy in cycle 10
    EXPECT_EQ(p.access(15), 15u);
    EXPECT_EQ(p.accesses(), 3u);
    EXPECT_EQ(p.delayed_cycles(), 1u);
    EXPECT_EQ(p.free_cycle(), 16u);
}

TEST(bram_port, a_byte_range_costs_the_words_it_touches) {
    bench b;
    bram_port p4(b.mem, "a", 4, 1), p1(b.mem, "b", 1, 1), p8(b.mem, "c", 8, 2);
    EXPECT_EQ(p4.words(0, 3), 1u);  // one RGB pixel in a word
    EXPECT_EQ(p4.words(3, 3), 2u);  // the next straddles two
    EXPECT_EQ(p4.words(0, 12), 3u); // four pixels in three words
    EXPECT_EQ(p4.words(5, 0), 0u);
    EXPECT_EQ(p1.words(7, 3), 3u);
    EXPECT_EQ(p8.words(4, 8), 2u);
    // Reading 12 bytes from cycle 20 on the 32-bit port: words at 20, 21, 22, data of the last
    // one cycle (latency 1) after it.
    std::vector<uint8_t> src(12), got(12);
    for (std::size_t i = 0; i < src.size(); ++i) src[i] = uint8_t(3 * i + 1);
    b.mem.poke(64, src.data(), src.size());
    EXPECT_EQ(p4.read(64, got.data(), 12, 20), 23u);
    EXPECT_EQ(got, src);
    EXPECT_EQ(p4.accesses(), 3u);
    // A write occupies its word's cycle and lands in the memory: asked at 21 while the read
    // holds the port through 22, it issues at 23.
    const uint32_t v = 0xdeadbeef;
    EXPECT_EQ(p4.write(128, v, 21), 23u);
    uint32_t back = 0;
    b.mem.peek(128, &back, 4);
    EXPECT_EQ(back, v);
    EXPECT_EQ(p4.delayed_cycles(), 2u); // asked at 21, issued at 23
}

TEST(bram_port, bad_widths_sizes_and_ranges_are_named) {
    bench b({{"big.size_bytes", "131072"}});
    try {
        bram_port p(b.mem, "a", 3, 1);
        FAIL() << "a 3-byte port was accepted";
    } catch (const config::error& e) {
        EXPECT_TRUE(contains(e.what(), "mem")) << e.what();
        EXPECT_TRUE(contains(e.what(), "1, 2, 4 or 8")) << e.what();
    }
    dual_port_bram big("big", config::scope(b.reg, "big"));
    EXPECT_THROW(bram_port(big, "a", 4, 1), config::error);
    bram_port p(b.mem, "a", 4, 1);
    try {
        p.bytes(b.mem.size() - 2, 4);
        FAIL() << "a range past the end was accepted";
    } catch (const std::out_of_range& e) {
        EXPECT_TRUE(contains(e.what(), "mem port a")) << e.what();
    }
}

TEST(processing_element, jobs_give_busy_idle_and_utilisation) {
    bench b;
    test_element e("e", config::scope(b.reg, "e"), b.mem);
    // Four MACs from cycle 100: issued at 100..103, the last result after the multiplying
    // slice's three registers (AREG/BREG, MREG, PREG): cycle 106.
    int64_t sum = 0;
    EXPECT_EQ(e.mac(100, {3, -4, 5, 100000}, {7, 8, -9, 2}, sum), 106u);
    EXPECT_EQ(sum, 3 * 7 - 4 * 8 - 5 * 9 + 100000 * 2);
    EXPECT_EQ(e.stat("busy_cycles"), 6u);
    EXPECT_EQ(e.stat("idle_cycles"), 100u);
    EXPECT_EQ(e.stat("jobs"), 1u);
    EXPECT_EQ(e.stat("dsp0.ops"), 4u);
    EXPECT_EQ(e.stat("dsp0.utilisation_permille"), 4u * 1000 / 6);
    // A second job reading 8 bytes (two words) from cycle 110 to 112.
    e.begin_job(110);
    uint8_t buf[8];
    EXPECT_EQ(e.port().read(0, buf, 8, 110), 112u);
    e.end_job("read", 112);
    EXPECT_EQ(e.stat("busy_cycles"), 8u);
    EXPECT_EQ(e.stat("idle_cycles"), 104u);
    EXPECT_EQ(e.stat("port.m.accesses"), 2u);
    EXPECT_EQ(e.stat("port.m.utilisation_permille"), 2u * 1000 / 8);
    // One job at a time, never before the last ended.
    EXPECT_THROW(e.begin_job(111), std::logic_error);
}

TEST(processing_element, registers_and_port_widths_are_parameters) {
    bench b({{"e.dsp.mreg", "0"}, {"e.port.m.width_bytes", "8"}, {"e.port.m.latency_cycles", "2"}});
    test_element e("e", config::scope(b.reg, "e"), b.mem);
    const models::cpe::processing_element& base = e;
    EXPECT_EQ(base.slice(0).latency(), 2u); // AREG/BREG, PREG
    EXPECT_EQ(base.port(0).width_bytes(), 8u);
    EXPECT_EQ(base.port(0).latency(), 2u);
    int64_t sum = 0;
    EXPECT_EQ(e.mac(0, {2, 3}, {5, 7}, sum), 1u + 2u);
    EXPECT_EQ(sum, 31);
}

TEST(processing_element, a_bad_port_width_names_its_key) {
    bench b({{"e.port.m.width_bytes", "3"}});
    try {
        test_element e("e", config::scope(b.reg, "e"), b.mem);
        FAIL() << "a 3-byte port was accepted";
    } catch (const config::error& e) {
        EXPECT_TRUE(contains(e.what(), "e.port.m.width_bytes = 3")) << e.what();
    }
}

TEST(mailbox_link, words_arrive_in_order_and_a_full_fifo_holds_the_sender) {
    // Depth 2, AXI4-Lite accesses of 2 cycles (10 ns each at 100 MHz). The receiver starts at
    // cycle 100: the sender writes two words (cycles 0-2, 2-4), then waits for room until the
    // first read (which takes the word at cycle 100, its access ending at 102).
    bench b({{"box.depth", "2"}});
    models::apply_global_quantum(b.reg);
    // Links are made during elaboration inside a module (their sockets are its children).
    struct rig : sc_core::sc_module {
        models::mailbox box;
        test_element tx, rx;
        models::cpe::mailbox_link &out, &in;
        rig(const sc_core::sc_module_name& n, bench& b)
            : sc_module(n), box("box", config::scope(b.reg, "box")),
              tx("tx", config::scope(b.reg, "tx"), b.mem),
              rx("rx", config::scope(b.reg, "rx"), b.mem), out(tx.add_mailbox("tx_out", box, 0)),
              in(rx.add_mailbox("rx_in", box, 1)) {}
    } r("rig", b);
    test_element &tx = r.tx, &rx = r.rx;
    models::cpe::mailbox_link &out = r.out, &in = r.in;
    models::mailbox& box = r.box;
    std::vector<uint64_t> sent_at;
    std::vector<uint32_t> got;
    tx.run([&] {
        for (uint32_t w = 1; w <= 4; ++w) {
            out.send(w * 11);
            sent_at.push_back(tx.now());
        }
    });
    rx.run([&] {
        rx.wait_until(100);
        for (int i = 0; i < 4; ++i) got.push_back(in.receive());
    });
    sc_core::sc_start();
    EXPECT_EQ(got, (std::vector<uint32_t>{11, 22, 33, 44}));
    ASSERT_EQ(sent_at.size(), 4u);
    EXPECT_EQ(sent_at[0], 2u);
    EXPECT_EQ(sent_at[1], 4u);
    EXPECT_GE(sent_at[2], 102u); // room only once the receiver read
    EXPECT_EQ(box.stat("words"), 4u);
}
