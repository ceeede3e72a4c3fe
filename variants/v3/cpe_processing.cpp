#include "variants/v3/cpe_processing.hpp"

#include "lnt/lut_words.hpp"
#include "variants/common/distribution_layout.hpp"
#include "variants/common/processing_wiring.hpp"

#include <algorithm>
#include <cstdio>

namespace lnt::variants::v3 {
namespace {

using namespace distribution;
using models::cpe::control_error;
using models::cpe::mailbox_link;

constexpr const char* ps_units_what = "scoring processing elements (CPE2, CPE3, ...)";

std::string unit_name(int unit) {
    return unit == 0 ? "pu0" : "cpe" + std::to_string(unit);
}

// Receives a word tagged `tag`; anything else is a control_error naming the element and link.
uint32_t expect(mailbox_link& l, uint32_t tag, const models::component& unit) {
    const uint32_t w = l.receive();
    if ((w & tag_mask) != tag) {
        char buf[80];
        std::snprintf(buf, sizeof buf, ": expected message 0x%02x, got word 0x%08x on ", tag >> 24,
                      w);
        throw control_error(std::string(unit.name()) + buf + l.name());
    }
    return w & ~tag_mask;
}
// A tagged word whose low byte is a buffer number below 2 (a corrupted word is an error, never
// an index out of range).
uint32_t expect_buffer(mailbox_link& l, uint32_t tag, const models::component& unit) {
    const uint32_t w = expect(l, tag, unit);
    if ((w & 0xff) >= 2)
        throw control_error(std::string(unit.name()) + ": buffer " + std::to_string(w & 0xff) +
                            " on " + l.name() + " does not exist");
    return w;
}

} // namespace

cpe_processing_system::cpe_processing_system(distribution_system& dist, bus_plan& bus)
    : dist_(dist) {
    const config::scope& s = dist.scope();
    const lnt_params& p = dist.algorithm();
    const int n = scoring_units(s, p, ps_units_what);
    std::vector<std::string> names;
    for (int i = 0; i < n; ++i) names.push_back(unit_name(2 + i));
    processing_buffers buffers = make_processing_buffers(dist, bus, names);
    m_ = std::move(buffers.m);
    ma_ = std::move(buffers.ma);
    mb_ = std::move(buffers.mb);
    k_ = std::move(buffers.k);

    cpe1_ = std::make_unique<models::cpe::roi_cpe>("cpe1", s.sub("cpe1"), p, *m_.bram);
    for (int i = 0; i < n; ++i)
        scoring_.push_back(std::make_unique<models::cpe::scoring_cpe>(
            names[std::size_t(i)].c_str(), s.sub(names[std::size_t(i)]), p,
            *ma_[std::size_t(i)].bram, *mb_[std::size_t(i)].bram, *k_[std::size_t(i)].bram));

    // PU0's side of its mailboxes is on the bus with its interrupt line to PU0's controller;
    // an element's side is its control FSM's link.
    for (const auto& [a, b] : mailbox_pairs(n)) {
        mailbox_pair mp{a, b, nullptr, "mb_" + unit_name(a) + "_" + unit_name(b)};
        mp.box = make_mailbox(s, mp.name);
        for (unsigned side = 0; side < 2; ++side) {
            const int unit = side == 0 ? a : b, peer = side == 0 ? b : a;
            if (unit == 0) {
                add_mailbox_side(bus, *mp.box, mp.name, 0, dist.pu0_irq);
            } else {
                links_.push_back({{unit, peer},
                                  &element(unit).add_mailbox(
                                      unit_name(unit) + "_to_" + unit_name(peer), *mp.box, side)});
            }
        }
        mailboxes_.push_back(std::move(mp));
    }
}

unsigned cpe_processing_system::pu0_irqs(const config::scope& s) {
    return unsigned(1 + s.get_int("ps_units", 2, 1, 8, std::string(ps_units_what) + " (paper: 2)"));
}

models::cpe::processing_element& cpe_processing_system::element(int unit) {
    if (unit == 1) return *cpe1_;
    return *scoring_.at(std::size_t(unit - 2));
}

mailbox_link& cpe_processing_system::link(int unit, int peer) {
    for (const auto& [ends, l] : links_)
        if (ends.first == unit && ends.second == peer) return *l;
    throw std::logic_error("v3: no mailbox between " + unit_name(unit) + " and " + unit_name(peer));
}

void cpe_processing_system::add_pu0_mailboxes(pu_board& pu0) {
    pu0.irqs = dist_.pu0_irq.sources;
    for (const mailbox_pair& mp : mailboxes_) {
        if (mp.a != 0) continue;
        pu0.mailbox_to[mp.b] = mp.name;
        pu0.mailbox_side[mp.b] = 0;
        pu0.mailbox_depth[mp.name] = mp.box->depth();
    }
}

processing_targets cpe_processing_system::targets() const {
    std::vector<std::string> names;
    for (const auto& e : scoring_) names.push_back(e->basename());
    return make_targets(names);
}

void cpe_processing_system::check_elaborated(const models::microblaze& pu0) {
    // One clock for every unit: the stage log compares and spans cycles of different units.
    const config::scope& s = dist_.scope();
    auto check = [&](const models::component& c) {
        if (c.clock_mhz() != pu0.clock_mhz())
            throw config::error(s.key(std::string(c.basename()) + ".clock_mhz") + " = " +
                                std::to_string(c.clock_mhz()) + " differs from " +
                                s.key("pu0.clock_mhz") + " = " + std::to_string(pu0.clock_mhz()) +
                                ": the processing elements share PU0's clock");
    };
    check(*cpe1_);
    models::check_unit_clock(*m_.bram, *cpe1_);
    for (std::size_t i = 0; i < scoring_.size(); ++i) {
        check(*scoring_[i]);
        for (const lmb_buffer* b : {&ma_[i], &mb_[i], &k_[i]})
            models::check_unit_clock(*b->bram, *scoring_[i]);
    }
}

void cpe_processing_system::run() {
    dist_.log.watch("cpe1", cpe1_->waiting_slot());
    cpe1_->run([this] { cpe1_fsm(); });
    for (int i = 0; i < int(scoring_.size()); ++i) {
        dist_.log.watch(scoring_[std::size_t(i)]->basename(),
                        scoring_[std::size_t(i)]->waiting_slot());
        scoring_[std::size_t(i)]->run([this, i] { scoring_fsm(i); });
    }
}

// CPE1's control FSM: PU1's protocol (variants/common/processing_firmware.cpp) in hardware.
void cpe_processing_system::cpe1_fsm() {
    const lnt_params& p = dist_.algorithm();
    models::cpe::roi_cpe& e = *cpe1_;
    mailbox_link& pu0 = link(1, 0);
    std::vector<mailbox_link*> to_scoring;
    for (int i = 0; i < int(scoring_.size()); ++i) to_scoring.push_back(&link(1, 2 + i));
    const std::string unit = e.basename();
    // One stage: the job from now, waited for, logged.
    auto stage = [&](int frame, const char* name, auto&& job) {
        const uint64_t start = e.now();
        const uint64_t end = job(start);
        e.wait_until(end);
        dist_.log.add(frame, name, unit, start, end);
    };
    // Words of an element memory through its port, from now; waits until the last is read.
    auto read_words = [&](models::bram_port& port, uint64_t offset, std::size_t n) {
        std::vector<uint32_t> w(n);
        e.wait_until(port.read(offset, w.data(), n * 4, e.now()));
        return w;
    };

    for (;;) {
        const bool valid = (expect(pu0, msg_roi_ready, e) & 1) != 0;
        const int frame = int(pu0.receive());
        e.set_frame(frame);
        uint32_t depth = 0;
        uint64_t probes = 0;
        kmeans_result km;
        lut_actions act;
        rgb3 mu{}, var{};
        if (valid) {
            stage(frame, "S2",
                  [&](uint64_t t) { return e.mean_and_histogram(t, mu, depth, probes); });
            stage(frame, "S3", [&](uint64_t t) { return e.variance(t, mu, var); });
            pu0.send(msg_m_free);
        }
        // valid, mu'[3], sigma'^2[3] of the last valid ROI, to every scoring element.
        const std::vector<uint32_t> stats = read_words(e.stats_port(), 0, 7);
        for (mailbox_link* l : to_scoring) {
            l->send(msg_stats | (stats[0] != 0 ? 1u : 0u));
            l->send(uint32_t(frame));
            if (stats[0] == 0) continue;
            for (int w = 1; w <= 6; ++w) l->send(stats[std::size_t(w)]);
        }
        if (valid) {
            std::vector<rgb3> c0;
            std::vector<training_model> training;
            stage(frame, "S4", [&](uint64_t t) { return e.initial_centroids(t, c0); });
            stage(frame, "S5", [&](uint64_t t) { return e.kmeans(t, c0, km); });
            stage(frame, "S6", [&](uint64_t t) { return e.covariance_sums(t, km, training); });
            stage(frame, "S7", [&](uint64_t t) { return e.invert(t, training); });
            stage(frame, "S8", [&](uint64_t t) { return e.update_lut(t, training, act); });
        }
        const std::vector<uint32_t> lut =
            read_words(e.lut_port(), 0, std::size_t(p.n) * lut_slot_words);
        for (mailbox_link* l : to_scoring) {
            l->send(msg_lut);
            for (uint32_t w : lut) l->send(w);
        }
        frame_timing& f = dist_.log.frame(frame);
        f.hist_depth = depth;
        f.kmeans_iters = km.iterations;
        f.lut = act;
        f.roi_mean = mu;
        f.roi_var = var;
    }
}

// A scoring element's control FSM: the scoring PUs' protocol in hardware.
void cpe_processing_system::scoring_fsm(int index) {
    const lnt_params& p = dist_.algorithm();
    models::cpe::scoring_cpe& e = *scoring_[std::size_t(index)];
    const int count = int(scoring_.size());
    const int dec_rows = p.dec_height(), subs = dec_rows / subimage_rows / count;
    const int strips = p.width / strip_cols / count;
    const uint32_t mine = uint32_t(subs * subimage_rows);
    mailbox_link& pu0 = link(2 + index, 0);
    mailbox_link& cpe1 = link(2 + index, 1);
    std::vector<mailbox_link*> peers; // the first element: every other; the others: the first
    if (index == 0)
        for (int i = 1; i < count; ++i) peers.push_back(&link(2, 2 + i));
    else
        peers.push_back(&link(2 + index, 2));
    const std::string unit = e.basename();
    auto job = [&](auto&& run) { e.wait_until(run(e.now())); };

    for (;;) {
        const bool have_stats = (expect(cpe1, msg_stats, e) & 1) != 0;
        const int frame = int(cpe1.receive());
        e.set_frame(frame);
        rgb3 mu_s{}, var_s{};
        if (have_stats) {
            for (int c = 0; c < 3; ++c) mu_s[c] = int32_t(cpe1.receive());
            for (int c = 0; c < 3; ++c) var_s[c] = int32_t(cpe1.receive());
        }
        // ---- S9 (and T_HD on the first element) ----
        const uint64_t s9_start = e.now();
        for (int j = 0; j < subs; ++j) {
            const uint32_t w = expect_buffer(pu0, msg_subimage, e);
            const uint32_t sub = w >> 8, buf = w & 0xff;
            if (sub >= uint32_t(dec_rows / subimage_rows))
                throw control_error(std::string(e.name()) + ": sub-image " + std::to_string(sub) +
                                    " does not exist");
            if (have_stats)
                job([&](uint64_t t) { return e.row_sums(t, int(buf), int(sub), mu_s, var_s); });
            pu0.send(msg_sub_free | buf);
        }
        int h = 0;
        models::bram_port& sums = e.row_sums_port();
        if (index == 0) {
            for (int i = 1; i < count; ++i) {
                mailbox_link& peer = *peers[std::size_t(i - 1)];
                const uint32_t n_sums = expect(peer, msg_row_sums, e);
                if (n_sums != mine)
                    throw control_error(std::string(e.name()) + ": " + std::to_string(n_sums) +
                                        " row sums on " + peer.name() + ", expected " +
                                        std::to_string(mine));
                for (uint32_t r = 0; r < n_sums; ++r) {
                    const uint32_t v = peer.receive();
                    sums.write((uint64_t(i) * mine + r) * 4, v, e.now());
                }
            }
            if (have_stats) job([&](uint64_t t) { return e.horizon(t, dec_rows, h); });
            pu0.send(msg_horizon | uint32_t(h));
            for (mailbox_link* peer : peers) peer->send(msg_horizon | uint32_t(h));
        } else {
            std::vector<uint32_t> words(mine);
            e.wait_until(sums.read(uint64_t(index) * mine * 4, words.data(), mine * 4, e.now()));
            peers[0]->send(msg_row_sums | mine);
            for (uint32_t v : words) peers[0]->send(v);
            h = int(expect(*peers[0], msg_horizon, e));
            if (h >= dec_rows)
                throw control_error(std::string(e.name()) + ": received horizon " +
                                    std::to_string(h) + " beyond the decimated frame");
        }
        dist_.log.add(frame, "S9", unit, s9_start, e.now());
        // ---- the LUT from CPE1, into the element's LUT memory ----
        expect(cpe1, msg_lut, e);
        models::bram_port& lut = e.lut_port();
        for (uint32_t w = 0; w < uint32_t(p.n) * lut_slot_words; ++w) {
            const uint32_t v = cpe1.receive();
            lut.write(uint64_t(w) * 4, v, e.now());
        }
        job([&](uint64_t t) { return e.load_models(t); });

        // ---- S10 on this element's strips ----
        const int y0 = std::min(2 * h, p.height);
        const uint64_t s10_start = e.now();
        for (int t = 0; t < strips; ++t) {
            const uint32_t buf = expect_buffer(pu0, msg_strip, e) & 0xff;
            if (t > 0) expect(pu0, msg_mask_free, e);
            job([&](uint64_t c) { return e.score_strip(c, int(buf), y0); });
            pu0.send(msg_strip_done | buf);
        }
        dist_.log.add(frame, "S10", unit, s10_start, e.now());
        expect(pu0, msg_mask_free, e);
        if (index == 0) dist_.log.frame(frame).horizon = h;
    }
}

void cpe_processing_system::observe(frame_observation& o, uint32_t depth) {
    const lnt_params& p = dist_.algorithm();
    models::unit_bram& stats_mem = cpe1_->stats();
    uint32_t stats[models::cpe::roi_cpe::stats_words];
    stats_mem.peek(0, stats, sizeof stats);
    const std::string stats_name = stats_mem.name();
    o.shifted_stats = {{int32_t(stats[1]), int32_t(stats[2]), int32_t(stats[3]), int32_t(stats[4]),
                        int32_t(stats[5]), int32_t(stats[6])},
                       stats_name,
                       4,
                       4};
    o.roi_stats = {{int32_t(stats[7]), int32_t(stats[8]), int32_t(stats[9]), int32_t(stats[10]),
                    int32_t(stats[11]), int32_t(stats[12])},
                   stats_name,
                   28,
                   4};
    o.hist_keys = {std::vector<uint16_t>(depth), cpe1_->hist_keys().name(), 0, 2};
    o.hist_counts = {std::vector<uint16_t>(depth), cpe1_->hist_counts().name(), 0, 2};
    cpe1_->hist_keys().peek(0, o.hist_keys.value.data(), depth * 2);
    cpe1_->hist_counts().peek(0, o.hist_counts.value.data(), depth * 2);
    auto read_lut = [&](models::unit_bram& mem) {
        std::vector<uint32_t> words(std::size_t(p.n) * lut_slot_words);
        mem.peek(0, words.data(), words.size() * 4);
        return observed<std::vector<learned_model>>{deserialize_lut(words, p.n), mem.name(), 0,
                                                    lut_slot_words * 4};
    };
    o.lut = read_lut(cpe1_->lut());
    models::unit_bram& sums = scoring_[0]->row_sums_memory();
    o.row_sums = {std::vector<uint32_t>(std::size_t(p.dec_height())), sums.name(), 0, 4};
    sums.peek(0, o.row_sums.value.data(), o.row_sums.value.size() * 4);
    o.lut_received.clear();
    for (auto& e : scoring_) o.lut_received.push_back(read_lut(e->lut()));
}

} // namespace lnt::variants::v3
