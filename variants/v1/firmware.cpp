#include "variants/v1/firmware.hpp"

#include "lnt/kernels.hpp"
#include "variants/common/pu_context.hpp"
#include "variants/v1/platform.hpp"

#include "models/common/trace.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace lnt::variants::v1 {
namespace {

using models::cdma;
using models::firmware_error;
using models::mailbox;
using models::microblaze;

// Word copy loop: lwi (view), swi (view), addik, cmp, bnei.
constexpr op_mix mix_copy_word{2, 0, 0, 0, 0, 0, 1, 0};
// Per 20-column segment of the partition/transposition loops: address arithmetic and loop.
constexpr op_mix mix_segment{6, 0, 0, 1, 0, 0, 1, 0};
// Serialising one LUT word (mask, shift, or move) and the loop around it.
constexpr op_mix mix_lut_word{3, 0, 0, 0, 1, 0, 1, 0};

// Sleeps until the interrupt the model signals with `e` (CDMA done, mailbox threshold, frame
// ready), then pays the interrupt entry.
void take_interrupt(microblaze& pu, const sc_core::sc_event& e) {
    pu.wait_event(e);
    pu.charge_cycles(pu.settings().irq_entry_cycles);
}

// The CDMA in simple mode, driven through M_AXI_DP: program SA, DA, BTT (PG034 sequence) once
// the engine is idle; wait by polling CDMASR, sleeping on the completion in between.
class cdma_driver {
  public:
    cdma_driver(microblaze& pu, cdma& dma) : pu_(pu), dma_(dma) {}

    // Starts a copy; returns its sequence number.
    uint64_t copy(uint64_t src, uint64_t dst, uint32_t len) {
        wait_idle();
        pu_.axi_store32(uint32_t(cdma_base + cdma::SA), uint32_t(src));
        pu_.axi_store32(uint32_t(cdma_base + cdma::DA), uint32_t(dst));
        pu_.axi_store32(uint32_t(cdma_base + cdma::BTT), len);
        return ++submitted_;
    }
    // Returns once copy `seq` (and every earlier one) is complete.
    void ensure_done(uint64_t seq) {
        if (seq > completed_) wait_idle();
    }
    void wait_idle() {
        for (;;) {
            const uint32_t sr = pu_.axi_load32(uint32_t(cdma_base + cdma::CDMASR));
            if (sr & (cdma::SR_DMA_INT_ERR | cdma::SR_DMA_SLV_ERR | cdma::SR_DMA_DEC_ERR)) {
                char text[160];
                std::snprintf(text, sizeof text, "%s: the CDMA reported %s%s%s(CDMASR = 0x%08x)",
                              pu_.name(), sr & cdma::SR_DMA_INT_ERR ? "an internal error " : "",
                              sr & cdma::SR_DMA_SLV_ERR ? "a slave error " : "",
                              sr & cdma::SR_DMA_DEC_ERR ? "a decode error " : "", unsigned(sr));
                throw firmware_error(text);
            }
            if (sr & cdma::SR_IDLE) break;
            pu_.sync();
            if (!dma_.idle()) take_interrupt(pu_, dma_.done_event()); // IOC
        }
        completed_ = submitted_;
    }
    uint64_t last() const { return submitted_; }

  private:
    microblaze& pu_;
    cdma& dma_;
    uint64_t submitted_ = 0, completed_ = 0;
};

// One PU's end of a mailbox: blocking send/receive built on STATUS polling, sleeping on the
// mailbox's interrupt in between (the model's data/space events).
class mailbox_end {
  public:
    mailbox_end(platform& plat, microblaze& pu, int self, int peer) : pu_(pu) {
        mb_ = &plat.mailbox_between(self, peer, side_, base_);
    }
    void send(uint32_t word) {
        const sc_core::sc_time start = pu_.now();
        for (;;) {
            if (!(pu_.axi_load32(uint32_t(base_ + mailbox::STATUS)) & mailbox::STATUS_FULL)) break;
            pu_.sync();
            if (mb_->pending(1 - side_) >= mb_->depth())
                take_interrupt(pu_, mb_->space_event(side_));
        }
        pu_.axi_store32(uint32_t(base_ + mailbox::WRITE), word);
        trace_word("send", word, start);
    }
    uint32_t receive() {
        const sc_core::sc_time start = pu_.now();
        for (;;) {
            if (!(pu_.axi_load32(uint32_t(base_ + mailbox::STATUS)) & mailbox::STATUS_EMPTY)) break;
            pu_.sync();
            if (mb_->pending(side_) == 0) take_interrupt(pu_, mb_->data_event(side_));
        }
        const uint32_t word = pu_.axi_load32(uint32_t(base_ + mailbox::READ));
        trace_word("receive", word, start);
        return word;
    }
    // Receives a tagged word; a different tag is a protocol error (a firmware bug).
    uint32_t expect(uint32_t tag) {
        const uint32_t w = receive();
        if ((w & tag_mask) != tag)
            throw firmware_error(std::string(pu_.name()) + ": expected message " +
                                 std::to_string(tag >> 24) + ", got word " + std::to_string(w) +
                                 " on " + mb_->name());
        return w & ~tag_mask;
    }

  private:
    // A span on the mailbox's track: who sent or received which word, waiting included.
    void trace_word(const char* what, uint32_t word, const sc_core::sc_time& start) const {
        if (!models::trace::enabled()) return;
        char text[48];
        std::snprintf(text, sizeof text, "%s %s 0x%08x", pu_.basename(), what, word);
        models::trace::global().add(mb_->name(), text, start, pu_.now());
    }

    microblaze& pu_;
    mailbox* mb_;
    unsigned side_ = 0;
    uint64_t base_ = 0;
};

// Runs `body` as stage `stage` of `frame` on this PU and logs its cycles.
template <class F>
void stage(platform& plat, microblaze& pu, pu_ctx& ctx, int frame, const char* name, F&& body) {
    pu.begin_span(std::string(name) + " f" + std::to_string(frame));
    body();
    ctx.flush();
    const models::span_record r = pu.end_span();
    plat.log.add(frame, name, pu.basename(), r.start_cycle, r.end_cycle);
}

void put64(std::vector<uint32_t>& w, int64_t v) {
    w.push_back(uint32_t(uint64_t(v)));
    w.push_back(uint32_t(uint64_t(v) >> 32));
}
int64_t get64(const uint32_t* w) {
    return int64_t(uint64_t(w[0]) | uint64_t(w[1]) << 32);
}

uint32_t encode(uint32_t tag, uint32_t index, uint32_t buffer) {
    return tag | (index << 8) | buffer;
}

} // namespace

std::vector<uint32_t> serialize_lut(const std::vector<learned_model>& lut) {
    std::vector<uint32_t> w;
    for (const learned_model& l : lut) {
        w.push_back(l.used ? 1 : 0);
        for (int c = 0; c < 3; ++c) w.push_back(uint32_t(l.mu[c]));
        put64(w, l.w);
        for (int64_t a : l.acms.e) put64(w, a);
        const u128 d = static_cast<u128>(l.dcms);
        for (int i = 0; i < 4; ++i) w.push_back(uint32_t(d >> (32 * i)));
        for (int64_t c : l.cms.e) put64(w, c);
    }
    return w;
}

std::vector<learned_model> deserialize_lut(const std::vector<uint32_t>& words, int slots) {
    if (words.size() != std::size_t(slots) * lut_slot_words)
        throw std::invalid_argument("deserialize_lut: wrong word count");
    std::vector<learned_model> lut(static_cast<std::size_t>(slots));
    for (int s = 0; s < slots; ++s) {
        const uint32_t* w = &words[std::size_t(s) * lut_slot_words];
        learned_model& l = lut[std::size_t(s)];
        l.used = w[0] != 0;
        for (int c = 0; c < 3; ++c) l.mu[c] = int32_t(w[1 + c]);
        l.w = get64(w + 4);
        for (int i = 0; i < 6; ++i) l.acms.e[i] = get64(w + 6 + 2 * i);
        u128 d = 0;
        for (int i = 3; i >= 0; --i) d = (d << 32) | w[18 + i];
        l.dcms = static_cast<i128>(d);
        for (int i = 0; i < 6; ++i) l.cms.e[i] = get64(w + 22 + 2 * i);
    }
    return lut;
}

// ---------------------------------------------------------------------------------------------
void pu0_firmware(platform& plat, microblaze& pu) {
    const lnt_params& p = plat.algorithm();
    const int n_ps = plat.ps_count();
    const uint32_t row = uint32_t(p.width) * 3, pair = 2 * row, drow = row / 2;
    const int pairs = p.height / 2, dec_rows = p.dec_height();
    const int strips = p.width / strip_cols, strips_per_ps = strips / n_ps;
    const uint32_t seg = strip_cols * 3;                         // bytes of a strip row
    const uint64_t strip_frame_bytes = uint64_t(p.height) * seg; // a strip of the whole frame
    const uint64_t mask_strip_bytes = uint64_t(p.height) * strip_cols;
    const int subs_per_ps = dec_rows / subimage_rows / n_ps;

    pu_ctx ctx(pu);
    cdma_driver dma(pu, plat.dma);
    mailbox_end to_pu1(plat, pu, 0, 1);
    std::vector<mailbox_end> to_ps;
    for (int i = 0; i < n_ps; ++i) to_ps.emplace_back(plat, pu, 0, 2 + i);

    const local_region ring(pu.lmb(), pu0_ring, 3ull * pair);
    const local_region vsum(pu.lmb(), pu0_vsum, uint64_t(row) * 2);
    const local_region b[2] = {{*plat.ba.bram, 0, pair}, {*plat.bb.bram, 0, pair}};
    const uint64_t b_addr[2] = {plat.ba.address, plat.bb.address};
    const local_region d[2] = {{*plat.da.bram, 0, uint64_t(dec_rows_per_buffer) * drow},
                               {*plat.db.bram, 0, uint64_t(dec_rows_per_buffer) * drow}};
    const uint64_t d_addr[2] = {plat.da.address, plat.db.address};
    const uint64_t part_bytes = plat.pa.bram->size();
    const local_region part[2] = {{*plat.pa.bram, 0, part_bytes}, {*plat.pb.bram, 0, part_bytes}};
    const uint64_t p_addr[2] = {plat.pa.address, plat.pb.address};
    bool m_in_use = false;

    for (int frame = 0; frame < plat.frames(); ++frame) {
        // Frame-ready interrupt from the data acquisition system.
        while (plat.camera.frames_written() <= uint64_t(frame)) {
            pu.sync();
            if (plat.camera.frames_written() <= uint64_t(frame))
                take_interrupt(pu, plat.camera.frame_ready_event());
        }
        if (plat.camera.frames_written() > uint64_t(frame) + plat.camera.buffers())
            throw firmware_error("v1: the camera overwrote frame " + std::to_string(frame) +
                                 " before PU0 read it: the pipeline is slower than the camera and "
                                 "its ring (v1.camera.buffers, at most 64) is full; lower "
                                 "v1.camera.fps or stream fewer frames");
        const uint64_t src = plat.camera.buffer_for_frame(uint64_t(frame));
        const bool roi_valid = pu.axi_load32(uint32_t(plat.sensor_address(frame))) != 0;

        // ---- S1: stream the frame through Ba/Bb, decimate, partition -------------------------
        stage(plat, pu, ctx, frame, "S1", [&] {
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
                decimate_row(ctx, rows, p.width, ctx.view<uint16_t>(vsum),
                             ctx.view<uint8_t>(d[x], uint64_t(i % dec_rows_per_buffer) * drow));
                ctx.flush();
                if (i % dec_rows_per_buffer == dec_rows_per_buffer - 1) {
                    const int first = i - (dec_rows_per_buffer - 1);
                    d_seq[x] = dma.copy(d_addr[x], decimated_base + uint64_t(first) * drow,
                                        uint32_t(dec_rows_per_buffer) * drow);
                    for (int r = first; r <= i && roi_valid; ++r) {
                        if (r < p.roi_row || r >= p.roi_row + p.roi_rows()) continue;
                        if (m_in_use) {
                            to_pu1.expect(msg_m_free);
                            m_in_use = false;
                        }
                        d_seq[x] = dma.copy(
                            d_addr[x] + uint64_t(r - first) * drow + uint64_t(p.roi_col) * 3,
                            plat.m.address + uint64_t(r - p.roi_row) * p.roi_cols() * 3,
                            uint32_t(p.roi_cols()) * 3);
                    }
                }
            };
            for (int q = 0; q < pairs; ++q) {
                dma.ensure_done(b_seq[q % 2]);
                // Into the decimation window, and segment by segment into the partition buffer.
                const auto in = ctx.view<uint32_t>(b[q % 2]);
                const auto win = ctx.view<uint32_t>(ring, uint64_t(q % 3) * pair);
                for (uint32_t w = 0; w < pair / 4; ++w) win.store(w, in.load(w));
                ctx.charge(mix_copy_word, pair / 4);
                const int y0 = 2 * q, block = y0 / partition_rows, x = block % 2;
                if (y0 % partition_rows == 0) dma.ensure_done(p_seq[x]);
                for (int r = 0; r < 2; ++r) {
                    const int in_block = (y0 + r) % partition_rows;
                    for (int s = 0; s < strips; ++s) {
                        const auto to = ctx.view<uint32_t>(
                            part[x], (uint64_t(s) * partition_rows + in_block) * seg);
                        const uint32_t from = (uint32_t(r) * row + uint32_t(s) * seg) / 4;
                        for (uint32_t w = 0; w < seg / 4; ++w) to.store(w, in.load(from + w));
                    }
                    ctx.charge(mix_segment, uint64_t(strips));
                    ctx.charge(mix_copy_word, uint64_t(strips) * seg / 4);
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
        if (roi_valid) m_in_use = true;
        to_pu1.send(msg_roi_ready | (roi_valid ? 1u : 0u));

        // ---- S9 data: decimated sub-images into each PS PU's Ma/Mb ---------------------------
        const uint32_t sub_bytes = uint32_t(subimage_rows) * drow;
        auto send_sub = [&](int i, int j, uint32_t buf) {
            const int index = i * subs_per_ps + j;
            const ps_buffer& target = buf == 0 ? plat.ma[std::size_t(i)] : plat.mb[std::size_t(i)];
            dma.ensure_done(
                dma.copy(decimated_base + uint64_t(index) * sub_bytes, target.address, sub_bytes));
            to_ps[std::size_t(i)].send(encode(msg_subimage, uint32_t(index), buf));
        };
        for (int i = 0; i < n_ps; ++i)
            for (int j = 0; j < 2 && j < subs_per_ps; ++j) send_sub(i, j, uint32_t(j));
        for (int j = 2; j < subs_per_ps + 2; ++j)
            for (int i = 0; i < n_ps; ++i) {
                const uint32_t buf = to_ps[std::size_t(i)].expect(msg_sub_free);
                if (j < subs_per_ps) send_sub(i, j, buf);
            }
        const int h = int(to_ps[0].expect(msg_horizon));

        // ---- S10 data: strips below 2h to the PS PUs; T_S: mask strips back, consolidated ----
        const int y0 = std::min(2 * h, p.height);
        const uint32_t strip_bytes = uint32_t(p.height - y0) * seg;
        auto send_strip = [&](int i, int t, uint32_t buf) {
            const int s = i * strips_per_ps + t;
            const ps_buffer& target = buf == 0 ? plat.ma[std::size_t(i)] : plat.mb[std::size_t(i)];
            dma.ensure_done(
                dma.copy(strips_base + uint64_t(s) * strip_frame_bytes + uint64_t(y0) * seg,
                         target.address, strip_bytes));
            to_ps[std::size_t(i)].send(encode(msg_strip, uint32_t(s), buf));
        };
        for (int i = 0; i < n_ps; ++i)
            for (int t = 0; t < 2 && t < strips_per_ps; ++t) send_strip(i, t, uint32_t(t));
        bool ts_started = false;
        for (int t = 0; t < strips_per_ps; ++t)
            for (int i = 0; i < n_ps; ++i) {
                const uint32_t buf = to_ps[std::size_t(i)].expect(msg_strip_done);
                if (!ts_started) {
                    pu.begin_span("S10 T_S f" + std::to_string(frame));
                    ts_started = true;
                }
                const int s = i * strips_per_ps + t;
                dma.ensure_done(dma.copy(plat.k[std::size_t(i)].address,
                                         mask_strips_base + uint64_t(s) * mask_strip_bytes,
                                         uint32_t(mask_strip_bytes)));
                to_ps[std::size_t(i)].send(msg_mask_free);
                if (t + 2 < strips_per_ps) send_strip(i, t + 2, buf);
            }
        // T_S: strip-major mask -> row-major mask, a block of rows at a time through Pa/Pb.
        const uint64_t mask_dst = plat.mask_address(frame);
        uint64_t drain = 0;
        for (int y = 0; y < p.height; y += consolidation_rows) {
            uint64_t seq = 0;
            for (int s = 0; s < strips; ++s)
                seq = dma.copy(mask_strips_base + uint64_t(s) * mask_strip_bytes +
                                   uint64_t(y) * strip_cols,
                               plat.pa.address + uint64_t(s) * consolidation_rows * strip_cols,
                               uint32_t(consolidation_rows) * strip_cols);
            dma.ensure_done(std::max(seq, drain));
            const auto from = ctx.view<uint32_t>(part[0]);
            const auto to = ctx.view<uint32_t>(part[1]);
            for (int r = 0; r < consolidation_rows; ++r)
                for (int s = 0; s < strips; ++s)
                    for (uint32_t w = 0; w < strip_cols / 4; ++w)
                        to.store((uint32_t(r) * p.width + uint32_t(s) * strip_cols) / 4 + w,
                                 from.load((uint32_t(s) * consolidation_rows + uint32_t(r)) *
                                               strip_cols / 4 +
                                           w));
            ctx.charge(mix_segment, uint64_t(consolidation_rows) * strips);
            ctx.charge(mix_copy_word, uint64_t(consolidation_rows) * strips * strip_cols / 4);
            ctx.flush();
            drain = dma.copy(plat.pb.address, mask_dst + uint64_t(y) * p.width,
                             uint32_t(consolidation_rows) * p.width);
        }
        dma.ensure_done(drain);
        const models::span_record ts = pu.end_span();
        plat.log.add(frame, "S10", pu.basename(), ts.start_cycle, ts.end_cycle);
        plat.log.frame(frame).mask_cycle = ts.end_cycle;
        plat.log.frame(frame).roi_valid = roi_valid;
        if (plat.on_frame_done) plat.on_frame_done(frame, ts.end_cycle);
    }
}

// ---------------------------------------------------------------------------------------------
void pu1_firmware(platform& plat, microblaze& pu) {
    const lnt_params& p = plat.algorithm();
    const int n_ps = plat.ps_count();
    const int n = p.roi_pixels(), log2_n = p.roi_rows_log2 + p.roi_cols_log2;
    pu_ctx ctx(pu);
    mailbox_end to_pu0(plat, pu, 1, 0);
    std::vector<mailbox_end> to_ps;
    for (int i = 0; i < n_ps; ++i) to_ps.emplace_back(plat, pu, 1, 2 + i);
    const local_region roi(*plat.m.bram, 0, uint64_t(n) * 3);
    const local_region keys(pu.lmb(), pu1_hist_keys, uint64_t(n) * 2);
    const local_region counts(pu.lmb(), pu1_hist_counts, uint64_t(n) * 2);
    const local_region lut_mem(pu.lmb(), pu1_lut, uint64_t(p.n) * lut_slot_words * 4);
    std::vector<learned_model> lut(static_cast<std::size_t>(p.n));
    bool have_stats = false;
    rgb3 mu_s{}, var_s{};

    for (int frame = 0; frame < plat.frames(); ++frame) {
        const bool valid = (to_pu0.expect(msg_roi_ready) & 1) != 0;
        uint32_t depth = 0;
        uint64_t probes = 0;
        kmeans_result km;
        std::vector<training_model> training;
        lut_actions act;
        rgb3 mu{}, var{};
        if (valid) {
            stage(plat, pu, ctx, frame, "S2", [&] {
                mu = roi_mean(ctx, ctx.view<uint8_t>(roi), n, log2_n);
                build_histogram(ctx, ctx.view<uint8_t>(roi), n, p.shift, ctx.view<uint16_t>(keys),
                                ctx.view<uint16_t>(counts), depth, probes);
            });
            stage(plat, pu, ctx, frame, "S3", [&] {
                var = roi_variance(ctx, ctx.view<uint8_t>(roi), n, log2_n, mu);
                shift_stats(ctx, mu, var, p.shift, mu_s, var_s);
            });
            to_pu0.send(msg_m_free);
            have_stats = true;
        }
        for (mailbox_end& ps : to_ps) {
            ps.send(msg_stats | (have_stats ? 1u : 0u));
            if (!have_stats) continue;
            for (int c = 0; c < 3; ++c) ps.send(uint32_t(mu_s[c]));
            for (int c = 0; c < 3; ++c) ps.send(uint32_t(var_s[c]));
        }
        if (valid) {
            std::vector<rgb3> c0;
            stage(plat, pu, ctx, frame, "S4",
                  [&] { c0 = initial_centroids(ctx, p.k, p.levels(), mu_s); });
            stage(plat, pu, ctx, frame, "S5", [&] {
                km = kmeans(ctx, ctx.view<uint16_t>(keys), ctx.view<uint16_t>(counts), depth,
                            p.shift, c0, p.kmeans_max_iters);
            });
            stage(plat, pu, ctx, frame, "S6", [&] {
                training = covariance_sums(ctx, ctx.view<uint16_t>(keys),
                                           ctx.view<uint16_t>(counts), depth, p.shift, km);
            });
            stage(plat, pu, ctx, frame, "S7", [&] { invert_training_models(ctx, training); });
            stage(plat, pu, ctx, frame, "S8", [&] {
                act = update_lut(ctx, lut, training, p);
                const std::vector<uint32_t> words = serialize_lut(lut);
                const auto out = ctx.view<uint32_t>(lut_mem);
                for (std::size_t w = 0; w < words.size(); ++w) out.store(w, words[w]);
                ctx.charge(mix_lut_word, words.size());
            });
        } else if (frame == 0) {
            const std::vector<uint32_t> words = serialize_lut(lut); // the empty LUT
            const auto out = ctx.view<uint32_t>(lut_mem);
            for (std::size_t w = 0; w < words.size(); ++w) out.store(w, words[w]);
            ctx.flush();
        }
        const auto in = ctx.view<uint32_t>(lut_mem);
        for (mailbox_end& ps : to_ps) {
            ps.send(msg_lut);
            for (uint32_t w = 0; w < uint32_t(p.n) * lut_slot_words; ++w) ps.send(in.load(w));
            ctx.flush();
        }
        frame_timing& f = plat.log.frame(frame);
        f.hist_depth = depth;
        f.kmeans_iters = km.iterations;
        f.lut = act;
        f.roi_mean = mu;
        f.roi_var = var;
    }
}

// ---------------------------------------------------------------------------------------------
void ps_firmware(platform& plat, microblaze& pu, int index) {
    const lnt_params& p = plat.algorithm();
    const int n_ps = plat.ps_count();
    const int unit = 2 + index;
    const uint32_t drow = uint32_t(p.dec_width()) * 3, seg = strip_cols * 3;
    const int dec_rows = p.dec_height(), subs = dec_rows / subimage_rows / n_ps;
    const int strips_per_ps = p.width / strip_cols / n_ps;
    pu_ctx ctx(pu);
    mailbox_end to_pu0(plat, pu, unit, 0);
    mailbox_end to_pu1(plat, pu, unit, 1);
    std::vector<mailbox_end> peers; // PS0: every other PS; PSi: PS0
    if (index == 0)
        for (int i = 1; i < n_ps; ++i) peers.emplace_back(plat, pu, 2, 2 + i);
    else
        peers.emplace_back(plat, pu, unit, 2);
    const std::size_t buf_bytes = std::size_t(plat.ma[std::size_t(index)].bram->size());
    const local_region bufs[2] = {{*plat.ma[std::size_t(index)].bram, 0, buf_bytes},
                                  {*plat.mb[std::size_t(index)].bram, 0, buf_bytes}};
    const local_region k(*plat.k[std::size_t(index)].bram, 0, uint64_t(p.height) * strip_cols);
    const local_region sums(pu.lmb(), ps_row_sums, uint64_t(dec_rows) * 4);
    const local_region horizon_word(pu.lmb(), ps_horizon, 4);
    const local_region lut_mem(pu.lmb(), ps_lut, uint64_t(p.n) * lut_slot_words * 4);

    for (int frame = 0; frame < plat.frames(); ++frame) {
        const bool have_stats = (to_pu1.expect(msg_stats) & 1) != 0;
        rgb3 mu_s{}, var_s{};
        if (have_stats) {
            for (int c = 0; c < 3; ++c) mu_s[c] = int32_t(to_pu1.receive());
            for (int c = 0; c < 3; ++c) var_s[c] = int32_t(to_pu1.receive());
        }
        // ---- S9 (and T_HD on PS0) ----
        int h = 0;
        stage(plat, pu, ctx, frame, "S9", [&] {
            const auto sum_view = ctx.view<uint32_t>(sums);
            for (int j = 0; j < subs; ++j) {
                const uint32_t w = to_pu0.expect(msg_subimage);
                const uint32_t sub = w >> 8, buf = w & 0xff;
                for (int r = 0; r < subimage_rows && have_stats; ++r)
                    sum_view.store(
                        sub * subimage_rows + uint32_t(r),
                        nonground_row_sum(ctx, ctx.view<uint8_t>(bufs[buf], uint64_t(r) * drow),
                                          p.dec_width(), p.shift, mu_s, var_s));
                ctx.flush();
                to_pu0.send(msg_sub_free | buf);
            }
            const uint32_t mine = uint32_t(subs * subimage_rows);
            if (index == 0) {
                for (int i = 1; i < n_ps; ++i) {
                    const uint32_t count = peers[std::size_t(i - 1)].expect(msg_row_sums);
                    for (uint32_t r = 0; r < count; ++r)
                        sum_view.store(uint32_t(i) * mine + r, peers[std::size_t(i - 1)].receive());
                    ctx.flush();
                }
                if (have_stats) h = horizon_from_row_sums(ctx, sum_view, dec_rows);
                ctx.view<uint32_t>(horizon_word).store(0, uint32_t(h));
                ctx.flush();
                to_pu0.send(msg_horizon | uint32_t(h));
                for (mailbox_end& peer : peers) peer.send(msg_horizon | uint32_t(h));
            } else {
                peers[0].send(msg_row_sums | mine);
                for (uint32_t r = 0; r < mine; ++r)
                    peers[0].send(sum_view.load(uint32_t(index) * mine + r));
                ctx.flush();
                h = int(peers[0].expect(msg_horizon));
                ctx.view<uint32_t>(horizon_word).store(0, uint32_t(h));
            }
        });
        // ---- the LUT from PU1 ----
        to_pu1.expect(msg_lut);
        std::vector<uint32_t> words(static_cast<std::size_t>(p.n) * lut_slot_words);
        const auto lut_view = ctx.view<uint32_t>(lut_mem);
        for (std::size_t w = 0; w < words.size(); ++w) lut_view.store(w, to_pu1.receive());
        for (std::size_t w = 0; w < words.size(); ++w) words[w] = lut_view.load(w);
        ctx.charge(mix_lut_word, words.size());
        ctx.flush();
        const std::vector<score_model> models = scoring_models(deserialize_lut(words, p.n));

        // ---- S10 on this PU's strips ----
        const int y0 = std::min(2 * h, p.height);
        stage(plat, pu, ctx, frame, "S10", [&] {
            const auto mask = ctx.view<uint32_t>(k);
            for (int t = 0; t < strips_per_ps; ++t) {
                const uint32_t w = to_pu0.expect(msg_strip);
                const uint32_t buf = w & 0xff;
                if (t > 0) to_pu0.expect(msg_mask_free);
                // Nothing above 2h is navigable: those mask rows are cleared, not scored.
                for (uint32_t i = 0; i < uint32_t(y0) * strip_cols / 4; ++i) mask.store(i, 0);
                ctx.charge(mix_copy_word, uint64_t(y0) * strip_cols / 4);
                for (int r = 0; r < p.height - y0; ++r)
                    score_row(ctx, ctx.view<uint8_t>(bufs[buf], uint64_t(r) * seg), strip_cols,
                              p.shift, models, p.th_score,
                              ctx.view<uint8_t>(k, uint64_t(y0 + r) * strip_cols));
                ctx.flush();
                to_pu0.send(msg_strip_done | buf);
            }
        });
        to_pu0.expect(msg_mask_free);
        if (index == 0) plat.log.frame(frame).horizon = h;
    }
}

} // namespace lnt::variants::v1
