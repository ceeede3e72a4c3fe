#include "models/camera/camera.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <sysc/kernel/sc_dynamic_processes.h>

namespace lnt::models {

camera::camera(const sc_core::sc_module_name& name, const config::scope& params)
    : component(name, params) {
    width_ = static_cast<uint64_t>(
        params.get_int("width", 640, 1, 8192, "frame width in pixels (paper: 640 × 480 frames)"));
    height_ = static_cast<uint64_t>(
        params.get_int("height", 480, 1, 8192, "frame height in pixels (paper: 640 × 480)"));
    const double fps = params.get_real("fps", 15.0, 0.1, 1000.0,
                                       "frame rate (architecture.md: 15 fps, 66.7 ms period)");
    pixel_rate_mhz_ = params.get_real(
        "pixel_rate_mhz", 25.0, 0.1, 1000.0,
        "pixels captured per microsecond (estimate: a VGA sensor's 25 MHz pixel clock)");
    buffers_ = static_cast<uint64_t>(params.get_int("buffers", 2, 1, 64,
                                                    "frame buffers in the ring (estimate: double "
                                                    "buffering)"));
    base_ = static_cast<uint64_t>(params.get_int("base_address", 0x80000000LL, 0,
                                                 (int64_t{1} << 32) - 1,
                                                 "address of frame buffer 0 (system map)"));
    const int64_t beats = params.get_int("burst_beats", 16, 1, 256,
                                         "beats per write burst (estimate, as the CDMA's)");
    const int64_t width_bits =
        params.get_int("data_width_bits", 32, 32, 1024, "AXI data width (timing-facts: 32-bit)");
    burst_bytes_ = static_cast<unsigned>(beats * width_bits / 8);
    stride_ = (frame_bytes() + 4095) / 4096 * 4096;
    period_ = sc_core::sc_time(1.0 / fps, sc_core::SC_SEC);
    if (capture_time(frame_bytes()) > period_)
        throw config::error(params.key("pixel_rate_mhz") + ": a frame takes longer to capture "
                                                           "than the frame period");
    sc_core::sc_spawn([this] { run(); }, "capture");
}

void camera::push_frame(std::vector<uint8_t> rgb) {
    if (rgb.size() != frame_bytes())
        throw std::invalid_argument(std::string(name()) + ": frame of " +
                                    std::to_string(rgb.size()) + " bytes, expected " +
                                    std::to_string(frame_bytes()));
    queue_.push_back(std::move(rgb));
}

sc_core::sc_time camera::capture_time(uint64_t bytes) const {
    const uint64_t pixels = (bytes + 2) / 3;
    return sc_core::sc_time(static_cast<double>(pixels) / pixel_rate_mhz_, sc_core::SC_US);
}

void camera::run() {
    timeline& tl = m_axi.time();
    for (uint64_t n = 0; !queue_.empty(); ++n) {
        const sc_core::sc_time start = period_ * static_cast<double>(n);
        tl.advance_to(start);
        const std::vector<uint8_t> frame = std::move(queue_.front());
        queue_.pop_front();
        const uint64_t address = buffer_for_frame(n);
        sc_core::sc_time bus_free = start;
        for (uint64_t off = 0; off < frame.size();) {
            const uint64_t n_bytes = std::min<uint64_t>(
                {frame.size() - off, burst_bytes_, 4096 - (address + off) % 4096});
            const sc_core::sc_time at = std::max(bus_free, start + capture_time(off + n_bytes));
            bus_free = m_axi.issue(tlm::TLM_WRITE_COMMAND, address + off,
                                   const_cast<uint8_t*>(frame.data() + off),
                                   static_cast<unsigned>(n_bytes), at);
            off += n_bytes;
        }
        tl.resume_at(bus_free);
        tl.sync();
        last_ = {n, address, start, bus_free};
        ++written_;
        add_busy_cycles(cycles_in(bus_free - start));
        if (trace::enabled())
            trace::global().add(name(), "frame " + std::to_string(n), start, bus_free,
                                {{"buffer", hex(address)}});
        ready_.notify();
        if (callback_) callback_(last_);
    }
}

} // namespace lnt::models
