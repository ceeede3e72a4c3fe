// The data distribution system's "firmware header": the DDR layout, PU0's local memory, the
// geometry of what PU0 hands out, and the messages it exchanges with the processing system.
// Every variant has this same block (architecture.md; paper Figures 6-8, 11, 17); what a
// variant adds (its processing system) has its own layout.
//
// What the paper leaves open, fixed here:
//  - Ba/Bb (PU0's input double buffers), Da/Db and Pa/Pb are dual-port BRAMs: port A on PU0's
//    data LMB (one cycle), port B on the AXI interconnect, where the CDMA fills and drains them.
//  - PU0 decimates into Da/Db (4 decimated rows each) and the CDMA moves those rows to a
//    decimated frame in DDR (and the ROI rows into the processing system's ROI memory): S9
//    cannot start before S2-S3 have produced mu' and sigma'^2, which needs the whole ROI, i.e.
//    the end of S1.
//  - PU0 "partitions the input image" (paper 5.1) during S1: it copies each row's 20-column
//    segments into Pa/Pb in strip-major order, and the CDMA writes them to a strip-major copy
//    of the frame in DDR; each S10 strip is then one contiguous CDMA transfer.
//  - The scoring units write each 20 x 480 mask strip into their K buffer; the CDMA moves it
//    to a strip-major mask in DDR; T_S on PU0 turns that into the row-major mask (through
//    Pa/Pb), which is what the testbench reads.
#pragma once

#include <cstdint>

namespace lnt::variants::distribution {

// Frame geometry the firmware is written for (checked against the parameters).
inline constexpr int strip_cols = 20;         // S10 strip width
inline constexpr int subimage_rows = 30;      // S9 sub-image height (decimated rows)
inline constexpr int dec_rows_per_buffer = 4; // decimated rows in Da/Db
inline constexpr int partition_rows = 16;     // input rows per Pa/Pb fill during S1
inline constexpr int consolidation_rows = 48; // mask rows per T_S block

// DDR layout (system addresses).
inline constexpr uint64_t ddr_base = 0x8000'0000;
inline constexpr uint64_t ddr_bytes = 512ull << 20;
inline constexpr uint64_t frame_ring_base = ddr_base;                // camera ring (1 MB a frame)
inline constexpr uint64_t decimated_base = ddr_base + 0x0800'0000;   // decimated frame
inline constexpr uint64_t strips_base = ddr_base + 0x0810'0000;      // strip-major frame
inline constexpr uint64_t mask_strips_base = ddr_base + 0x0820'0000; // strip-major mask
inline constexpr uint64_t mask_base = ddr_base + 0x0830'0000;        // row-major masks, a ring
inline constexpr uint64_t mask_stride = 0x0008'0000;
inline constexpr int mask_ring = 8;
inline constexpr uint64_t sensor_base = ddr_base + 0x0F00'0000; // ROI verdict ring, a word a frame
inline constexpr int sensor_ring = 1024;

inline constexpr uint64_t mask_address(int frame) {
    return mask_base + uint64_t(frame % mask_ring) * mask_stride;
}
inline constexpr uint64_t sensor_address(int frame) {
    return sensor_base + uint64_t(frame % sensor_ring) * 4;
}

// Peripherals and on-chip buffers of the block (AXI windows).
inline constexpr uint64_t cdma_base = 0x4400'0000;
inline constexpr uint64_t camera_base = 0x4500'0000;
inline constexpr uint64_t intc_base = 0x4120'0000;   // one interrupt controller per PU
inline constexpr uint64_t buffer_base = 0x4000'0000; // on-chip buffers: a 64 KB window each
inline constexpr uint64_t buffer_window = 0x1'0000;

// PU0's local memory (offsets in its LMB).
inline constexpr uint32_t pu0_ring = 0x0000;    // 3 input row pairs (the 5-row window)
inline constexpr uint32_t pu0_vsum = 0x3000;    // decimation scratch, W*3 uint16
inline constexpr uint32_t pu0_horizon = 0x7000; // h of the current frame, as PU0 received it

// Messages between PU0 and the processing system: tag in the high byte; the low bytes carry
// an index and a buffer number.
enum message : uint32_t {
    msg_roi_ready = 0x01'000000,  // PU0 -> PU1: ROI in M; bit 0: ROI valid
    msg_m_free = 0x02'000000,     // PU1 -> PU0: M may be rewritten
    msg_subimage = 0x03'000000,   // PU0 -> PS: sub-image (index << 8 | buffer)
    msg_sub_free = 0x04'000000,   // PS -> PU0: buffer free
    msg_horizon = 0x05'000000,    // PS0 -> PU0, PS1: h in the low bits
    msg_strip = 0x06'000000,      // PU0 -> PS: strip (index << 8 | buffer)
    msg_strip_done = 0x07'000000, // PS -> PU0: buffer free, mask strip in K
    msg_mask_free = 0x08'000000,  // PU0 -> PS: K drained
    msg_stats = 0x09'000000,      // PU1 -> PS: mu', sigma'^2 follow; bit 0: statistics exist
    msg_lut = 0x0A'000000,        // PU1 -> PS: the LUT follows (N slots)
    msg_row_sums = 0x0B'000000,   // PS1 -> PS0: its row sums follow (count in the low bits)
};
inline constexpr uint32_t tag_mask = 0xFF'000000;

inline constexpr uint32_t encode(uint32_t tag, uint32_t index, uint32_t buffer) {
    return tag | (index << 8) | buffer;
}

} // namespace lnt::variants::distribution
