// The loop table (models/microblaze/loop_costs.hpp) and what a MicroBlaze charges for the LNT
// kernels, stage by stage.
//
// The stage test runs S1-S10 on small frames on a PU, every array in its LMB behind kernel views,
// and compares each stage's cycles exactly with a derivation written here: the table's mixes,
// the instruction-class costs of timing-facts.md (written out below, not read from the model),
// the PU's scale of the stage, and trip and access counts this test works out itself from the
// data (its own histogram search, its own replay of the LUT update; K-means iterations, the
// horizon and the model tests come from the golden model's results).
#include "models/microblaze/loop_costs.hpp"

#include "lnt/golden.hpp"
#include "lnt/kernels.hpp"
#include "models/memory/bram.hpp"
#include "models/microblaze/microblaze.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <systemc>
#include <vector>

using lnt::loop;
using lnt::models::cost_of;
using lnt::models::firmware_loop;
using lnt::models::lmb_view;
using lnt::models::microblaze;
using lnt::models::op;

namespace {

// ---- The table itself ---------------------------------------------------------------------

// Every loop is measured, in every option set's table: a kernel loop's source names the
// compiler, the flags, the frames and the CSV term; a firmware loop's the calibration source
// (hal.cpp) and the term, and it charges nothing per report.
TEST(table, has_every_loop_with_its_sequence_and_its_source) {
    std::set<std::string> names;
    std::set<int> stages;
    for (std::size_t i = 0; i < lnt::loop_count; ++i) {
        const auto& c = cost_of(loop(i));
        EXPECT_EQ(std::string(c.name), lnt::loop_infos[i].name);
        EXPECT_EQ(c.stage, lnt::loop_infos[i].stage) << c.name;
        stages.insert(c.stage);
        names.insert(c.name);
    }
    for (std::size_t i = 0; i < lnt::models::firmware_loop_count; ++i) {
        const auto& c = cost_of(firmware_loop(i));
        EXPECT_EQ(c.stage, 0) << c.name;
        names.insert(c.name);
    }
    EXPECT_EQ(names.size(), lnt::loop_count + lnt::models::firmware_loop_count) << "unique names";
    EXPECT_EQ(stages, (std::set<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
    ASSERT_EQ(std::string(lnt::models::option_sets().front().name), "firmware");
    for (const auto& set : lnt::models::option_sets())
        for (const auto& c : lnt::models::loop_costs(set.name)) {
            EXPECT_EQ(c.source.rfind("measured: microblazeel-elf-g++", 0), 0u) << c.name;
            EXPECT_NE(c.source.find("-O2"), std::string::npos) << c.name;
            EXPECT_NE(c.source.find(set.flags), std::string::npos) << set.name << " " << c.name;
            EXPECT_NE(c.source.find(std::string("loop-costs.csv options ") + set.name + ","),
                      std::string::npos)
                << set.name << " " << c.name;
            if (c.stage == 0) {
                EXPECT_NE(c.source.find("hal.cpp"), std::string::npos) << c.name;
                EXPECT_EQ(c.per_report.instructions(), 0u) << c.name;
            } else {
                EXPECT_NE(c.source.find("synthetic:1"), std::string::npos) << c.name;
            }
        }
    for (const auto& c : lnt::models::loop_costs()) {
        // refresh_inverse runs as often as update_model, which holds its measurement.
        if (std::string(c.name) == "refresh_inverse") {
            EXPECT_EQ(c.mix.instructions() + c.per_report.instructions(), 0u);
            continue;
        }
        ASSERT_FALSE(c.sequence.empty()) << c.name;
        uint32_t listed = 0;
        for (const auto& i : c.sequence) {
            EXPECT_GT(i.count, 0u) << c.name;
            EXPECT_GT(std::string(i.text).size(), 3u) << c.name;
            if (!i.via_view) listed += i.count;
            if (i.via_view) {
                EXPECT_TRUE(i.cls == op::load || i.cls == op::store) << c.name;
            }
        }
        EXPECT_EQ(c.mix.instructions(), listed) << c.name << ": the mix is the listed sequence";
        // Every loop branches somewhere in a trip but hist_pixel, whose trips hist_found and
        // hist_new hold.
        if (std::string(c.name) != "hist_pixel") {
            EXPECT_GE(c.mix[op::branch_taken] + c.mix[op::branch_taken_unfilled] +
                          c.mix[op::branch_not_taken],
                      1u)
                << c.name;
        }
    }
}

// The double counts issue 7 found: vsum and the row sums are views, their loads are the views'.
// The compiled vertical taps and horizon search load nothing else (decimate_horizontal reloads
// spilled values, the loop bound and clamp101's constants, about one a trip: locals, its mix's).
TEST(table, view_loads_are_not_in_the_mixes) {
    EXPECT_EQ(cost_of(loop::decimate_vertical).mix[op::load], 0u);
    EXPECT_EQ(cost_of(loop::horizon_row).mix[op::load], 0u);
    uint32_t vertical_view_loads = 0;
    for (const auto& i : cost_of(loop::decimate_vertical).sequence)
        if (i.via_view && i.cls == op::load) vertical_view_loads += i.count;
    EXPECT_EQ(vertical_view_loads, 5u) << "one load per source row, the centre row's once";
}

// ---- Per-stage derivation -------------------------------------------------------------------

// Cycles per instruction, in 1/1000 cycle, from timing-facts.md "MicroBlaze" for a
// configuration (the parameters set below; the model's defaults for the rest).
struct class_costs {
    uint64_t alu, load, store, mul, bshift, div, taken, not_taken;
    uint64_t of(op o) const {
        switch (o) {
        case op::alu:
            return alu;
        case op::load:
            return load;
        case op::store:
            return store;
        case op::mul:
            return mul;
        case op::bshift:
            return bshift;
        case op::div:
            return div;
        case op::branch_taken:
            return taken;
        case op::branch_taken_unfilled:
            return 3000; // "branch taken, no delay slot": 3 in every configuration
        case op::branch_not_taken:
            return not_taken;
        default:
            return 0; // no FSL in the kernels
        }
    }
};

struct config_case {
    const char* name;
    std::vector<std::pair<std::string, std::string>> sets; // under the PU's scope
    class_costs cost;
    std::array<uint64_t, 10> scale_quarters; // scale.S1..S10 times 4
    const char* option_set; // the measured table the parameters select (use_div: divider)
};

const config_case configs[] = {
    // Defaults: 5-stage, hardware multiplier and barrel shifter, no divider. load 1 + 0.5
    // (load_use_stall), store 1, mul 1 + 1 (mul_use_stall), software divide 100, taken branch
    // 2 (delay slot filled), not taken 1.
    {"defaults",
     {},
     {1000, 1500, 1000, 2000, 1000, 100000, 2000, 1000},
     {4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
     "firmware"},
    // 3-stage with the divider, half the delay slots filled, every stage scaled differently:
    // load 2, store 2, mul 3, shift 2, idiv 35, taken 0.5 * 2 + 0.5 * 3.
    {"p3_div_half_slots_scaled",
     {{"pipeline", "3"},
      {"use_div", "true"},
      {"delay_slot_filled", "0.5"},
      {"scale.S1", "1.5"},
      {"scale.S2", "0.75"},
      {"scale.S3", "2"},
      {"scale.S4", "0.5"},
      {"scale.S5", "1.25"},
      {"scale.S6", "1.75"},
      {"scale.S7", "0.25"},
      {"scale.S8", "3"},
      {"scale.S9", "1.5"},
      {"scale.S10", "0.5"}},
     {1000, 2000, 2000, 3000, 2000, 35000, 2500, 1000},
     {6, 3, 8, 2, 5, 7, 1, 12, 6, 2},
     "divider"},
    // No barrel shifter (a shift: soft_shift_amount 4 single-bit shifts), no delay slot filled
    // (taken 3), every load stalling (load 1 + 1).
    {"no_barrel_no_slots",
     {{"use_barrel", "false"}, {"delay_slot_filled", "0"}, {"load_use_stall", "1"}},
     {1000, 2000, 1000, 2000, 4000, 100000, 3000, 1000},
     {4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
     "firmware"},
};

// What one stage does, counted by this test: trips and reports (ctx.loop calls) of each loop
// and view accesses.
struct stage_work {
    std::map<loop, uint64_t> trips, reports;
    uint64_t view_loads = 0, view_stores = 0;
    // Trips of loops each reported `times` times.
    void set(std::map<loop, uint64_t> t, uint64_t times) {
        for (const auto& [l, n] : t) reports[l] = times;
        trips = std::move(t);
    }
};

uint64_t expected_milli(const stage_work& w, int stage, const config_case& cfg) {
    uint64_t total = 0;
    for (const auto& [l, trips] : w.trips) {
        EXPECT_EQ(lnt::info(l).stage, stage) << lnt::info(l).name;
        const auto& table = lnt::models::loop_costs(cfg.option_set);
        const auto& mix = table[std::size_t(l)].mix;
        for (std::size_t c = 0; c < lnt::models::op_count; ++c)
            total += trips * mix.n[c] * cfg.cost.of(op(c)) * cfg.scale_quarters[stage - 1] / 4;
    }
    for (const auto& [l, reports] : w.reports) {
        const auto& per_report = lnt::models::loop_costs(cfg.option_set)[std::size_t(l)].per_report;
        for (std::size_t c = 0; c < lnt::models::op_count; ++c)
            total +=
                reports * per_report.n[c] * cfg.cost.of(op(c)) * cfg.scale_quarters[stage - 1] / 4;
    }
    return total + w.view_loads * cfg.cost.load + w.view_stores * cfg.cost.store;
}

// A small terrain frame: sky above a third of the height, textured ground below, a dark rock.
lnt::rgb_image terrain(int w, int h, std::array<int, 3> ground, uint32_t seed) {
    lnt::rgb_image img(w, h);
    std::mt19937 rng(seed);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool sky = y < h / 3, rock = !sky && x > w / 2 && x < w / 2 + 4 && y > h / 2;
            for (int c = 0; c < 3; ++c) {
                const int base = sky ? std::array<int, 3>{90, 140, 220}[c] : rock ? 30 : ground[c];
                const int v = base + int(rng() % 49) - 24;
                img.row(y)[x * 3 + c] = uint8_t(std::clamp(v, 0, 255));
            }
        }
    return img;
}

// The LUT update's control flow (lnt-algorithm.md S8), replayed on this test's own copy of the
// LUT: which slots each search visits, which match tests it makes, what it updates.
void replay_lut_update(std::vector<lnt::learned_model>& lut,
                       const std::vector<lnt::training_model>& training, const lnt::lnt_params& p,
                       stage_work& w) {
    std::vector<std::size_t> aside;
    for (std::size_t ti = 0; ti < training.size(); ++ti) {
        const lnt::training_model& t = training[ti];
        std::size_t match = lut.size();
        for (std::size_t s = 0; s < lut.size(); ++s) {
            ++w.trips[loop::slot_scan];
            ++w.reports[loop::slot_scan];
            if (!lut[s].used) continue;
            ++w.trips[loop::match_test];
            ++w.reports[loop::match_test];
            if (lnt::models_match(lut[s], t, p.th_match)) {
                match = s;
                break;
            }
        }
        if (match < lut.size()) {
            lnt::learned_model& l = lut[match];
            const int64_t sum = l.w + t.w;
            for (int c = 0; c < 3; ++c)
                l.mu[c] =
                    int32_t((int64_t(l.mu[c]) * l.w + int64_t(t.mu[c]) * t.w + sum / 2) / sum);
            for (int i = 0; i < 6; ++i) l.cms.e[i] += t.cms.e[i];
            l.w = sum;
            ++w.trips[loop::update_model];
            ++w.reports[loop::update_model];
            for (; l.w > p.w_cap; ++w.trips[loop::halve_model], ++w.reports[loop::halve_model]) {
                l.w /= 2;
                for (auto& e : l.cms.e) e >>= 1;
            }
            ++w.trips[loop::refresh_inverse];
            ++w.reports[loop::refresh_inverse];
            continue;
        }
        std::size_t empty = lut.size();
        for (std::size_t s = 0; s < lut.size() && empty == lut.size(); ++s) {
            ++w.trips[loop::slot_scan];
            ++w.reports[loop::slot_scan];
            if (!lut[s].used) empty = s;
        }
        if (empty < lut.size())
            lut[empty] = {true, t.mu, t.cms, t.w, {}, 0};
        else
            aside.push_back(ti);
    }
    while (!aside.empty()) {
        w.trips[loop::slot_scan] += aside.size() + lut.size();
        ++w.reports[loop::slot_scan]; // one report a round
        std::size_t heaviest = 0, lightest = 0;
        for (std::size_t i = 0; i < aside.size(); ++i)
            if (training[aside[i]].w > training[aside[heaviest]].w) heaviest = i;
        for (std::size_t s = 0; s < lut.size(); ++s)
            if (lut[s].w < lut[lightest].w) lightest = s;
        const lnt::training_model& t = training[aside[heaviest]];
        if (lut[lightest].w >= t.w) break; // the rest are discarded
        lut[lightest] = {true, t.mu, t.cms, t.w, {}, 0};
        aside.erase(aside.begin() + std::ptrdiff_t(heaviest));
    }
}

void PrintTo(const config_case& c, std::ostream* os) {
    *os << c.name;
}

class stages : public ::testing::TestWithParam<config_case> {};

TEST_P(stages, cycles_are_the_table_times_the_trips_for_every_stage) {
    const config_case& cfg = GetParam();
    lnt::lnt_params p;
    p.width = 32;
    p.height = 24;
    p.roi_rows_log2 = 2; // 4 x 8 ROI pixels
    p.roi_cols_log2 = 3;
    p.roi_row = 6;
    p.roi_col = 4;
    p.k = 3;
    p.n = 4;
    p.w_cap = 12; // updates halve
    lnt::validate(p);
    // A, A again (its training models update their slots), then other ground (additions,
    // then the LUT is full: replacement or discard).
    const std::vector<lnt::rgb_image> frames = {terrain(p.width, p.height, {120, 90, 60}, 1),
                                                terrain(p.width, p.height, {120, 90, 60}, 1),
                                                terrain(p.width, p.height, {60, 140, 50}, 2)};
    lnt::golden_model golden(p);
    std::vector<lnt::frame_result> want;
    for (const auto& f : frames) want.push_back(golden.process(f));

    lnt::config::registry reg;
    for (const auto& [k, v] : cfg.sets) reg.set("pu." + k, v, "test");
    microblaze pu("pu", lnt::config::scope(reg, "pu"));
    lnt::models::axi_bram stub("stub", lnt::config::scope(reg, "stub"));
    pu.dp().socket.bind(stub.socket());
    reg.check_all_used();

    // LMB layout of the arrays the kernels work on.
    const int W = p.width, H = p.height, dw = p.dec_width(), dh = p.dec_height();
    const int n = p.roi_pixels(), log2_n = p.roi_rows_log2 + p.roi_cols_log2;
    const uint64_t pixels = uint64_t(n), rows = uint64_t(dh), k = uint64_t(p.k);
    constexpr uint32_t frame_at = 0x0000, vsum_at = 0x1000, dec_at = 0x2000, roi_at = 0x3000,
                       keys_at = 0x3400, counts_at = 0x3800, sums_at = 0x3C00, mask_at = 0x4000;

    std::vector<std::array<uint64_t, 10>> got(frames.size());
    std::vector<std::vector<lnt::learned_model>> luts;
    std::vector<int> horizons;
    std::vector<std::vector<uint8_t>> masks;
    pu.run([&](microblaze& m) {
        std::vector<lnt::learned_model> lut(std::size_t(p.n));
        for (std::size_t f = 0; f < frames.size(); ++f) {
            m.lmb().poke(frame_at, frames[f].px.data(), frames[f].px.size());
            uint64_t t = m.cycle();
            const auto lap = [&](int stage) {
                got[f][std::size_t(stage - 1)] = m.cycle() - t;
                t = m.cycle();
            };
            const auto bytes = [&](uint32_t at) { return lmb_view<uint8_t>{&m, at}; };
            // S1
            for (int i = 0; i < dh; ++i) {
                const lmb_view<uint8_t> taps[5] = {
                    bytes(frame_at + uint32_t(lnt::clamp101(2 * i - 2, H) * W * 3)),
                    bytes(frame_at + uint32_t(lnt::clamp101(2 * i - 1, H) * W * 3)),
                    bytes(frame_at + uint32_t(2 * i * W * 3)),
                    bytes(frame_at + uint32_t(lnt::clamp101(2 * i + 1, H) * W * 3)),
                    bytes(frame_at + uint32_t(lnt::clamp101(2 * i + 2, H) * W * 3))};
                lnt::decimate_row(m, taps, W, lmb_view<uint16_t>{&m, vsum_at},
                                  bytes(dec_at + uint32_t(i * dw * 3)));
            }
            lap(1);
            // The ROI into its own array, outside the costed time (V1's CDMA does this).
            std::vector<uint8_t> row(std::size_t(p.roi_cols()) * 3);
            for (int r = 0; r < p.roi_rows(); ++r) {
                m.lmb().peek(dec_at + uint64_t((p.roi_row + r) * dw + p.roi_col) * 3, row.data(),
                             row.size());
                m.lmb().poke(roi_at + uint64_t(r) * row.size(), row.data(), row.size());
            }
            const auto roi = bytes(roi_at);
            const lmb_view<uint16_t> keys{&m, keys_at}, counts{&m, counts_at};
            // S2
            const lnt::rgb3 mu = lnt::roi_mean(m, roi, n, log2_n);
            uint32_t depth = 0;
            uint64_t probes = 0;
            lnt::build_histogram(m, roi, n, p.shift, keys, counts, depth, probes);
            lap(2);
            // S3
            const lnt::rgb3 var = lnt::roi_variance(m, roi, n, log2_n, mu);
            lnt::rgb3 mu_s, var_s;
            lnt::shift_stats(m, mu, var, p.shift, mu_s, var_s);
            lap(3);
            // S4 - S8
            const auto c0 = lnt::initial_centroids(m, p.k, p.levels(), mu_s);
            lap(4);
            const auto km = lnt::kmeans(m, keys, counts, depth, p.shift, c0, p.kmeans_max_iters);
            lap(5);
            auto training = lnt::covariance_sums(m, keys, counts, depth, p.shift, km);
            lap(6);
            lnt::invert_training_models(m, training);
            lap(7);
            lnt::update_lut(m, lut, training, p);
            lap(8);
            luts.push_back(lut);
            // S9
            const lmb_view<uint32_t> sums{&m, sums_at};
            for (int r = 0; r < dh; ++r)
                sums.store(std::size_t(r),
                           lnt::nonground_row_sum(m, bytes(dec_at + uint32_t(r * dw * 3)), dw,
                                                  p.shift, mu_s, var_s));
            const int h = lnt::horizon_from_row_sums(m, sums, dh);
            lap(9);
            horizons.push_back(h);
            // S10
            const auto models = lnt::scoring_models(lut);
            for (int y = std::min(2 * h, H); y < H; ++y)
                lnt::score_row(m, bytes(frame_at + uint32_t(y * W * 3)), W, p.shift, models,
                               p.th_score, bytes(mask_at + uint32_t(y * W)));
            lap(10);
            std::vector<uint8_t> mask(std::size_t(W) * H);
            m.lmb().peek(mask_at, mask.data(), mask.size());
            for (int y = 0; y < std::min(2 * h, H); ++y)
                std::fill_n(mask.begin() + std::ptrdiff_t(y) * W, W, uint8_t(0)); // not scored
            masks.push_back(mask);
        }
    });
    sc_core::sc_start();

    // The kernels computed what golden computes, on these frames.
    ASSERT_EQ(luts.size(), frames.size());
    for (std::size_t f = 0; f < frames.size(); ++f) {
        EXPECT_EQ(luts[f], want[f].lut) << "frame " << f;
        EXPECT_EQ(horizons[f], want[f].horizon) << "frame " << f;
        EXPECT_EQ(masks[f], want[f].mask.px) << "frame " << f;
    }

    // The derivation, frame by frame.
    std::map<loop, uint64_t> all_trips;
    std::vector<lnt::learned_model> lut(std::size_t(p.n));
    uint64_t clock_milli = 0; // the PU's time: whole cycles pass, fractions carry over
    for (std::size_t f = 0; f < frames.size(); ++f) {
        const lnt::frame_result& r = want[f];
        std::array<stage_work, 10> w;
        // S1: per decimated row, 3W vertical elements (5 row loads, a vsum store each) and
        // 3W/2 horizontal values (5 vsum loads, an output store each).
        const uint64_t vertical = uint64_t(W) * 3, horizontal = uint64_t(W / 2) * 3;
        w[0].set({{loop::decimate_vertical, rows * vertical},
                  {loop::decimate_horizontal, rows * horizontal}},
                 rows); // a call a row
        w[0].view_loads = rows * (5 * vertical + 5 * horizontal);
        w[0].view_stores = rows * (vertical + horizontal);
        // S2: the histogram's linear search, redone here.
        const std::vector<uint8_t> roi = lnt::extract_roi(r.decimated, p);
        std::vector<uint32_t> seen;
        uint64_t probes = 0, found = 0;
        for (int i = 0; i < n; ++i) {
            uint32_t key = 0;
            for (int c = 0; c < 3; ++c)
                key = (key << (8 - p.shift)) | uint32_t(roi[std::size_t(i) * 3 + c] >> p.shift);
            const auto at = std::find(seen.begin(), seen.end(), key);
            if (at == seen.end()) {
                probes += seen.size();
                seen.push_back(key);
            } else {
                probes += uint64_t(at - seen.begin()) + 1;
                ++found;
            }
        }
        const uint64_t depth = seen.size();
        ASSERT_EQ(depth, r.hist.depth) << "frame " << f;
        w[1].set({{loop::roi_sum, pixels},
                  {loop::hist_pixel, pixels},
                  {loop::hist_probe, probes},
                  {loop::hist_found, found},
                  {loop::hist_new, pixels - found}},
                 1);
        w[1].view_loads = 3 * pixels + 3 * pixels + probes + found; // ROI twice, keys, counts
        w[1].view_stores = found + 2 * (pixels - found);            // count + 1; key and count 1
        // S3
        w[2].set({{loop::roi_var, 3 * pixels}, {loop::shift_stats, 1}}, 1);
        w[2].view_loads = 3 * pixels;
        // S4
        w[3].set({{loop::init_centroid, k}}, 1);
        // S5: per iteration, the assignment (a key load per entry), the accumulation (key and
        // count), the update per cluster.
        const uint64_t iterations = uint64_t(r.kmeans.iterations);
        w[4].set({{loop::assign_entry, iterations * depth},
                  {loop::assign_centroid, iterations * depth * k},
                  {loop::accumulate_entry, iterations * depth},
                  {loop::update_cluster, iterations * k}},
                 iterations); // each loop reported once an iteration
        w[4].view_loads = iterations * 3 * depth;
        // S6: key and count per entry.
        w[5].set({{loop::cms_entry, depth}}, 1);
        w[5].view_loads = 2 * depth;
        // S7
        w[6].set({{loop::invert_model, r.training.size()}}, 1);
        // S8
        replay_lut_update(lut, r.training, p, w[7]);
        for (std::size_t s = 0; s < lut.size(); ++s) {
            ASSERT_EQ(lut[s].used, r.lut[s].used) << "frame " << f << " slot " << s;
            ASSERT_EQ(lut[s].w, r.lut[s].w) << "frame " << f << " slot " << s;
            ASSERT_EQ(lut[s].mu, r.lut[s].mu) << "frame " << f << " slot " << s;
            ASSERT_EQ(lut[s].cms, r.lut[s].cms) << "frame " << f << " slot " << s;
        }
        // S9: per decimated row, the ground test of each pixel and the row sum stored; the
        // horizon search loads each sum once.
        w[8].trips = {{loop::ground_pixel, rows * dw}, {loop::horizon_row, rows - 1}};
        w[8].reports = {{loop::ground_pixel, rows}, {loop::horizon_row, 1}};
        w[8].view_loads = rows * dw * 3 + rows;
        w[8].view_stores = rows;
        // S10: the rows from 2h down, a mask byte a pixel; the model tests as golden counted
        // them (a table over the colours, not score_row).
        const uint64_t scored = uint64_t(H - std::min(2 * r.horizon, H)) * W;
        ASSERT_EQ(scored, r.work.pixels_scored);
        w[9].trips = {{loop::score_pixel, scored}, {loop::score_model, r.work.model_tests}};
        const uint64_t scored_rows = scored / uint64_t(W); // a call a row, each reporting both
        w[9].reports = {{loop::score_pixel, scored_rows}, {loop::score_model, scored_rows}};
        w[9].view_loads = 3 * scored;
        w[9].view_stores = scored;

        for (int s = 1; s <= 10; ++s) {
            const uint64_t before = clock_milli / 1000;
            clock_milli += expected_milli(w[std::size_t(s - 1)], s, cfg);
            EXPECT_EQ(got[f][std::size_t(s - 1)], clock_milli / 1000 - before)
                << "frame " << f << " S" << s;
            for (const auto& [l, trips] : w[std::size_t(s - 1)].trips) all_trips[l] += trips;
        }
    }
    // The frames make every kernel loop run, so every table row was checked.
    for (std::size_t i = 0; i < lnt::loop_count; ++i)
        EXPECT_GT(all_trips[loop(i)], 0u) << lnt::loop_infos[i].name << " never ran";
}

INSTANTIATE_TEST_SUITE_P(configs, stages, ::testing::ValuesIn(configs),
                         [](const auto& c) { return std::string(c.param.name); });

} // namespace
