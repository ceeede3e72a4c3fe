#include "models/camera/camera.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <sysc/kernel/sc_dynamic_processes.h>

namespace lnt::models {

camera::camera(const sc_core::sc_module_name& name, const config::scope& params)
    : component(name, params), regs_(std::string(this->name())),
      stalled_frames_(counter("stalled_frames")), irq_raised_(counter("irq_raised")),
      register_accesses_(counter("register_accesses")) {
    width_ = static_cast<uint64_t>(
        params.get_int("width", 640, 1, 8192, "frame width in pixels (paper: 640 × 480 frames)"));
    height_ = static_cast<uint64_t>(
        params.get_int("height", 480, 1, 8192, "frame height in pixels (paper: 640 × 480)"));
    const double fps = params.get_real("fps", 15.0, 0.1, 1000.0,
                                       "frame rate (architecture.md: 15 fps, 66.7 ms period)");
    pixel_rate_mhz_ = params.get_real(
        "pixel_rate_mhz", 25.0, 0.1, 1000.0,
        "pixels captured per microsecond (estimate: a VGA sensor's 25 MHz pixel clock)");
    buffers_ = static_cast<uint64_t>(params.get_int(
        "buffers", 3, 1, 64,
        "frame buffers in the ring (estimate: triple buffering, one being written, one being "
        "processed, one waiting)"));
    policy_ = params.get_string("policy", "stall", {"stall", "drop"},
                                "a frame due while its buffer is held: stall (wait for the "
                                "release, no frame lost) or drop (skip it, as a free-running "
                                "sensor)") == "drop"
                  ? policy::drop
                  : policy::stall;
    base_ = static_cast<uint64_t>(params.get_int("base_address", 0x80000000LL, 0,
                                                 (int64_t{1} << 32) - 1,
                                                 "address of frame buffer 0 (system map)"));
    burst_beats_ = static_cast<unsigned>(params.get_int(
        "burst_beats", 16, 1, 256, "beats per write burst (estimate, as the CDMA's)"));
    const int64_t width_bits =
        params.get_int("data_width_bits", 32, 32, 1024, "AXI data width (timing-facts: 32-bit)");
    if (width_bits % 8 != 0 || (width_bits & (width_bits - 1)) != 0)
        throw config::error(params.key("data_width_bits") + " = " + std::to_string(width_bits) +
                            ": must be a power of two");
    lite_cycles_ = static_cast<uint64_t>(
        params.get_int("lite_cycles", 2, 0, 100,
                       "register access time in the AXI-Lite slave (estimate, as the CDMA's; "
                       "with the crossbar timing-facts' 6-9 cycles an access)"));
    burst_bytes_ = static_cast<unsigned>(burst_beats_ * width_bits / 8);
    stride_ = (frame_bytes() + 4095) / 4096 * 4096;
    period_ = sc_core::sc_time(1.0 / fps, sc_core::SC_SEC);
    if (capture_time(frame_bytes()) > period_)
        throw config::error(params.key("pixel_rate_mhz") + ": a frame takes longer to capture "
                                                           "than the frame period");
    if (base_ + ring_bytes() > (uint64_t{1} << 32))
        throw config::error(params.key("buffers") + " = " + std::to_string(buffers_) +
                            ": the ring from " + params.key("base_address") + " = " + hex(base_) +
                            " runs past the 32-bit address space");
    held_.assign(buffers_, false);
    freed_at_.assign(buffers_, sc_core::SC_ZERO_TIME);

    using access = reg::access;
    regs_.add("STATUS", STATUS, 0, access::read_only).on_read([this](reg&) { return status(); });
    regs_.add("FRAME_INDEX", FRAME_INDEX, 0, access::read_only).on_read([this](reg&) {
        return written_frames_.empty() ? 0u : static_cast<uint32_t>(written_frames_.front().index);
    });
    regs_.add("FRAME_ADDR", FRAME_ADDR, 0, access::read_only).on_read([this](reg&) {
        return written_frames_.empty() ? 0u
                                       : static_cast<uint32_t>(written_frames_.front().address);
    });
    regs_.add("RELEASE", RELEASE, 0, access::write_only).on_write([this](reg&, uint32_t) {
        release(access_time_);
    });
    regs_.add("FRAMES_WRITTEN", FRAMES_WRITTEN, 0, access::read_only).on_read([this](reg&) {
        return static_cast<uint32_t>(written_);
    });
    regs_.add("FRAMES_DROPPED", FRAMES_DROPPED, 0, access::read_only).on_read([this](reg&) {
        return static_cast<uint32_t>(dropped_.size());
    });
    regs_.add("IER", IER).on_write([this](reg& r, uint32_t v) {
        r.value = v & (INT_FRAME_READY | INT_RELEASE_ERR);
        update_irq();
    });
    regs_.add("ISR", ISR).on_write([this](reg& r, uint32_t v) {
        r.value &= ~v;
        update_irq();
    });
    regs_.add("PENDING", PENDING, 0, access::read_only).on_read([this](reg&) {
        return static_cast<uint32_t>(written_frames_.size());
    });
    s_axi_lite.register_b_transport(this, &camera::b_transport);
    s_axi_lite.register_transport_dbg(this, &camera::transport_dbg);
    sc_core::sc_spawn([this] { run(); }, "capture");
}

sc_core::sc_time camera::capture_time(uint64_t bytes) const {
    const uint64_t pixels = (bytes + 2) / 3;
    return sc_core::sc_time(static_cast<double>(pixels) / pixel_rate_mhz_, sc_core::SC_US);
}

sc_core::sc_time camera::clock_edge(const sc_core::sc_time& t) const {
    const uint64_t p = clock_period().value();
    return sc_core::sc_time::from_value((t.value() + p - 1) / p * p);
}

void camera::check_ring_inside(uint64_t mem_base, uint64_t mem_size,
                               const std::string& mem_key) const {
    if (base_ >= mem_base && base_ + ring_bytes() <= mem_base + mem_size) return;
    throw config::error(params().key("base_address") + " = " + hex(base_) + ": the ring of " +
                        std::to_string(buffers_) + " buffers [" + hex(base_) + ", " +
                        hex(base_ + ring_bytes()) + ") is not inside the memory [" + hex(mem_base) +
                        ", " + hex(mem_base + mem_size) + ") of " + mem_key);
}

void camera::check_burst_fits(unsigned max_burst_beats, const std::string& burst_key) const {
    if (burst_beats_ <= max_burst_beats) return;
    throw config::error(params().key("burst_beats") + " = " + std::to_string(burst_beats_) +
                        " exceeds " + burst_key + " = " + std::to_string(max_burst_beats) +
                        ": the interconnect would reject the camera's bursts");
}

bool camera::claim_slot(uint64_t slot, const sc_core::sc_time& t0, sc_core::sc_time& start) {
    if (policy_ == policy::drop) {
        // A release later in simulated time (by a consumer running ahead) does not count.
        if (held_[slot] || freed_at_[slot] > t0) return false;
        start = t0;
        return true;
    }
    while (held_[slot]) sc_core::wait(released_event_);
    start = std::max(t0, freed_at_[slot]);
    return true;
}

void camera::run() {
    timeline& tl = m_axi.time();
    uint64_t captured = 0; // frames captured so far: the next one takes slot captured % buffers
    for (uint64_t n = 0;; ++n) {
        const sc_core::sc_time due = period_ * static_cast<double>(n);
        tl.advance_to(due); // no earlier than the previous frame's last write
        tl.sync();
        frame_.resize(frame_bytes());
        if (!source_ || !source_(n, frame_)) break;
        if (frame_.size() != frame_bytes())
            throw std::invalid_argument(std::string(name()) + ": the source gave frame " +
                                        std::to_string(n) + " of " + std::to_string(frame_.size()) +
                                        " bytes, expected " + std::to_string(frame_bytes()));
        const uint64_t slot = captured % buffers_;
        frame_info fi{n, slot, buffer_address(slot), due, {}, {}};
        if (!claim_slot(slot, tl.now(), fi.start)) {
            dropped_.push_back(n);
            ++counter("dropped_frames");
            continue;
        }
        tl.advance_to(fi.start);
        if (fi.start > due) {
            ++stalled_frames_;
            add_stall_cycles(cycles_in(fi.start - due));
        }
        ++captured;
        held_[slot] = true;
        capturing_ = true;
        write_frame(frame_, fi);
        tl.resume_at(fi.ready);
        tl.sync();
        capturing_ = false;
        written_frames_.push_back(fi);
        last_ = fi;
        ++written_;
        add_busy_cycles(cycles_in(fi.ready - fi.start));
        if (trace::enabled(trace::kind::frame))
            trace::global().add(trace::kind::frame, name(), "frame " + std::to_string(n), fi.start,
                                fi.ready, {{"buffer", hex(fi.address)}});
        regs_["ISR"].value |= INT_FRAME_READY;
        update_irq();
        ready_event_.notify();
        if (callback_) callback_(last_);
    }
    ended_ = true;
    end_event_.notify();
}

void camera::write_frame(const std::vector<uint8_t>& rgb, frame_info& fi) {
    sc_core::sc_time bus_free = fi.start;
    for (uint64_t off = 0; off < rgb.size();) {
        const uint64_t n_bytes =
            std::min<uint64_t>({rgb.size() - off, burst_bytes_, 4096 - (fi.address + off) % 4096});
        const sc_core::sc_time at =
            clock_edge(std::max(bus_free, fi.start + capture_time(off + n_bytes)));
        bus_free =
            m_axi.issue(tlm::TLM_WRITE_COMMAND, fi.address + off,
                        const_cast<uint8_t*>(rgb.data() + off), static_cast<unsigned>(n_bytes), at);
        off += n_bytes;
    }
    fi.ready = bus_free;
}

void camera::release(const sc_core::sc_time& at) {
    if (written_frames_.empty()) {
        regs_["ISR"].value |= INT_RELEASE_ERR;
        ++counter("release_errors");
        update_irq();
        return;
    }
    const uint64_t slot = written_frames_.front().buffer;
    written_frames_.pop_front();
    held_[slot] = false;
    freed_at_[slot] = at;
    ++counter("releases");
    released_event_.notify(sc_core::SC_ZERO_TIME);
}

uint32_t camera::status() const {
    uint32_t s = 0;
    if (!written_frames_.empty()) s |= STATUS_AVAILABLE;
    if (std::all_of(held_.begin(), held_.end(), [](bool h) { return h; })) s |= STATUS_RING_FULL;
    if (ended_) s |= STATUS_END_OF_STREAM;
    if (capturing_) s |= STATUS_CAPTURING;
    return s;
}

void camera::update_irq() {
    const bool level = (regs_["ISR"].value & regs_["IER"].value) != 0;
    if (level && !irq_level_) ++irq_raised_;
    irq_level_ = level;
    irq_.write(level);
}

void camera::b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
    access_time_ = sc_core::sc_time_stamp() + delay;
    regs_.access(trans, trans.get_address());
    delay += cycles(lite_cycles_);
    ++register_accesses_;
}

unsigned camera::transport_dbg(tlm::tlm_generic_payload& trans) {
    return regs_.debug_read(trans); // a debug write must not release a buffer
}

} // namespace lnt::models
