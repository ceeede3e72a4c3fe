#include "variants/common/pu0_firmware.hpp"

#include "lnt/kernels.hpp"
#include "models/camera/camera.hpp"
#include "variants/common/distribution_layout.hpp"

#include <algorithm>

namespace lnt::variants {
namespace {

using namespace distribution;
using models::firmware_error;

} // namespace

void pu0_compute::decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                               local_view<uint16_t> vsum, local_view<uint8_t> out) {
    lnt::decimate_row(ctx, rows, width, vsum, out);
}

void pu0_firmware(pu_board& board, pu0_compute& compute, const processing_targets& targets) {
    models::microblaze& pu = board.pu;
    const lnt_params& p = board.params;
    const address_map& map = board.map;
    const int n_ps = int(targets.scoring.size());
    const uint32_t row = uint32_t(p.width) * 3, pair = 2 * row, drow = row / 2;
    const int pairs = p.height / 2, dec_rows = p.dec_height();
    const int strips = p.width / strip_cols, strips_per_ps = strips / n_ps;
    const uint32_t seg = strip_cols * 3;                         // bytes of a strip row
    const uint64_t strip_frame_bytes = uint64_t(p.height) * seg; // a strip of the whole frame
    const uint64_t mask_strip_bytes = uint64_t(p.height) * strip_cols;
    const int subs_per_ps = dec_rows / subimage_rows / n_ps;

    pu_ctx ctx(pu);
    cdma_driver dma(board);
    mailbox_end to_roi_unit(board, targets.roi_unit);
    std::vector<mailbox_end> to_ps;
    for (const auto& s : targets.scoring) to_ps.emplace_back(board, s.unit);

    const local_region& ring = board.local("ring");
    const local_region& vsum = board.local("vsum");
    const local_region* b[2] = {&board.local("ba"), &board.local("bb")};
    const uint64_t b_addr[2] = {map.base("ba"), map.base("bb")};
    const local_region* d[2] = {&board.local("da"), &board.local("db")};
    const uint64_t d_addr[2] = {map.base("da"), map.base("db")};
    const local_region* part[2] = {&board.local("pa"), &board.local("pb")};
    const uint64_t p_addr[2] = {map.base("pa"), map.base("pb")};
    const uint64_t roi_addr = map.base(targets.roi);
    bool m_in_use = false;

    const uint32_t cam = uint32_t(map.base("camera"));
    const irq_source& camera_irq = board.irq("camera");
    pu.axi_store32(cam + models::camera::IER, models::camera::INT_FRAME_READY);
    enable_interrupts(board);

    // The firmware runs as long as frames come (the testbench ends the simulation).
    for (;;) {
        // The oldest written frame: sleep on the camera's frame-ready interrupt until one is.
        while (!(pu.axi_load32(cam + models::camera::STATUS) & models::camera::STATUS_AVAILABLE))
            sleep_on(board, camera_irq);
        const int frame = int(pu.axi_load32(cam + models::camera::FRAME_INDEX));
        const uint64_t src = pu.axi_load32(cam + models::camera::FRAME_ADDR);
        const bool roi_valid = pu.axi_load32(uint32_t(sensor_address(frame))) != 0;

        // ---- S1: stream the frame through Ba/Bb, decimate, partition -------------------------
        run_stage(board, ctx, frame, "S1", [&] {
            uint64_t b_seq[2] = {0, 0}, d_seq[2] = {0, 0}, p_seq[2] = {0, 0};
            for (int q = 0; q < 2 && q < pairs; ++q)
                b_seq[q] = dma.copy(src + uint64_t(q) * pair, b_addr[q], pair);
            auto row_view = [&](int r) {
                const int pr = r / 2;
                return ctx.view<uint8_t>(ring, uint64_t(pr % 3) * pair + uint64_t(r % 2) * row);
            };
            auto decimate = [&](int i) {
                const int x = (i / dec_rows_per_buffer) % 2;
                if (i % dec_rows_per_buffer == 0) dma.ensure_done(d_seq[x]);
                const local_view<uint8_t> rows[5] = {row_view(clamp101(2 * i - 2, p.height)),
                                                     row_view(clamp101(2 * i - 1, p.height)),
                                                     row_view(2 * i),
                                                     row_view(clamp101(2 * i + 1, p.height)),
                                                     row_view(clamp101(2 * i + 2, p.height))};
                compute.decimate_row(
                    ctx, rows, p.width, ctx.view<uint16_t>(vsum),
                    ctx.view<uint8_t>(*d[x], uint64_t(i % dec_rows_per_buffer) * drow));
                ctx.flush();
                if (i % dec_rows_per_buffer == dec_rows_per_buffer - 1) {
                    const int first = i - (dec_rows_per_buffer - 1);
                    d_seq[x] = dma.copy(d_addr[x], decimated_base + uint64_t(first) * drow,
                                        uint32_t(dec_rows_per_buffer) * drow);
                    for (int r = first; r <= i && roi_valid; ++r) {
                        if (r < p.roi_row || r >= p.roi_row + p.roi_rows()) continue;
                        if (m_in_use) {
                            to_roi_unit.expect(msg_m_free);
                            m_in_use = false;
                        }
                        d_seq[x] = dma.copy(d_addr[x] + uint64_t(r - first) * drow +
                                                uint64_t(p.roi_col) * 3,
                                            roi_addr + uint64_t(r - p.roi_row) * p.roi_cols() * 3,
                                            uint32_t(p.roi_cols()) * 3);
                    }
                }
            };
            for (int q = 0; q < pairs; ++q) {
                dma.ensure_done(b_seq[q % 2]);
                // Into the decimation window, and segment by segment into the partition buffer.
                const auto in = ctx.view<uint32_t>(*b[q % 2]);
                const auto win = ctx.view<uint32_t>(ring, uint64_t(q % 3) * pair);
                copy_elements(win, 0, in, 0, pair / 4);
                ctx.loop(firmware_loop::copy_element, pair / 4);
                const int y0 = 2 * q, block = y0 / partition_rows, x = block % 2;
                if (y0 % partition_rows == 0) dma.ensure_done(p_seq[x]);
                for (int r = 0; r < 2; ++r) {
                    const int in_block = (y0 + r) % partition_rows;
                    for (int s = 0; s < strips; ++s) {
                        const auto to = ctx.view<uint32_t>(
                            *part[x], (uint64_t(s) * partition_rows + in_block) * seg);
                        const uint32_t from = (uint32_t(r) * row + uint32_t(s) * seg) / 4;
                        copy_elements(to, 0, in, from, seg / 4);
                    }
                    ctx.loop(firmware_loop::copy_segment, uint64_t(strips));
                    ctx.loop(firmware_loop::copy_element, uint64_t(strips) * seg / 4);
                }
                ctx.flush();
                if (q + 2 < pairs)
                    b_seq[q % 2] = dma.copy(src + uint64_t(q + 2) * pair, b_addr[q % 2], pair);
                if ((y0 + 2) % partition_rows == 0) {
                    const int first = y0 + 2 - partition_rows;
                    for (int s = 0; s < strips; ++s)
                        p_seq[x] = dma.copy(p_addr[x] + uint64_t(s) * partition_rows * seg,
                                            strips_base + uint64_t(s) * strip_frame_bytes +
                                                uint64_t(first) * seg,
                                            uint32_t(partition_rows) * seg);
                }
                if (q >= 1) decimate(q - 1);
            }
            decimate(pairs - 1);
            dma.ensure_done(dma.last());
        });
        // The input frame is in Ba/Bb's wake: partitioned in DDR, decimated. Its buffer is free.
        pu.axi_store32(cam + models::camera::RELEASE, 1);
        if (roi_valid) m_in_use = true;
        to_roi_unit.send(msg_roi_ready | (roi_valid ? 1u : 0u));
        to_roi_unit.send(uint32_t(frame));

        // ---- S9 data: decimated sub-images into each scoring unit's double buffer ------------
        const uint32_t sub_bytes = uint32_t(subimage_rows) * drow;
        auto buffer_of = [&](int i, uint32_t buf) {
            return map.base(targets.scoring[std::size_t(i)].buffer[buf]);
        };
        auto send_sub = [&](int i, int j, uint32_t buf) {
            const int index = i * subs_per_ps + j;
            dma.ensure_done(dma.copy(decimated_base + uint64_t(index) * sub_bytes,
                                     buffer_of(i, buf), sub_bytes));
            to_ps[std::size_t(i)].send(encode(msg_subimage, uint32_t(index), buf));
        };
        for (int i = 0; i < n_ps; ++i)
            for (int j = 0; j < 2 && j < subs_per_ps; ++j) send_sub(i, j, uint32_t(j));
        for (int j = 2; j < subs_per_ps + 2; ++j)
            for (int i = 0; i < n_ps; ++i) {
                const uint32_t buf = to_ps[std::size_t(i)].expect_buffer(msg_sub_free, 2);
                if (j < subs_per_ps) send_sub(i, j, buf);
            }
        const uint32_t h_word = to_ps[0].expect(msg_horizon);
        if (int(h_word) >= dec_rows)
            throw firmware_error(std::string(pu.name()) + ": received horizon " +
                                 std::to_string(h_word) + " beyond the " +
                                 std::to_string(dec_rows) + " decimated rows");
        const int h = int(h_word);
        ctx.view<uint32_t>(board.local("horizon")).store(0, h_word);

        // ---- S10 data: strips below 2h to the scoring units; T_S: mask strips back ------------
        const int y0 = std::min(2 * h, p.height);
        const uint32_t strip_bytes = uint32_t(p.height - y0) * seg;
        auto send_strip = [&](int i, int t, uint32_t buf) {
            const int s = i * strips_per_ps + t;
            dma.ensure_done(
                dma.copy(strips_base + uint64_t(s) * strip_frame_bytes + uint64_t(y0) * seg,
                         buffer_of(i, buf), strip_bytes));
            to_ps[std::size_t(i)].send(encode(msg_strip, uint32_t(s), buf));
        };
        for (int i = 0; i < n_ps; ++i)
            for (int t = 0; t < 2 && t < strips_per_ps; ++t) send_strip(i, t, uint32_t(t));
        bool ts_started = false;
        for (int t = 0; t < strips_per_ps; ++t)
            for (int i = 0; i < n_ps; ++i) {
                const uint32_t buf = to_ps[std::size_t(i)].expect_buffer(msg_strip_done, 2);
                if (!ts_started) {
                    pu.begin_span("S10 T_S f" + std::to_string(frame));
                    ts_started = true;
                }
                const int s = i * strips_per_ps + t;
                dma.ensure_done(dma.copy(map.base(targets.scoring[std::size_t(i)].k),
                                         mask_strips_base + uint64_t(s) * mask_strip_bytes,
                                         uint32_t(mask_strip_bytes)));
                to_ps[std::size_t(i)].send(msg_mask_free);
                if (t + 2 < strips_per_ps) send_strip(i, t + 2, buf);
            }
        // T_S: strip-major mask -> row-major mask, a block of rows at a time through Pa/Pb.
        const uint64_t mask_dst = mask_address(frame);
        uint64_t drain = 0;
        for (int y = 0; y < p.height; y += consolidation_rows) {
            uint64_t seq = 0;
            for (int s = 0; s < strips; ++s)
                seq = dma.copy(mask_strips_base + uint64_t(s) * mask_strip_bytes +
                                   uint64_t(y) * strip_cols,
                               p_addr[0] + uint64_t(s) * consolidation_rows * strip_cols,
                               uint32_t(consolidation_rows) * strip_cols);
            dma.ensure_done(std::max(seq, drain));
            const auto from = ctx.view<uint32_t>(*part[0]);
            const auto to = ctx.view<uint32_t>(*part[1]);
            for (int r = 0; r < consolidation_rows; ++r)
                for (int s = 0; s < strips; ++s)
                    copy_elements(to, (uint32_t(r) * p.width + uint32_t(s) * strip_cols) / 4, from,
                                  (uint32_t(s) * consolidation_rows + uint32_t(r)) * strip_cols / 4,
                                  strip_cols / 4);
            ctx.loop(firmware_loop::copy_segment, uint64_t(consolidation_rows) * strips);
            ctx.loop(firmware_loop::copy_element,
                     uint64_t(consolidation_rows) * strips * strip_cols / 4);
            ctx.flush();
            drain = dma.copy(p_addr[1], mask_dst + uint64_t(y) * p.width,
                             uint32_t(consolidation_rows) * p.width);
        }
        dma.ensure_done(drain);
        const models::span_record ts = pu.end_span();
        board.log.add(frame, "S10", pu.basename(), ts.start_cycle, ts.end_cycle);
        board.log.frame(frame).mask_cycle = ts.end_cycle;
        board.log.frame(frame).roi_valid = roi_valid;
        board.log.frame_done(frame, ts.end_cycle);
    }
}

} // namespace lnt::variants
