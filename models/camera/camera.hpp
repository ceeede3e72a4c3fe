// Camera / data acquisition: an AXI master that writes each frame (width × height × 3 bytes,
// RGB) into a ring of frame buffers in DDR at the frame rate, then signals frame-ready.
//
// Frame n starts at n × (1 / fps). Pixels arrive at the pixel rate; each burst is written as
// soon as its last pixel has arrived and the previous burst has completed, so a slow bus
// stretches the frame. Frame-ready (event, callback, frame_info) is raised when the last
// burst's write completes. Frames come from a queue the testbench fills (push_frame); when it
// is empty at a frame's start, the camera stops.
#pragma once

#include "models/common/component.hpp"
#include "models/common/initiator.hpp"

#include <cstdint>
#include <deque>
#include <functional>
#include <systemc>
#include <vector>

namespace lnt::models {

struct frame_info {
    uint64_t index = 0;   // frame number, from 0
    uint64_t address = 0; // frame buffer it was written to
    sc_core::sc_time start, ready;
};

class camera : public component {
  public:
    // Parameters: width, height, fps, pixel_rate_mhz, buffers, base_address, burst_beats,
    // data_width_bits (see README).
    camera(const sc_core::sc_module_name& name, const config::scope& params);

    initiator_port m_axi{"m_axi", *this};

    // Queues one frame (exactly frame_bytes() bytes, RGB interleaved, row-major).
    void push_frame(std::vector<uint8_t> rgb);
    // Called at frame-ready time from the camera's thread.
    void on_frame_ready(std::function<void(const frame_info&)> f) { callback_ = std::move(f); }
    const sc_core::sc_event& frame_ready_event() const { return ready_; }
    const frame_info& last_frame() const { return last_; }
    uint64_t frames_written() const { return written_; }

    uint64_t frame_bytes() const { return width_ * height_ * 3; }
    // Address of frame buffer `k` (buffers are frame_bytes() rounded up to 4 KB apart).
    uint64_t buffer_address(uint64_t k) const { return base_ + k * stride_; }
    uint64_t buffer_for_frame(uint64_t n) const { return buffer_address(n % buffers_); }
    uint64_t buffers() const { return buffers_; }
    sc_core::sc_time frame_period() const { return period_; }
    // Time from a frame's start until pixel byte `bytes` (exclusive) has been captured.
    sc_core::sc_time capture_time(uint64_t bytes) const;
    unsigned burst_bytes() const { return burst_bytes_; }

  private:
    void run();

    uint64_t width_, height_, buffers_, base_, stride_;
    double pixel_rate_mhz_;
    unsigned burst_bytes_;
    sc_core::sc_time period_;
    std::deque<std::vector<uint8_t>> queue_;
    std::function<void(const frame_info&)> callback_;
    sc_core::sc_event ready_;
    frame_info last_;
    uint64_t written_ = 0;
};

} // namespace lnt::models
