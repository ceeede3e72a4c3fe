// FSL link: order and control bit, blocking on empty/full, non-blocking failures, timing per
// parameter, and temporal decoupling (either side ahead of SystemC time).
#include "models/fsl/fsl_link.hpp"

#include <gtest/gtest.h>

#include <systemc>
#include <vector>

using lnt::models::fsl_link;
using lnt::models::fsl_word;
using lnt::models::timeline;
using sc_core::SC_NS;
using sc_core::sc_time;

namespace {

constexpr double ns_per_cycle = 10.0; // 100 MHz default
sc_time cyc(double n) {
    return sc_time(n * ns_per_cycle, SC_NS);
}
double in_cycles(const sc_time& t) {
    return t.to_seconds() * 1e9 / ns_per_cycle;
}

struct bench {
    lnt::config::registry reg;
    explicit bench(std::initializer_list<std::pair<const char*, const char*>> sets = {}) {
        for (const auto& [k, v] : sets) reg.set(k, v, "test");
        lnt::models::apply_global_quantum(reg);
    }
    lnt::config::scope scope() { return lnt::config::scope(reg, "fsl"); }
};

template <class F>
void spawn(const char* name, F f) {
    sc_core::sc_spawn(f, name);
}

TEST(link, order_and_control_bit_across_more_than_depth) {
    bench b;
    fsl_link link("link", b.scope());
    std::vector<fsl_word> got;
    spawn("writer", [&] {
        timeline t;
        for (uint32_t i = 0; i < 50; ++i) link.put({i * 7, i % 3 == 0}, t);
    });
    spawn("reader", [&] {
        timeline t;
        for (int i = 0; i < 50; ++i) got.push_back(link.get(t));
    });
    sc_core::sc_start();
    ASSERT_EQ(got.size(), 50u);
    for (uint32_t i = 0; i < 50; ++i) {
        EXPECT_EQ(got[i].data, i * 7) << i;
        EXPECT_EQ(got[i].control, i % 3 == 0) << i;
    }
    EXPECT_EQ(link.words(), 50u);
    EXPECT_EQ(link.size(), 0u);
    b.reg.check_all_used();
}

TEST(link, blocking_get_on_empty_waits_for_the_put) {
    bench b;
    fsl_link link("link", b.scope());
    sc_time done;
    fsl_word w;
    spawn("reader", [&] {
        timeline t;
        w = link.get(t);
        done = t.now();
    });
    spawn("writer", [&] {
        sc_core::wait(cyc(100));
        timeline t;
        link.put({0xABCD, true}, t);
    });
    sc_core::sc_start();
    EXPECT_EQ(w.data, 0xABCDu);
    EXPECT_TRUE(w.control);
    // Put starts at 100, readable at 101 (latency 1), get takes 2 cycles.
    EXPECT_DOUBLE_EQ(in_cycles(done), 103.0);
    EXPECT_EQ(link.empty_stall_cycles(), 101u);
    EXPECT_EQ(link.full_stall_cycles(), 0u);
}

TEST(link, blocking_put_on_full_waits_for_a_get) {
    bench b({{"fsl.depth", "4"}});
    fsl_link link("link", b.scope());
    sc_time done;
    spawn("writer", [&] {
        timeline t;
        for (uint32_t i = 0; i < 5; ++i) link.put({i, false}, t);
        done = t.now();
    });
    spawn("reader", [&] {
        sc_core::wait(cyc(50));
        timeline t;
        EXPECT_EQ(link.get(t).data, 0u);
    });
    sc_core::sc_start();
    // Puts at 0..3 fill the FIFO; the get at 50 frees a slot at 51; the 5th put ends at 52.
    EXPECT_DOUBLE_EQ(in_cycles(done), 52.0);
    EXPECT_EQ(link.full_stall_cycles(), 47u);
    EXPECT_EQ(link.size(), 4u);
}

TEST(link, non_blocking_fails_when_empty_full_or_not_yet_readable) {
    bench b({{"fsl.depth", "4"}, {"fsl.latency_cycles", "2"}});
    fsl_link link("link", b.scope());
    spawn("cpu", [&] {
        timeline t;
        fsl_word w;
        EXPECT_FALSE(link.nget(w, t)); // empty
        EXPECT_DOUBLE_EQ(in_cycles(t.now()), 2.0);
        for (uint32_t i = 0; i < 4; ++i) EXPECT_TRUE(link.nput({i, false}, t)) << i;
        EXPECT_FALSE(link.nput({99, false}, t)); // full
        EXPECT_DOUBLE_EQ(in_cycles(t.now()), 7.0);
        EXPECT_TRUE(link.nget(w, t)); // the word put at 2 is readable from 4
        EXPECT_EQ(w.data, 0u);
        EXPECT_TRUE(link.nput({4, true}, t)); // slot freed at 8, we are at 9
        // Drain: words 1..3 then 4, put at 9, readable at 11.
        for (uint32_t i = 1; i < 4; ++i) {
            EXPECT_TRUE(link.nget(w, t));
            EXPECT_EQ(w.data, i);
        }
        EXPECT_DOUBLE_EQ(in_cycles(t.now()), 16.0);
        EXPECT_TRUE(link.nget(w, t));
        EXPECT_EQ(w, (fsl_word{4, true}));
    });
    sc_core::sc_start();
    EXPECT_EQ(link.stat("nput_failures"), 1u);
    EXPECT_EQ(link.stat("nget_failures"), 1u);
}

TEST(link, non_blocking_get_before_the_word_is_readable_fails) {
    bench b({{"fsl.latency_cycles", "2"}});
    fsl_link link("link", b.scope());
    spawn("writer", [&] {
        timeline t;
        link.put({1, false}, t); // at 0, readable at 2
    });
    spawn("reader", [&] {
        sc_core::wait(sc_core::SC_ZERO_TIME); // after the writer in simulation order
        timeline t;
        fsl_word w;
        EXPECT_FALSE(link.nget(w, t)); // at 0
        EXPECT_TRUE(link.nget(w, t));  // at 2
        EXPECT_EQ(w.data, 1u);
    });
    sc_core::sc_start();
}

TEST(link, back_to_back_timing_follows_the_parameters) {
    bench b;
    fsl_link link("link", b.scope());
    sc_time wdone, rdone;
    constexpr int n = 8;
    spawn("writer", [&] {
        timeline t;
        for (uint32_t i = 0; i < n; ++i) link.put({i, false}, t);
        wdone = t.now();
    });
    spawn("reader", [&] {
        timeline t;
        for (int i = 0; i < n; ++i) link.get(t);
        rdone = t.now();
    });
    sc_core::sc_start();
    EXPECT_DOUBLE_EQ(in_cycles(wdone), n * 1.0); // put 1 cycle each
    // Word 0 readable at 1, then the reader is the bottleneck at 2 cycles a get.
    EXPECT_DOUBLE_EQ(in_cycles(rdone), 1.0 + 2.0 * n);
}

TEST(link, slower_parameters_slow_the_transfer) {
    bench b({{"fsl.latency_cycles", "2"}, {"fsl.get_cycles", "3"}, {"fsl.put_cycles", "4"}});
    fsl_link link("link", b.scope());
    sc_time wdone, rdone;
    constexpr int n = 6;
    spawn("writer", [&] {
        timeline t;
        for (uint32_t i = 0; i < n; ++i) link.put({i, false}, t);
        wdone = t.now();
    });
    spawn("reader", [&] {
        timeline t;
        for (int i = 0; i < n; ++i) link.get(t);
        rdone = t.now();
    });
    sc_core::sc_start();
    EXPECT_DOUBLE_EQ(in_cycles(wdone), 4.0 * n);
    // Writer-bound: the last put starts at 4(n-1), readable 2 later, get 3 cycles.
    EXPECT_DOUBLE_EQ(in_cycles(rdone), 4.0 * (n - 1) + 2 + 3);
}

TEST(link, decoupled_reader_ahead_of_writer_keeps_its_local_time) {
    bench b;
    fsl_link link("link", b.scope());
    sc_time rdone, wdone;
    spawn("reader", [&] {
        timeline t;
        t.advance(cyc(30)); // within the quantum: no sync, SystemC time still 0
        link.get(t);
        rdone = t.now();
    });
    spawn("writer", [&] {
        timeline t;
        t.advance(cyc(5));
        link.put({7, false}, t);
        wdone = t.now();
    });
    sc_core::sc_start();
    EXPECT_DOUBLE_EQ(in_cycles(rdone), 32.0); // the word was there at 6, read at 30
    EXPECT_DOUBLE_EQ(in_cycles(wdone), 6.0);
    EXPECT_EQ(link.empty_stall_cycles(), 0u);
}

TEST(link, decoupled_writer_ahead_of_reader_delays_the_get) {
    bench b;
    fsl_link link("link", b.scope());
    sc_time rdone;
    spawn("writer", [&] {
        timeline t;
        t.advance(cyc(40));
        link.put({7, false}, t); // SystemC time 0, local 40
    });
    spawn("reader", [&] {
        timeline t;
        t.advance(cyc(3));
        link.get(t);
        rdone = t.now();
    });
    sc_core::sc_start();
    EXPECT_DOUBLE_EQ(in_cycles(rdone), 43.0); // readable at 41, 2-cycle get
    EXPECT_EQ(link.empty_stall_cycles(), 38u);
}

} // namespace

TEST(cycle_counter, equals_the_rounded_up_division_it_replaces) {
    // Periods of the clocks in use (100, 150, 125 MHz in ps) and odd ones; times on, just
    // before and just after every multiple in a range, and far out (beyond a double's 52 bits).
    for (const uint64_t period :
         {10000ull, 6667ull, 8000ull, 1ull, 2ull, 3ull, 999983ull, (1ull << 32) + 3}) {
        const lnt::models::cycle_counter count(sc_time::from_value(period));
        const auto expected = [&](uint64_t v) { return (v + period - 1) / period; };
        for (uint64_t k = 0; k < 3000; ++k)
            for (const uint64_t v : {k * period, k * period + 1, k * period + period - 1}) {
                ASSERT_EQ(count(sc_time::from_value(v)), expected(v)) << period << " " << v;
            }
        for (const uint64_t v :
             {(1ull << 32) - period, (1ull << 32) - 1, 1ull << 32, (1ull << 33) + 7,
              (1ull << 52) - 1, 1ull << 52, (1ull << 60) + 12345})
            EXPECT_EQ(count(sc_time::from_value(v)), expected(v)) << period << " " << v;
    }
}
