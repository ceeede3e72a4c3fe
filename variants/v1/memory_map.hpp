// V1 memory map and buffer layout: the "firmware header" the platform, the firmware and the
// testbench share (architecture.md, Variant 1; paper Figures 6-8).
//
// What the paper leaves open, fixed here:
//  - The PS buffers (Ba/Bb of PU0; M of PU1; Ma/Mb of PU2 and of PU3) are dual-port BRAMs:
//    port A on the owning PU's data LMB (one cycle), port B on the AXI interconnect, where the
//    CDMA fills and drains them.
//  - PU0 decimates into Da/Db (4 decimated rows each) and the CDMA moves those rows to a
//    decimated frame in DDR (and the ROI rows into M): S9 cannot start before S2-S3 have
//    produced mu' and sigma'^2, which needs the whole ROI, i.e. the end of S1.
//  - PU0 "partitions the input image" (paper 5.1) during S1: it copies each row's 20-column
//    segments into Pa/Pb in strip-major order, and the CDMA writes them to a strip-major copy
//    of the frame in DDR; each S10 strip is then one contiguous CDMA transfer.
//  - The PS PUs write each 20 x 480 mask strip into their K buffer; the CDMA moves it to a
//    strip-major mask in DDR; T_S on PU0 turns that into the row-major mask (through Pa/Pb),
//    which is what the testbench reads.
#pragma once

#include <cstdint>

namespace lnt::variants::v1 {

// Frame geometry the firmware is written for (checked against the parameters).
inline constexpr int strip_cols = 20;         // S10 strip width
inline constexpr int subimage_rows = 30;      // S9 sub-image height (decimated rows)
inline constexpr int dec_rows_per_buffer = 4; // decimated rows in Da/Db
inline constexpr int partition_rows = 16;     // input rows per Pa/Pb fill during S1
inline constexpr int consolidation_rows = 48; // mask rows per T_S block

// System addresses (AXI).
inline constexpr uint64_t ddr_base = 0x8000'0000;
inline constexpr uint64_t ddr_bytes = 512ull << 20;
inline constexpr uint64_t frame_ring_base = ddr_base;                // camera ring (1 MB a frame)
inline constexpr uint64_t decimated_base = ddr_base + 0x0800'0000;   // decimated frame
inline constexpr uint64_t strips_base = ddr_base + 0x0810'0000;      // strip-major frame
inline constexpr uint64_t mask_strips_base = ddr_base + 0x0820'0000; // strip-major mask
inline constexpr uint64_t mask_base = ddr_base + 0x0830'0000;        // row-major masks, a ring
inline constexpr uint64_t mask_stride = 0x0008'0000;
inline constexpr uint64_t sensor_base = ddr_base + 0x0F00'0000; // ROI verdict word per frame

inline constexpr uint64_t cdma_base = 0x4400'0000;
inline constexpr uint64_t mailbox_base = 0x4100'0000; // mailbox i side s: + i*0x2000 + s*0x1000
inline constexpr uint64_t bram_base = 0x4000'0000;    // PS buffer j (port B): + j*0x10000

inline uint64_t mailbox_address(unsigned index, unsigned side) {
    return mailbox_base + uint64_t(index) * 0x2000 + uint64_t(side) * 0x1000;
}
inline uint64_t bram_address(unsigned index) {
    return bram_base + uint64_t(index) * 0x10000;
}

// Mailboxes: side 0 is the first PU named, side 1 the second.
enum mailbox_id : unsigned {
    mb_pu0_pu1,
    mb_pu0_ps0,
    mb_pu0_ps1,
    mb_pu1_ps0,
    mb_pu1_ps1,
    mb_ps0_ps1,
    mailbox_count
};

// Message tags (high byte); the low bytes carry an index and a buffer number.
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

// One LUT slot as the firmware stores and sends it: used, mu[3], w (2 words), acms[6] (2 words
// each), dcms (4 words), cms[6] (2 words each).
inline constexpr unsigned lut_slot_words = 1 + 3 + 2 + 12 + 4 + 12;

// LMB layouts (offsets in each PU's 64 KB local memory).
inline constexpr uint32_t pu0_ring = 0x0000;        // 3 input row pairs (the 5-row window)
inline constexpr uint32_t pu0_vsum = 0x3000;        // decimation scratch, W*3 uint16
inline constexpr uint32_t pu1_hist_keys = 0x0000;   // 8192 x uint16
inline constexpr uint32_t pu1_hist_counts = 0x4000; // 8192 x uint16
inline constexpr uint32_t pu1_lut = 0x8000;         // N x lut_slot_words x uint32
inline constexpr uint32_t ps_row_sums = 0x0000;     // H/2 x uint32 (both halves on PS0)
inline constexpr uint32_t ps_horizon = 0x0400;      // the frame's h
inline constexpr uint32_t ps_lut = 0x0800;          // N x lut_slot_words x uint32

} // namespace lnt::variants::v1
