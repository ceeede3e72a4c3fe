// Camera: frames land in the ring's buffers with the right data, at the frame rate and the time
// the pixel rate, the camera clock and the bus imply; the ring's stall and drop policies follow
// the consumer's releases; registers and the frame-ready interrupt.
#include "models/axi/axi_interconnect.hpp"
#include "models/camera/camera.hpp"
#include "models/common/initiator.hpp"
#include "models/memory/ddr.hpp"
#include "testbenches/tests/models/common/tlm_helpers.hpp"

#include <functional>
#include <gtest/gtest.h>
#include <memory>

using namespace lnt;
using namespace lnt::models;
using sc_core::sc_time;

namespace {
constexpr uint64_t ddr_base = 0x8000'0000, cam_regs = 0x4000'0000;

uint8_t pixel_byte(uint64_t frame, size_t i) {
    return static_cast<uint8_t>(i * 31 + frame * 7 + 1);
}

// A register-programming master (the consumer's firmware in miniature).
class cpu : public test::programmed_master<cpu> {
  public:
    using programmed_master::programmed_master;
    uint32_t rd(uint32_t r) { return port.read32(cam_regs + r); }
    void wr(uint32_t r, uint32_t v) { port.write32(cam_regs + r, v); }
    // Waits until absolute time `t`, then writes RELEASE.
    void release_at(const sc_time& t) {
        port.time().advance_to(t);
        wr(camera::RELEASE, 0);
    }
};

// Camera and cpu on a crossbar with DDR and the camera's registers; a 32×8 frame (768 bytes)
// at 1000 fps keeps runs short. The source serves `frames` frames.
struct bench {
    config::registry reg;
    std::unique_ptr<camera> cam;
    std::unique_ptr<axi_interconnect> xbar;
    std::unique_ptr<ddr> mem;
    std::unique_ptr<cpu> cpu0;
    std::vector<uint64_t> asked; // indices the source was asked for

    bench(uint64_t frames, const std::vector<std::pair<std::string, std::string>>& sets = {}) {
        reg.set("cam.width", "32", "test");
        reg.set("cam.height", "8", "test");
        reg.set("cam.fps", "1000", "test");
        for (const auto& [k, v] : sets) reg.set(k, v, "test");
        cam = std::make_unique<camera>("cam", config::scope(reg, "cam"));
        xbar = std::make_unique<axi_interconnect>("xbar", config::scope(reg, "xbar"), 2, 2);
        mem = std::make_unique<ddr>("ddr", config::scope(reg, "ddr"));
        cpu0 = std::make_unique<cpu>("cpu", config::scope(reg, "cpu"));
        cam->m_axi.socket.bind(xbar->master_port(0));
        cpu0->port.socket.bind(xbar->master_port(1));
        xbar->slave_port(0).bind(mem->socket());
        xbar->slave_port(1).bind(cam->s_axi_lite);
        xbar->map(0, ddr_base, mem->size(), "ddr");
        xbar->map(1, cam_regs, 0x1000, "camera");
        cam->set_source([this, frames](uint64_t n, std::vector<uint8_t>& rgb) {
            asked.push_back(n);
            if (n >= frames) return false;
            for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = pixel_byte(n, i);
            return true;
        });
    }

    // From a frame's capture start to its last write's completion when the bus keeps up: the
    // last burst goes out at the first camera clock edge after the frame's last pixel, then the
    // crossbar's AW + W + B and DDR's write time.
    sc_time capture_to_ready(const sc_time& start) const {
        const auto& x = xbar->timing();
        const uint64_t fb = cam->frame_bytes(), bb = cam->burst_bytes();
        const uint64_t last_burst = fb % bb == 0 ? bb : fb % bb;
        const sc_time write =
            xbar->cycles(x.addr_cycles + x.w_cycles + x.b_cycles +
                         mem->nominal_cycles(tlm::TLM_WRITE_COMMAND, unsigned(last_burst)));
        const uint64_t p = cam->clock_period().value();
        const uint64_t last_pixel = (start + cam->capture_time(fb)).value();
        return sc_time::from_value((last_pixel + p - 1) / p * p) + write - start;
    }

    bool frame_in_ddr(const frame_info& fi) const {
        std::vector<uint8_t> got(cam->frame_bytes());
        mem->peek(fi.address - ddr_base, got.data(), got.size());
        for (size_t i = 0; i < got.size(); ++i)
            if (got[i] != pixel_byte(fi.index, i)) return false;
        return true;
    }
};
} // namespace

TEST(camera, writes_frames_into_ring_at_frame_rate) {
    bench b(3);
    std::vector<frame_info> seen;
    std::vector<bool> intact;
    b.cam->on_frame_ready([&](const frame_info& fi) {
        seen.push_back(fi);
        intact.push_back(b.frame_in_ddr(fi));
    });
    sc_core::sc_start();

    ASSERT_EQ(seen.size(), 3u);
    for (uint64_t n = 0; n < 3; ++n) {
        EXPECT_TRUE(intact[n]) << "frame " << n;
        EXPECT_EQ(seen[n].index, n);
        EXPECT_EQ(seen[n].buffer, n); // default ring of 3: no release needed for 3 frames
        EXPECT_EQ(seen[n].address, ddr_base + n * 4096); // 768-byte frame, buffers 4 KB apart
        EXPECT_EQ(seen[n].due, b.cam->frame_period() * double(n));
        EXPECT_EQ(seen[n].start, seen[n].due);
        EXPECT_EQ(seen[n].ready, seen[n].start + b.capture_to_ready(seen[n].start));
    }
    EXPECT_EQ(b.cam->frames_written(), 3u);
    EXPECT_TRUE(b.cam->stream_ended());
    EXPECT_EQ(b.asked, (std::vector<uint64_t>{0, 1, 2, 3})); // 3 frames, then the end
    EXPECT_EQ(b.cam->stat("stalled_frames"), 0u);
}

TEST(camera, defaults_are_vga_at_15fps_in_a_ring_of_3_that_stalls) {
    config::registry reg;
    camera cam("cam", config::scope(reg, "cam"));
    EXPECT_EQ(cam.frame_bytes(), 640u * 480 * 3);
    EXPECT_EQ(cam.frame_period(), sc_time(1.0 / 15, sc_core::SC_SEC));
    EXPECT_LT(cam.capture_time(cam.frame_bytes()), cam.frame_period());
    EXPECT_EQ(cam.buffers(), 3u);
    EXPECT_EQ(cam.ring_policy(), camera::policy::stall);
    EXPECT_EQ(cam.buffer_address(2), 0x80000000u + 2 * 921600u); // 921600 B: 225 pages
}

// Ring of 2, consumer releasing frame k at 2.5 ms × (k + 1): frame n (due at n ms) waits for
// the release of frame n - 2. Every frame is captured, in order, and the stall is recorded.
TEST(camera, stall_delays_capture_until_release_and_loses_no_frame) {
    constexpr uint64_t frames = 6;
    bench b(frames, {{"cam.buffers", "2"}});
    const sc_time ms(1, sc_core::SC_MS);
    const sc_time peek_ahead(50, sc_core::SC_US);
    const auto& x = b.xbar->timing();
    const sc_time forward = b.xbar->cycles(x.addr_cycles + x.w_cycles);
    const auto release_time = [&](uint64_t k) { return ms * (2.5 * double(k + 1)); };
    std::vector<uint32_t> index_seen;
    b.cpu0->program = [&](cpu& c) {
        for (uint64_t k = 0; k < frames; ++k) {
            c.port.time().advance_to(release_time(k) - peek_ahead);
            index_seen.push_back(c.rd(camera::FRAME_INDEX));
            c.release_at(release_time(k));
        }
    };
    std::vector<frame_info> seen;
    std::vector<bool> intact;
    b.cam->on_frame_ready([&](const frame_info& fi) {
        seen.push_back(fi);
        intact.push_back(b.frame_in_ddr(fi));
    });
    sc_core::sc_start();

    ASSERT_EQ(seen.size(), frames);
    EXPECT_TRUE(b.cam->dropped_frames().empty());
    sc_time stalled;
    uint64_t stalled_frames = 0;
    for (uint64_t n = 0; n < frames; ++n) {
        sc_time start = ms * double(n);
        if (n > 0) start = std::max(start, seen[n - 1].ready);
        if (n >= 2) start = std::max(start, release_time(n - 2) + forward);
        EXPECT_EQ(seen[n].index, n);
        EXPECT_EQ(index_seen[n], n);
        EXPECT_TRUE(intact[n]) << "frame " << n;
        EXPECT_EQ(seen[n].buffer, n % 2);
        EXPECT_EQ(seen[n].start, start) << "frame " << n;
        EXPECT_EQ(seen[n].ready, start + b.capture_to_ready(start)) << "frame " << n;
        if (start > seen[n].due) stalled += start - seen[n].due, ++stalled_frames;
    }
    EXPECT_EQ(stalled_frames, 4u); // frames 2..5 wait for a release
    EXPECT_EQ(b.cam->stat("stalled_frames"), stalled_frames);
    EXPECT_EQ(b.cam->stat("stall_cycles"), b.cam->cycles_in(stalled));
    EXPECT_EQ(b.cam->stat("releases"), frames);
}

// Ring of 2, drop policy, release j at 2.2 ms + 2.5 ms × j: a frame due while both buffers are
// held is skipped. The expected drops follow from the period and the release times.
TEST(camera, drop_skips_exactly_the_frames_that_arrive_into_a_full_ring) {
    constexpr uint64_t frames = 10, ring = 2;
    bench b(frames, {{"cam.buffers", "2"}, {"cam.policy", "drop"}});
    const sc_time ms(1, sc_core::SC_MS);
    const auto release_time = [&](uint64_t j) { return ms * (2.2 + 2.5 * double(j)); };
    // The ring in the test's own terms: captured frame c frees its buffer at release c (which
    // reaches the camera AW + W after the consumer issues it).
    const auto& x = b.xbar->timing();
    const sc_time forward = b.xbar->cycles(x.addr_cycles + x.w_cycles);
    std::vector<uint64_t> expect_dropped, expect_captured;
    for (uint64_t n = 0; n < frames; ++n) {
        const sc_time due = ms * double(n);
        const uint64_t c = expect_captured.size();
        if (c >= ring && release_time(c - ring) + forward > due)
            expect_dropped.push_back(n);
        else
            expect_captured.push_back(n);
    }
    ASSERT_EQ(expect_dropped, (std::vector<uint64_t>{2, 4, 6, 7, 9})); // the schedule's intent

    const sc_time peek_ahead(50, sc_core::SC_US);
    std::vector<uint32_t> index_seen;
    b.cpu0->program = [&](cpu& c) {
        for (uint64_t j = 0; j < expect_captured.size(); ++j) {
            c.port.time().advance_to(release_time(j) - peek_ahead);
            index_seen.push_back(c.rd(camera::FRAME_INDEX));
            c.release_at(release_time(j));
        }
        c.port.time().advance_to(ms * double(frames + 1));
        EXPECT_EQ(c.rd(camera::FRAMES_DROPPED), expect_dropped.size());
        EXPECT_EQ(c.rd(camera::FRAMES_WRITTEN), expect_captured.size());
        EXPECT_NE(c.rd(camera::STATUS) & camera::STATUS_END_OF_STREAM, 0u);
    };
    std::vector<frame_info> seen;
    std::vector<bool> intact;
    b.cam->on_frame_ready([&](const frame_info& fi) {
        seen.push_back(fi);
        intact.push_back(b.frame_in_ddr(fi));
    });
    sc_core::sc_start();

    EXPECT_EQ(b.cam->dropped_frames(), expect_dropped);
    EXPECT_EQ(b.cam->stat("dropped_frames"), expect_dropped.size());
    ASSERT_EQ(seen.size(), expect_captured.size());
    for (size_t c = 0; c < seen.size(); ++c) {
        EXPECT_EQ(seen[c].index, expect_captured[c]);
        EXPECT_EQ(index_seen[c], expect_captured[c]);
        EXPECT_EQ(seen[c].buffer, c % ring);
        EXPECT_EQ(seen[c].start, seen[c].due); // dropping never delays a frame
        EXPECT_TRUE(intact[c]) << "frame " << seen[c].index;
    }
    // Every index was offered to the source once, dropped ones included, then the end.
    ASSERT_EQ(b.asked.size(), frames + 1);
    for (uint64_t n = 0; n <= frames; ++n) EXPECT_EQ(b.asked[n], n);
}

TEST(camera, registers_answer_in_lite_cycles_and_flag_a_release_without_frame) {
    config::registry reg;
    reg.set("cam.lite_cycles", "3", "test");
    camera cam("cam", config::scope(reg, "cam"));
    uint32_t v = 0xffffffff;
    auto r = test::call(cam.s_axi_lite, tlm::TLM_READ_COMMAND, camera::STATUS, &v, 4);
    EXPECT_EQ(r.status, tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(r.delay, cam.cycles(3));
    EXPECT_EQ(r.delay, sc_time(30, sc_core::SC_NS)); // 3 cycles of the 100 MHz default clock
    EXPECT_EQ(v, 0u);                                // nothing written, nothing held
    r = test::call(cam.s_axi_lite, tlm::TLM_WRITE_COMMAND, camera::RELEASE, &v, 4, test::ns(100));
    EXPECT_EQ(r.delay, test::ns(100) + cam.cycles(3));
    test::call(cam.s_axi_lite, tlm::TLM_READ_COMMAND, camera::ISR, &v, 4);
    EXPECT_EQ(v, camera::INT_RELEASE_ERR);
    v = camera::INT_RELEASE_ERR;
    test::call(cam.s_axi_lite, tlm::TLM_WRITE_COMMAND, camera::ISR, &v, 4); // W1C
    test::call(cam.s_axi_lite, tlm::TLM_READ_COMMAND, camera::ISR, &v, 4);
    EXPECT_EQ(v, 0u);
    EXPECT_EQ(cam.stat("release_errors"), 1u);
    r = test::call(cam.s_axi_lite, tlm::TLM_WRITE_COMMAND, camera::STATUS, &v, 4);
    EXPECT_EQ(r.status, tlm::TLM_COMMAND_ERROR_RESPONSE); // read-only
    r = test::call(cam.s_axi_lite, tlm::TLM_READ_COMMAND, 0x40, &v, 4);
    EXPECT_EQ(r.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
}

// The camera's clock times its register slave and the edges its bursts start on: at 30 MHz
// the last burst waits for the edge after the last pixel.
TEST(camera, clock_mhz_sets_register_time_and_burst_edges) {
    bench b(1, {{"cam.clock_mhz", "30"}});
    uint32_t v = 0;
    const auto r = test::call(b.cam->s_axi_lite, tlm::TLM_READ_COMMAND, camera::STATUS, &v, 4);
    const uint64_t period_ps = 1000000 / 30; // 33.333 ns, at the 1 ps time resolution
    EXPECT_EQ(r.delay, sc_time::from_value(2 * period_ps));
    frame_info fi;
    b.cam->on_frame_ready([&](const frame_info& f) { fi = f; });
    sc_core::sc_start();
    // 256 pixels at 25 MHz = 10.24 us: not an edge of the 30 MHz clock; the next is 308 periods.
    const uint64_t last_pixel_ps = 256 * 40000;
    ASSERT_NE(last_pixel_ps % period_ps, 0u);
    const uint64_t edge_ps = (last_pixel_ps / period_ps + 1) * period_ps;
    const auto& x = b.xbar->timing();
    const sc_time write = b.xbar->cycles(x.addr_cycles + x.w_cycles + x.b_cycles +
                                         b.mem->nominal_cycles(tlm::TLM_WRITE_COMMAND, 64));
    EXPECT_EQ(fi.ready, sc_time::from_value(edge_ps) + write);
    EXPECT_GT(fi.ready, sc_time::from_value(last_pixel_ps) + write);
}

// A consumer that sleeps on the frame-ready interrupt: enable, wake at frame-ready, read the
// frame's index and address, acknowledge (W1C drops the line), release.
TEST(camera, frame_ready_interrupt_wakes_the_consumer_and_is_acknowledged) {
    constexpr uint64_t frames = 4;
    bench b(frames, {{"cam.buffers", "1"}});
    std::vector<sc_time> woke;
    std::vector<uint32_t> index, address, isr;
    std::vector<bool> line_after_ack;
    uint32_t final_status = 0;
    b.cpu0->program = [&](cpu& c) {
        c.wr(camera::IER, camera::INT_FRAME_READY);
        for (uint64_t k = 0; k < frames; ++k) {
            c.port.time().sync();
            if (!b.cam->irq().read()) sc_core::wait(b.cam->irq().posedge_event());
            woke.push_back(sc_core::sc_time_stamp());
            isr.push_back(c.rd(camera::ISR));
            index.push_back(c.rd(camera::FRAME_INDEX));
            address.push_back(c.rd(camera::FRAME_ADDR));
            c.wr(camera::ISR, camera::INT_FRAME_READY);
            c.port.time().sync();
            sc_core::wait(sc_core::SC_ZERO_TIME); // the signal updates a delta later
            line_after_ack.push_back(b.cam->irq().read());
            c.wr(camera::RELEASE, 0);
        }
        c.port.time().advance_to(sc_time(double(frames) + 0.5, sc_core::SC_MS));
        final_status = c.rd(camera::STATUS);
    };
    std::vector<frame_info> seen;
    b.cam->on_frame_ready([&](const frame_info& fi) { seen.push_back(fi); });
    sc_core::sc_start();

    ASSERT_EQ(seen.size(), frames);
    ASSERT_EQ(woke.size(), frames);
    for (uint64_t k = 0; k < frames; ++k) {
        EXPECT_EQ(woke[k], seen[k].ready); // the line rises when the last write completes
        EXPECT_EQ(isr[k], camera::INT_FRAME_READY);
        EXPECT_EQ(index[k], k);
        EXPECT_EQ(address[k], ddr_base); // ring of 1
        EXPECT_FALSE(line_after_ack[k]);
    }
    EXPECT_EQ(b.cam->stat("irq_raised"), frames);
    EXPECT_EQ(final_status, camera::STATUS_END_OF_STREAM);
}

TEST(camera, inconsistent_settings_are_errors_naming_the_parameter) {
    config::registry reg;
    reg.set("cam.burst_beats", "64", "test");
    reg.set("cam.base_address", "0x9ff00000", "test");
    camera cam("cam", config::scope(reg, "cam"));
    try {
        cam.check_ring_inside(ddr_base, 512u << 20, "ddr.size_bytes");
        ADD_FAILURE() << "ring outside DDR accepted";
    } catch (const config::error& e) {
        EXPECT_NE(std::string(e.what()).find("cam.base_address"), std::string::npos) << e.what();
    }
    cam.check_ring_inside(0x8000'0000, 1u << 30, "ddr.size_bytes"); // fits in 1 GB
    EXPECT_THROW(cam.check_burst_fits(32, "xbar.max_burst_beats"), config::error);
    cam.check_burst_fits(64, "xbar.max_burst_beats");

    config::registry big;
    big.set("cam2.buffers", "64", "test");
    big.set("cam2.base_address", "0xfe000000", "test");
    try {
        camera c2("cam2", config::scope(big, "cam2"));
        ADD_FAILURE() << "ring past 4 GB accepted";
    } catch (const config::error& e) {
        EXPECT_NE(std::string(e.what()).find("cam2.buffers"), std::string::npos) << e.what();
    }
}
