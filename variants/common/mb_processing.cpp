#include "variants/common/mb_processing.hpp"

#include "variants/common/processing_wiring.hpp"

#include <algorithm>

namespace lnt::variants {
namespace {

using namespace distribution;

// PU1's local memory (offsets in its LMB).
inline constexpr uint32_t pu1_hist_keys = 0x0000;   // 8192 x uint16
inline constexpr uint32_t pu1_hist_counts = 0x4000; // 8192 x uint16
inline constexpr uint32_t pu1_lut = 0x8000;         // N x lut_slot_words x uint32
inline constexpr uint32_t pu1_stats = 0xC000;       // stats_words x uint32
// A scoring PU's local memory.
inline constexpr uint32_t ps_row_sums = 0x0000; // H/2 x uint32 (both halves on PS0)
inline constexpr uint32_t ps_horizon = 0x0400;  // the frame's h
inline constexpr uint32_t ps_lut = 0x0800;      // N x lut_slot_words x uint32

constexpr const char* ps_units_what = "sub-image PUs of the processing system";

std::string unit_name(int unit) {
    return "pu" + std::to_string(unit);
}

} // namespace

mb_processing_system::mb_processing_system(distribution_system& dist, bus_plan& bus) : dist_(dist) {
    const config::scope& s = dist.scope();
    const lnt_params& p = dist.algorithm();
    const int n = scoring_units(s, p, ps_units_what);
    // Each PU with its interrupt controller on its Interrupt input.
    // Mailbox lines: PU1 has one to PU0 and one to each scoring PU; PS0 to PU0, PU1 and every
    // other scoring PU; the others to PU0, PU1 and PS0.
    auto add_unit = [&](const std::string& u, const std::vector<int>& stages, unsigned irq_inputs) {
        auto pu = std::make_unique<models::microblaze>(u.c_str(), s.sub(u), stages);
        bus.add_master(u, pu->dp().socket);
        irq_.push_back(std::make_unique<unit_interrupts>(u, s, irq_inputs));
        pu->irq.bind(irq_.back()->intc.irq());
        bus.add_slave(u + "_intc", bus.next_window(intc_base, 0x1000), 0x1000,
                      irq_.back()->intc.s_axi_lite);
        return pu;
    };
    pu1_ = add_unit("pu1", {2, 3, 4, 5, 6, 7, 8}, unsigned(1 + n));
    for (int i = 0; i < n; ++i)
        ps_.push_back(add_unit(unit_name(2 + i), {9, 10}, i == 0 ? unsigned(n + 1) : 3u));

    // Mailboxes: PU0-PU1, then for every scoring PU: PU0-PS, PU1-PS, and PS0-PSi for i > 0.
    for (const auto& [a, b] : mailbox_pairs(n)) {
        mailbox_pair mp{a, b, nullptr, "mb_" + unit_name(a) + "_" + unit_name(b)};
        mp.box = make_mailbox(s, mp.name);
        for (unsigned side = 0; side < 2; ++side)
            add_mailbox_side(bus, *mp.box, mp.name, side, interrupts_of(side == 0 ? a : b));
        mailboxes_.push_back(std::move(mp));
    }

    std::vector<std::string> names;
    for (int i = 0; i < n; ++i) names.push_back(unit_name(2 + i));
    processing_buffers buffers = make_processing_buffers(dist, bus, names);
    m_ = std::move(buffers.m);
    ma_ = std::move(buffers.ma);
    mb_ = std::move(buffers.mb);
    k_ = std::move(buffers.k);
}

int mb_processing_system::units(const config::scope& s) {
    return int(s.get_int("ps_units", 2, 1, 8, std::string(ps_units_what) + " (paper: 2)"));
}

unsigned mb_processing_system::pu0_irqs(const config::scope& s) {
    return unsigned(1 + units(s));
}

std::vector<models::microblaze*> mb_processing_system::units() {
    std::vector<models::microblaze*> u{pu1_.get()};
    for (auto& pu : ps_) u.push_back(pu.get());
    return u;
}

local_layout mb_processing_system::pu1_layout() const {
    const lnt_params& p = dist_.algorithm();
    local_layout l;
    // Estimate: K-means, CMS, the 128-bit match test and LUT update, drivers.
    l.code_bytes = 24 * 1024;
    l.add("histogram keys", pu1_hist_keys, uint64_t(p.roi_pixels()) * 2)
        .add("histogram counts", pu1_hist_counts, uint64_t(p.roi_pixels()) * 2)
        .add("LUT", pu1_lut, uint64_t(p.n) * lut_slot_words * 4)
        .add("statistics", pu1_stats, stats_words * 4);
    return l;
}

local_layout mb_processing_system::ps_layout() const {
    const lnt_params& p = dist_.algorithm();
    local_layout l;
    // Estimate: the ground test, horizon search, 128-bit scoring test, drivers.
    l.code_bytes = 16 * 1024;
    l.add("row sums", ps_row_sums, uint64_t(p.dec_height()) * 4)
        .add("horizon", ps_horizon, 4)
        .add("LUT", ps_lut, uint64_t(p.n) * lut_slot_words * 4);
    return l;
}

void mb_processing_system::check_elaborated() {
    const config::scope& s = dist_.scope();
    pu1_layout().check_and_report(*pu1_, s.key("pu1.lmb.size_bytes"));
    for (auto& pu : ps_)
        ps_layout().check_and_report(*pu, s.key(std::string(pu->basename()) + ".lmb.size_bytes"));
    // Memories on a PU's local bus run at its clock.
    models::check_unit_clock(pu1_->lmb(), *pu1_);
    models::check_unit_clock(*m_.bram, *pu1_);
    for (std::size_t i = 0; i < ps_.size(); ++i) {
        models::check_unit_clock(ps_[i]->lmb(), *ps_[i]);
        for (const lmb_buffer* b : {&ma_[i], &mb_[i], &k_[i]})
            models::check_unit_clock(*b->bram, *ps_[i]);
    }
}

unit_interrupts& mb_processing_system::interrupts_of(int unit) {
    return unit == 0 ? dist_.pu0_irq : *irq_[std::size_t(unit - 1)];
}

void mb_processing_system::add_mailboxes(pu_board& b, int unit) {
    for (const mailbox_pair& mp : mailboxes_) {
        if (mp.a != unit && mp.b != unit) continue;
        const int peer = mp.a == unit ? mp.b : mp.a;
        b.mailbox_to[peer] = mp.name;
        b.mailbox_side[peer] = mp.a == unit ? 0 : 1;
        b.mailbox_depth[mp.name] = mp.box->depth();
    }
}

void mb_processing_system::add_pu0_mailboxes(pu_board& pu0) {
    pu0.irqs = dist_.pu0_irq.sources;
    add_mailboxes(pu0, 0);
}

pu_board mb_processing_system::pu1_board() {
    const lnt_params& p = dist_.algorithm();
    pu_board b{*pu1_, dist_.map(), p, dist_.log, {}, "pu1_intc", irq_[0]->sources, {}, {}, {}};
    b.lmb.emplace(pu1_local::roi, local_region(*m_.bram, 0, uint64_t(p.roi_pixels()) * 3));
    b.lmb.emplace(pu1_local::keys,
                  local_region(pu1_->lmb(), pu1_hist_keys, uint64_t(p.roi_pixels()) * 2));
    b.lmb.emplace(pu1_local::counts,
                  local_region(pu1_->lmb(), pu1_hist_counts, uint64_t(p.roi_pixels()) * 2));
    b.lmb.emplace(pu1_local::lut,
                  local_region(pu1_->lmb(), pu1_lut, uint64_t(p.n) * lut_slot_words * 4));
    b.lmb.emplace(pu1_local::stats, local_region(pu1_->lmb(), pu1_stats, stats_words * 4));
    add_mailboxes(b, 1);
    return b;
}

pu_board mb_processing_system::ps_board(int i) {
    const lnt_params& p = dist_.algorithm();
    models::microblaze& pu = *ps_[std::size_t(i)];
    pu_board b{pu,
               dist_.map(),
               p,
               dist_.log,
               {},
               std::string(pu.basename()) + "_intc",
               irq_[std::size_t(i) + 1]->sources,
               {},
               {},
               {}};
    b.lmb.emplace(ps_local::buffer[0],
                  local_region(*ma_[std::size_t(i)].bram, 0, ma_[std::size_t(i)].bram->size()));
    b.lmb.emplace(ps_local::buffer[1],
                  local_region(*mb_[std::size_t(i)].bram, 0, mb_[std::size_t(i)].bram->size()));
    b.lmb.emplace(ps_local::k,
                  local_region(*k_[std::size_t(i)].bram, 0, uint64_t(p.height) * strip_cols));
    b.lmb.emplace(ps_local::row_sums,
                  local_region(pu.lmb(), ps_row_sums, uint64_t(p.dec_height()) * 4));
    b.lmb.emplace(ps_local::horizon, local_region(pu.lmb(), ps_horizon, 4));
    b.lmb.emplace(ps_local::lut,
                  local_region(pu.lmb(), ps_lut, uint64_t(p.n) * lut_slot_words * 4));
    add_mailboxes(b, 2 + i);
    return b;
}

processing_targets mb_processing_system::targets() const {
    std::vector<std::string> names;
    for (int i = 0; i < int(ps_.size()); ++i) names.push_back(unit_name(2 + i));
    return make_targets(names);
}

void mb_processing_system::run(pu1_compute& pu1, const std::function<ps_compute&(int)>& ps) {
    pu1_->run([this, &pu1](models::microblaze&) {
        pu_board b = pu1_board();
        pu1_firmware(b, pu1, [this] {
            std::vector<int> units;
            for (int i = 0; i < int(ps_.size()); ++i) units.push_back(2 + i);
            return units;
        }());
    });
    for (int i = 0; i < int(ps_.size()); ++i)
        ps_[std::size_t(i)]->run([this, &compute = ps(i), i](models::microblaze&) {
            pu_board b = ps_board(i);
            ps_firmware(b, compute, i, int(ps_.size()));
        });
}

void mb_processing_system::observe(frame_observation& o, uint32_t depth) {
    const lnt_params& p = dist_.algorithm();
    models::lmb_bram& lmb1 = pu1_->lmb();
    const std::string lmb1_name = lmb1.name();
    uint32_t stats[stats_words];
    lmb1.peek(pu1_stats, stats, sizeof stats);
    o.shifted_stats = {{int32_t(stats[1]), int32_t(stats[2]), int32_t(stats[3]), int32_t(stats[4]),
                        int32_t(stats[5]), int32_t(stats[6])},
                       lmb1_name,
                       pu1_stats + 4,
                       4};
    o.roi_stats = {{int32_t(stats[7]), int32_t(stats[8]), int32_t(stats[9]), int32_t(stats[10]),
                    int32_t(stats[11]), int32_t(stats[12])},
                   lmb1_name,
                   pu1_stats + 28,
                   4};
    o.hist_keys = {std::vector<uint16_t>(depth), lmb1_name, pu1_hist_keys, 2};
    o.hist_counts = {std::vector<uint16_t>(depth), lmb1_name, pu1_hist_counts, 2};
    lmb1.peek(pu1_hist_keys, o.hist_keys.value.data(), depth * 2);
    lmb1.peek(pu1_hist_counts, o.hist_counts.value.data(), depth * 2);
    auto read_lut = [&](models::lmb_bram& mem, uint32_t at) {
        std::vector<uint32_t> words(std::size_t(p.n) * lut_slot_words);
        mem.peek(at, words.data(), words.size() * 4);
        return observed<std::vector<learned_model>>{deserialize_lut(words, p.n), mem.name(), at,
                                                    lut_slot_words * 4};
    };
    o.lut = read_lut(lmb1, pu1_lut);
    models::lmb_bram& lmb2 = ps_[0]->lmb();
    o.row_sums = {std::vector<uint32_t>(std::size_t(p.dec_height())), lmb2.name(), ps_row_sums, 4};
    lmb2.peek(ps_row_sums, o.row_sums.value.data(), o.row_sums.value.size() * 4);
    o.lut_received.clear();
    for (auto& pu : ps_) o.lut_received.push_back(read_lut(pu->lmb(), ps_lut));
}

} // namespace lnt::variants
