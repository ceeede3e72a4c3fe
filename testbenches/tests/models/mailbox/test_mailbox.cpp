// Mailbox: FIFO order across sides, status and error bits, thresholds, interrupts.
#include "models/common/initiator.hpp"
#include "models/mailbox/mailbox.hpp"
#include "testbenches/tests/models/common/tlm_helpers.hpp"

#include <gtest/gtest.h>

using namespace lnt;
using namespace lnt::models;
using test::call;

namespace {
uint32_t rd(mailbox& mb, unsigned side, uint32_t reg) {
    uint32_t v = 0xffffffff;
    const auto r = call(mb.side(side), tlm::TLM_READ_COMMAND, reg, &v, 4);
    EXPECT_EQ(r.status, tlm::TLM_OK_RESPONSE) << r.message;
    return v;
}
void wr(mailbox& mb, unsigned side, uint32_t reg, uint32_t v) {
    const auto r = call(mb.side(side), tlm::TLM_WRITE_COMMAND, reg, &v, 4);
    EXPECT_EQ(r.status, tlm::TLM_OK_RESPONSE) << r.message;
}
} // namespace

TEST(mailbox, words_cross_in_order_with_register_latency) {
    config::registry reg;
    mailbox mb("mbox", config::scope(reg, "mbox"));
    uint32_t v = 5;
    const auto r = call(mb.side(0), tlm::TLM_WRITE_COMMAND, mailbox::WRITE, &v, 4);
    EXPECT_EQ(r.delay, mb.cycles(2));
    wr(mb, 0, mailbox::WRITE, 6);
    EXPECT_EQ(rd(mb, 1, mailbox::STATUS) & mailbox::STATUS_EMPTY, 0u);
    EXPECT_NE(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_EMPTY, 0u); // nothing for side 0
    EXPECT_EQ(rd(mb, 1, mailbox::READ), 5u);
    EXPECT_EQ(rd(mb, 1, mailbox::READ), 6u);
    EXPECT_NE(rd(mb, 1, mailbox::STATUS) & mailbox::STATUS_EMPTY, 0u);
}

TEST(mailbox, full_and_empty_set_error_bits_without_blocking) {
    config::registry reg;
    reg.set("mbox.depth", "4", "test");
    mailbox mb("mbox", config::scope(reg, "mbox"));
    for (uint32_t k = 0; k < 4; ++k) wr(mb, 0, mailbox::WRITE, k);
    EXPECT_NE(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_FULL, 0u);
    EXPECT_EQ(rd(mb, 0, mailbox::ERROR), 0u);
    wr(mb, 0, mailbox::WRITE, 99); // dropped
    EXPECT_EQ(rd(mb, 0, mailbox::ERROR), mailbox::ERROR_FULL);
    EXPECT_EQ(rd(mb, 0, mailbox::ERROR), 0u); // cleared by reading
    for (uint32_t k = 0; k < 4; ++k) EXPECT_EQ(rd(mb, 1, mailbox::READ), k);
    EXPECT_EQ(rd(mb, 1, mailbox::READ), 0u); // empty
    EXPECT_EQ(rd(mb, 1, mailbox::ERROR), mailbox::ERROR_EMPTY);
    EXPECT_EQ(mb.stat("write_full_errors"), 1u);
    EXPECT_EQ(mb.stat("read_empty_errors"), 1u);
    EXPECT_NE(rd(mb, 1, mailbox::IS) & mailbox::INT_ERR, 0u);
}

TEST(mailbox, thresholds_drive_status_and_interrupt_status) {
    config::registry reg;
    mailbox mb("mbox", config::scope(reg, "mbox"));
    wr(mb, 1, mailbox::RIT, 2); // RTA when more than 2 words wait for side 1
    wr(mb, 0, mailbox::SIT, 1); // STA while side 0's send FIFO holds at most 1
    wr(mb, 0, mailbox::IS, 0x7);
    wr(mb, 1, mailbox::IS, 0x7);
    for (uint32_t k = 0; k < 3; ++k) {
        EXPECT_EQ(rd(mb, 1, mailbox::STATUS) & mailbox::STATUS_RTA, 0u) << k;
        wr(mb, 0, mailbox::WRITE, k);
    }
    EXPECT_NE(rd(mb, 1, mailbox::STATUS) & mailbox::STATUS_RTA, 0u);
    EXPECT_EQ(rd(mb, 1, mailbox::IS), mailbox::INT_RTA);
    EXPECT_EQ(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_STA, 0u); // 3 > SIT
    rd(mb, 1, mailbox::READ);
    rd(mb, 1, mailbox::READ);
    EXPECT_NE(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_STA, 0u);
    EXPECT_EQ(rd(mb, 0, mailbox::IS), mailbox::INT_STA);
    EXPECT_EQ(rd(mb, 0, mailbox::IP), 0u); // not enabled
}

namespace {
class cpu : public component {
  public:
    initiator_port port{"port", *this};
    cpu(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {}
};
} // namespace

TEST(mailbox, receive_interrupt_wakes_the_other_side) {
    config::registry reg;
    mailbox mb("mbox", config::scope(reg, "mbox"));
    cpu pu0("pu0", config::scope(reg, "pu0")), pu1("pu1", config::scope(reg, "pu1"));
    pu0.port.socket.bind(mb.side(0));
    pu1.port.socket.bind(mb.side(1));
    sc_core::sc_time sent_at, woke_at;
    uint32_t got = 0;
    sc_core::sc_spawn([&] { // receiver: RTA interrupt on the first word
        pu1.port.write32(mailbox::RIT, 0);
        pu1.port.write32(mailbox::IE, mailbox::INT_RTA);
        pu1.port.time().sync();
        sc_core::wait(mb.irq(1).posedge_event());
        woke_at = sc_core::sc_time_stamp();
        got = pu1.port.read32(mailbox::READ);
        pu1.port.write32(mailbox::IS, mailbox::INT_RTA);
        pu1.port.time().sync();
        EXPECT_FALSE(mb.irq(1).read());
    });
    sc_core::sc_spawn([&] { // sender: works 100 cycles, then sends
        pu0.port.time().advance(pu0.cycles(100));
        pu0.port.time().sync();
        sent_at = sc_core::sc_time_stamp();
        pu0.port.write32(mailbox::WRITE, 0xcafe);
    });
    sc_core::sc_start();
    EXPECT_EQ(got, 0xcafeu);
    EXPECT_EQ(woke_at, sent_at); // the signal rises in the delta after the write
    EXPECT_EQ(mb.pending(1), 0u);
}

// The FIFO holds exactly `depth` words, depth 1 included: the next write is refused.
class depth_test : public ::testing::TestWithParam<int> {};
TEST_P(depth_test, fifo_holds_exactly_depth_words) {
    const auto depth = static_cast<uint32_t>(GetParam());
    config::registry reg;
    reg.set("mbox.depth", std::to_string(depth), "test");
    mailbox mb("mbox", config::scope(reg, "mbox"));
    for (uint32_t k = 0; k < depth; ++k) {
        EXPECT_EQ(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_FULL, 0u) << k;
        wr(mb, 0, mailbox::WRITE, k);
    }
    EXPECT_NE(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_FULL, 0u);
    wr(mb, 0, mailbox::WRITE, 1000); // refused
    EXPECT_EQ(rd(mb, 0, mailbox::ERROR), mailbox::ERROR_FULL);
    EXPECT_EQ(mb.pending(1), depth);
    EXPECT_EQ(mb.stat("s0_to_s1.max_level"), depth);
    EXPECT_EQ(rd(mb, 1, mailbox::READ), 0u);
    EXPECT_EQ(rd(mb, 0, mailbox::STATUS) & mailbox::STATUS_FULL, 0u); // room for one again
    wr(mb, 0, mailbox::WRITE, depth);
    for (uint32_t k = 1; k <= depth; ++k) EXPECT_EQ(rd(mb, 1, mailbox::READ), k);
    EXPECT_EQ(mb.stat("write_full_errors"), 1u);
}
INSTANTIATE_TEST_SUITE_P(mailbox, depth_test, ::testing::Values(1, 2, 16, 32));

// A receiver that sleeps on RTA (RIT 0) and a sender that sleeps on STA (SIT = depth - 1) when
// the FIFO is full, both with the acknowledge-first protocol: every word arrives in order, the
// sender wakes exactly when the receiver's read makes room, the receiver when a word lands.
TEST(mailbox, firmware_sleeping_on_both_thresholds_loses_no_wakeup) {
    constexpr uint32_t depth = 2, words = 7;
    config::registry reg;
    reg.set("mbox.depth", std::to_string(depth), "test");
    mailbox mb("mbox", config::scope(reg, "mbox"));
    cpu pu0("pu0", config::scope(reg, "pu0")), pu1("pu1", config::scope(reg, "pu1"));
    pu0.port.socket.bind(mb.side(0));
    pu1.port.socket.bind(mb.side(1));
    const auto sleep = [&](cpu& c, unsigned side) {
        c.port.time().sync();
        if (!mb.irq(side).read()) sc_core::wait(mb.irq(side).posedge_event());
        return sc_core::sc_time_stamp();
    };
    std::vector<uint32_t> got;
    std::vector<sc_core::sc_time> read_at, sender_woke;
    sc_core::sc_spawn([&] { // sender: all words as fast as the FIFO takes them
        pu0.port.write32(mailbox::SIT, depth - 1);
        pu0.port.write32(mailbox::IE, mailbox::INT_STA);
        for (uint32_t k = 0; k < words; ++k) {
            for (;;) {
                pu0.port.write32(mailbox::IS, mailbox::INT_STA); // acknowledge first
                if (!(pu0.port.read32(mailbox::STATUS) & mailbox::STATUS_FULL)) break;
                sender_woke.push_back(sleep(pu0, 0));
            }
            pu0.port.write32(mailbox::WRITE, 100 + k);
        }
    });
    sc_core::sc_spawn([&] { // receiver: takes one word every 500 ns, sleeping when empty
        pu1.port.write32(mailbox::IE, mailbox::INT_RTA);
        while (got.size() < words) {
            pu1.port.write32(mailbox::IS, mailbox::INT_RTA);
            if (pu1.port.read32(mailbox::STATUS) & mailbox::STATUS_EMPTY) {
                sleep(pu1, 1);
                continue;
            }
            pu1.port.time().advance(sc_core::sc_time(500, sc_core::SC_NS));
            pu1.port.time().sync();
            read_at.push_back(sc_core::sc_time_stamp());
            got.push_back(pu1.port.read32(mailbox::READ));
        }
    });
    sc_core::sc_start();
    ASSERT_EQ(got.size(), words);
    for (uint32_t k = 0; k < words; ++k) EXPECT_EQ(got[k], 100 + k);
    // The sender fills the FIFO, then sleeps once per word it still has: it wakes at the read
    // that takes the level from depth to depth - 1 (reads 0 .. words - depth - 1).
    ASSERT_EQ(sender_woke.size(), words - depth);
    for (size_t k = 0; k < sender_woke.size(); ++k) EXPECT_EQ(sender_woke[k], read_at[k]);
    EXPECT_EQ(mb.stat("s0_to_s1.max_level"), depth);
    EXPECT_EQ(mb.stat("write_full_errors"), 0u);
    EXPECT_EQ(mb.stat("read_empty_errors"), 0u);
    // The line rises at every read from a full FIFO: the ones the sender slept on, and the one
    // after its last word (nobody waits for it then).
    EXPECT_EQ(mb.stat("s0.irq_raised"), words - depth + 1);
}
