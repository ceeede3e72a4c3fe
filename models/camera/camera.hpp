// Camera / data acquisition: an AXI master that writes each frame (width × height × 3 bytes,
// RGB) into a fixed ring of `buffers` frame buffers in DDR, and an AXI-Lite register slave
// through which the consumer finds the frames written and hands their buffers back.
//
// Frame n is due at n × (1 / fps). It needs the next buffer of the ring (buffers are used in
// order); a buffer is held from the start of its frame's capture until the consumer writes
// RELEASE for that frame. When the buffer is still held at the due time:
//  - policy `stall`: the camera holds the frame; its capture starts when the buffer is released
//    (every frame is captured, the latency stays bounded by the ring);
//  - policy `drop`: the frame is skipped (its index goes to dropped_frames()) and the next one
//    is due a period later, as a free-running sensor does.
// A frame also cannot start before the previous frame's last write completed (one write
// engine). Pixels arrive at the pixel rate from the capture start; each burst is issued at the
// first camera clock edge after its last pixel arrived and the previous burst completed, so a
// slow bus stretches the frame. Frame-ready (ISR bit, interrupt, event, callback) is raised
// when the last burst's write completes.
//
// Frames come from a source the testbench installs (set_source), called once per frame index
// in order when that frame is due (dropped frames included: their pixels arrive and are
// discarded; a stalled frame is held until its capture starts). It returns false at the end
// of the stream. The camera holds only the frame being
// captured, so memory does not grow with the stream's length.
//
// Registers (s_axi_lite, 32-bit, offsets):
//   0x00 STATUS          RO  b0 AVAILABLE: a written frame awaits release; b1 RING_FULL: every
//                            buffer is held; b2 END_OF_STREAM: the source ended and every
//                            frame is written; b3 CAPTURING: a frame is being written
//   0x04 FRAME_INDEX     RO  stream index of the oldest written, unreleased frame
//   0x08 FRAME_ADDR      RO  its buffer's address (FRAME_INDEX/ADDR are 0 when none)
//   0x0C RELEASE         WO  any value: the consumer is done with that frame, its buffer is
//                            free; with no such frame the write is ignored and ISR.RELEASE_ERR
//                            set
//   0x10 FRAMES_WRITTEN  RO  frames written so far
//   0x14 FRAMES_DROPPED  RO  frames dropped so far (policy drop)
//   0x18 IER             RW  interrupt enables: b0 FRAME_READY, b1 RELEASE_ERR
//   0x1C ISR             RW  write 1 to clear: b0 FRAME_READY (a frame was written), b1
//                            RELEASE_ERR
//   0x20 PENDING         RO  written frames awaiting release
// The interrupt output is high while ISR & IER != 0 (level).
#pragma once

#include "models/common/component.hpp"
#include "models/common/initiator.hpp"
#include "models/common/register_bank.hpp"

#include <cstdint>
#include <deque>
#include <functional>
#include <systemc>
#include <tlm_utils/simple_target_socket.h>
#include <vector>

namespace lnt::models {

struct frame_info {
    uint64_t index = 0;                 // stream index, from 0
    uint64_t buffer = 0;                // ring slot
    uint64_t address = 0;               // frame buffer it was written to
    sc_core::sc_time due, start, ready; // due: n / fps; start: capture start (later if stalled)
};

class camera : public component {
  public:
    enum : uint32_t {
        STATUS = 0x00,
        FRAME_INDEX = 0x04,
        FRAME_ADDR = 0x08,
        RELEASE = 0x0C,
        FRAMES_WRITTEN = 0x10,
        FRAMES_DROPPED = 0x14,
        IER = 0x18,
        ISR = 0x1C,
        PENDING = 0x20,
    };
    enum : uint32_t {
        STATUS_AVAILABLE = 1u << 0,
        STATUS_RING_FULL = 1u << 1,
        STATUS_END_OF_STREAM = 1u << 2,
        STATUS_CAPTURING = 1u << 3,
        INT_FRAME_READY = 1u << 0,
        INT_RELEASE_ERR = 1u << 1,
    };
    enum class policy { stall, drop };
    // Fills `rgb` (resized to frame_bytes() by the camera) with frame `index`; false: the
    // stream has ended.
    using frame_source = std::function<bool(uint64_t index, std::vector<uint8_t>& rgb)>;

    // Parameters: width, height, fps, pixel_rate_mhz, buffers, policy, base_address,
    // burst_beats, data_width_bits, lite_cycles, clock_mhz (see README).
    camera(const sc_core::sc_module_name& name, const config::scope& params);

    initiator_port m_axi{"m_axi", *this};
    tlm_utils::simple_target_socket<camera> s_axi_lite{"s_axi_lite"};

    // Installs the frame source; without one the stream is empty.
    void set_source(frame_source f) { source_ = std::move(f); }
    // Called at frame-ready time from the camera's thread.
    void on_frame_ready(std::function<void(const frame_info&)> f) { callback_ = std::move(f); }
    const sc_core::sc_event& frame_ready_event() const { return ready_event_; }
    const frame_info& last_frame() const { return last_; }
    uint64_t frames_written() const { return written_; }
    // Indices of the frames dropped (policy drop), in order.
    const std::vector<uint64_t>& dropped_frames() const { return dropped_; }
    // True once the source has ended and every frame is written.
    bool stream_ended() const { return ended_; }
    const sc_core::sc_event& stream_end_event() const { return end_event_; }

    // Interrupt output (level): ISR & IER != 0.
    const sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS>& irq() const { return irq_; }
    sc_core::sc_signal_in_if<bool>& irq() { return irq_; }

    uint64_t frame_bytes() const { return width_ * height_ * 3; }
    // Address of ring slot `k` (slots are frame_bytes() rounded up to 4 KB apart).
    uint64_t buffer_address(uint64_t k) const { return base_ + k * stride_; }
    uint64_t buffers() const { return buffers_; }
    // Bytes from base_address to the end of the last buffer.
    uint64_t ring_bytes() const { return buffers_ * stride_; }
    uint64_t base_address() const { return base_; }
    enum policy ring_policy() const { return policy_; }
    sc_core::sc_time frame_period() const { return period_; }
    // Time from a frame's start until pixel byte `bytes` (exclusive) has been captured.
    sc_core::sc_time capture_time(uint64_t bytes) const;
    unsigned burst_bytes() const { return burst_bytes_; }
    unsigned burst_beats() const { return burst_beats_; }
    // The first edge of the camera's clock at or after `t`.
    sc_core::sc_time clock_edge(const sc_core::sc_time& t) const;

    // Cross-component checks for the platform, before simulation; throw config::error naming
    // the parameter: the ring must lie inside the memory at [mem_base, mem_base + mem_size)
    // (`mem_key` names that memory's size parameter), and a burst must not exceed the
    // interconnect's longest (`max_burst_beats`, named by `burst_key`).
    void check_ring_inside(uint64_t mem_base, uint64_t mem_size, const std::string& mem_key) const;
    void check_burst_fits(unsigned max_burst_beats, const std::string& burst_key) const;

  private:
    void run();
    // The capture start of the frame due at `t0` in the ring slot `slot`, or false to drop it.
    bool claim_slot(uint64_t slot, const sc_core::sc_time& t0, sc_core::sc_time& start);
    void write_frame(const std::vector<uint8_t>& rgb, frame_info& fi);
    void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    unsigned transport_dbg(tlm::tlm_generic_payload& trans);
    void release(const sc_core::sc_time& at);
    uint32_t status() const;
    void update_irq();

    uint64_t width_, height_, buffers_, base_, stride_;
    enum policy policy_;
    double pixel_rate_mhz_;
    unsigned burst_beats_, burst_bytes_;
    uint64_t lite_cycles_;
    sc_core::sc_time period_;
    sc_core::sc_time access_time_; // absolute time of the register access being served
    mutable register_bank regs_;
    frame_source source_;
    std::vector<uint8_t> frame_; // the frame being captured
    std::function<void(const frame_info&)> callback_;
    sc_core::sc_event ready_event_, released_event_, end_event_;
    // Per ring slot: held by a frame (capturing or awaiting release), and when last released.
    std::vector<bool> held_;
    std::vector<sc_core::sc_time> freed_at_;
    std::deque<frame_info> written_frames_; // written, not yet released, oldest first
    bool capturing_ = false;
    bool ended_ = false;
    bool irq_level_ = false;
    frame_info last_;
    uint64_t written_ = 0;
    std::vector<uint64_t> dropped_;
    uint64_t& stalled_frames_;
    uint64_t& irq_raised_;
    uint64_t& register_accesses_;
    sc_core::sc_signal<bool, sc_core::SC_UNCHECKED_WRITERS> irq_{"irq"};
};

} // namespace lnt::models
