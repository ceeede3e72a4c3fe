// Camera: frames land in the right buffers with the right data, at the frame rate and the
// time the pixel rate and the bus imply.
#include "models/axi/axi_interconnect.hpp"
#include "models/camera/camera.hpp"
#include "models/memory/ddr.hpp"

#include <gtest/gtest.h>

using namespace lnt;
using namespace lnt::models;
using sc_core::sc_time;

namespace {
constexpr uint64_t ddr_base = 0x8000'0000;

std::vector<uint8_t> make_frame(const camera& cam, uint8_t seed) {
    std::vector<uint8_t> f(cam.frame_bytes());
    for (size_t i = 0; i < f.size(); ++i) f[i] = static_cast<uint8_t>(i * 31 + seed);
    return f;
}
} // namespace

TEST(camera, writes_frames_into_ring_at_frame_rate) {
    config::registry reg;
    // A small frame keeps the test fast; fps high so three frames take 3 ms.
    reg.set("cam.width", "32", "test");
    reg.set("cam.height", "8", "test");
    reg.set("cam.fps", "1000", "test");
    camera cam("cam", config::scope(reg, "cam"));
    axi_interconnect xbar("xbar", config::scope(reg, "xbar"), 1, 1);
    ddr mem("ddr", config::scope(reg, "ddr"));
    cam.m_axi.socket.bind(xbar.master_port(0));
    xbar.slave_port(0).bind(mem.socket());
    xbar.map(0, ddr_base, mem.size(), "ddr");

    const auto f0 = make_frame(cam, 1), f1 = make_frame(cam, 2), f2 = make_frame(cam, 3);
    cam.push_frame(f0);
    cam.push_frame(f1);
    cam.push_frame(f2);
    EXPECT_THROW(cam.push_frame(std::vector<uint8_t>(5)), std::invalid_argument);
    std::vector<frame_info> seen;
    std::vector<std::vector<uint8_t>> in_ddr;
    cam.on_frame_ready([&](const frame_info& fi) {
        seen.push_back(fi);
        std::vector<uint8_t> got(cam.frame_bytes());
        mem.peek(fi.address - ddr_base, got.data(), got.size());
        in_ddr.push_back(got);
    });
    sc_core::sc_start();

    ASSERT_EQ(seen.size(), 3u);
    EXPECT_EQ(in_ddr[0], f0);
    EXPECT_EQ(in_ddr[1], f1);
    EXPECT_EQ(in_ddr[2], f2);
    EXPECT_EQ(seen[0].address, ddr_base);
    EXPECT_EQ(seen[1].address, ddr_base + 4096); // 768-byte frame, buffers 4 KB apart
    EXPECT_EQ(seen[2].address, ddr_base);        // ring of 2
    // Expected ready time: the last burst is written once its last pixel has arrived (the
    // bus keeps up at this pixel rate), plus the crossbar's AW + W + B and DDR's write time.
    const auto& x = xbar.timing();
    const uint64_t last_burst = cam.frame_bytes() % cam.burst_bytes() == 0
                                    ? cam.burst_bytes()
                                    : cam.frame_bytes() % cam.burst_bytes();
    const sc_time write = xbar.cycles(x.addr_cycles + x.w_cycles + x.b_cycles +
                                      mem.nominal_cycles(tlm::TLM_WRITE_COMMAND, last_burst));
    for (uint64_t n = 0; n < 3; ++n) {
        EXPECT_EQ(seen[n].index, n);
        EXPECT_EQ(seen[n].start, cam.frame_period() * double(n));
        EXPECT_EQ(seen[n].ready, seen[n].start + cam.capture_time(cam.frame_bytes()) + write);
    }
    EXPECT_EQ(cam.frames_written(), 3u);
}

TEST(camera, default_frame_is_vga_at_15fps) {
    config::registry reg;
    camera cam("cam", config::scope(reg, "cam"));
    EXPECT_EQ(cam.frame_bytes(), 640u * 480 * 3);
    EXPECT_EQ(cam.frame_period(), sc_time(1.0 / 15, sc_core::SC_SEC));
    // Capturing a VGA frame at the pixel rate fits the period.
    EXPECT_LT(cam.capture_time(cam.frame_bytes()), cam.frame_period());
    EXPECT_EQ(cam.buffer_for_frame(3), cam.buffer_address(1));
}
