#include "models/cpe/roi_cpe.hpp"

#include "lnt/lut_words.hpp"
#include "models/dsp48e1/four12.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>

namespace lnt::models::cpe {

namespace {
namespace dsp = dsp48e1;

constexpr uint8_t add_first = dsp::opmode::x_ab | dsp::opmode::z_0;      // P = A:B
constexpr uint8_t add_accumulate = dsp::opmode::x_ab | dsp::opmode::z_p; // P = P + A:B
constexpr uint8_t mult_first = dsp::opmode::m | dsp::opmode::z_0;        // P = A*B
constexpr uint8_t mult_accumulate = dsp::opmode::m | dsp::opmode::z_p;   // P = P + A*B

// The six unique CMS entries' channels, in sym3 order [00, 01, 02, 11, 12, 22].
constexpr unsigned elem_a[6] = {0, 0, 0, 1, 1, 2};
constexpr unsigned elem_b[6] = {0, 1, 2, 1, 2, 2};

dsp::attributes adder() {
    dsp::attributes a;
    a.use_mult = dsp::mult_usage::none;
    return a;
}
dsp::attributes multiplier() {
    return dsp::attributes{}; // MULTIPLY, ONE48
}

// P = C - A:B per 12-bit lane; returns the three channel differences.
std::array<int32_t, 3> lane_differences(dsp::timed_slice& s, uint64_t c, uint64_t ab, uint64_t at,
                                        uint64_t& ready) {
    const dsp::outputs o = s.issue(dsp::lanes_minus(c, ab), at, ready);
    return {dsp::lane_of(o, 0), dsp::lane_of(o, 1), dsp::lane_of(o, 2)};
}
dsp::inputs multiply(int64_t a, int64_t b, uint8_t opmode) {
    dsp::inputs op;
    op.a = uint32_t(dsp::bits(a, 30));
    op.b = uint32_t(dsp::bits(b, 18));
    op.opmode = opmode;
    op.alumode = dsp::alumode::add;
    return op;
}

uint16_t load16(const unsigned char* p) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
}
unsigned ceil_log2(unsigned v) {
    unsigned b = 0;
    while ((1u << b) < v) ++b;
    return b;
}
constexpr uint64_t slot_bytes = uint64_t(lut_slot_words) * 4;
} // namespace

roi_cpe::roi_cpe(const sc_core::sc_module_name& name, const config::scope& params,
                 const lnt_params& p, memory& m)
    : processing_element(name, params), p_(p) {
    const uint64_t entries = uint64_t(p.roi_pixels());
    if (3 * (8 - p.shift) > 16)
        throw config::error("lnt.shift = " + std::to_string(p.shift) + ": " +
                            std::string(this->name()) +
                            " stores histogram keys in 16 bits, which needs a shift of at least 3");
    if (entries * 3 > m.size())
        throw config::error("lnt.roi_rows_log2, lnt.roi_cols_log2: the ROI's " +
                            std::to_string(entries * 3) + " bytes do not fit " +
                            std::string(m.name()) + " (" + std::to_string(m.size()) + " bytes)");
    keys_ = std::make_unique<unit_bram>("hist_keys", params.sub("hist_keys"), entries * 2,
                                        "histogram keys, 16 bits an entry, roi_pixels entries");
    counts_ = std::make_unique<unit_bram>("hist_counts", params.sub("hist_counts"), entries * 2,
                                          "histogram counts, 16 bits an entry");
    lut_ = std::make_unique<unit_bram>("lut", params.sub("lut"), uint64_t(p.n) * slot_bytes,
                                       "the LUT, lnt::serialize_lut's words, N slots");
    stats_ = std::make_unique<unit_bram>("stats", params.sub("stats"), stats_words * 4,
                                         "statistics: valid, mu', sigma'^2, mu, sigma^2");
    const std::pair<unit_bram*, uint64_t> needs[] = {{keys_.get(), entries * 2},
                                                     {counts_.get(), entries * 2},
                                                     {lut_.get(), uint64_t(p.n) * slot_bytes},
                                                     {stats_.get(), stats_words * 4}};
    for (const auto& [mem, bytes] : needs)
        if (mem->size() < bytes)
            throw config::error(params.sub(mem->basename()).key("size_bytes") + " = " +
                                std::to_string(mem->size()) + ": " + std::string(mem->name()) +
                                " needs " + std::to_string(bytes) + " bytes");
    const std::string bram_latency = "estimate: the RAMB36 output register, as dual_port_bram "
                                     "port A";
    m_port_ = &add_port("m", m, 4, 1, "estimate: the RAMB36's 32-bit port; " + bram_latency);
    keys_port_ = &add_port("keys", *keys_, 4, 1, "estimate: two keys an access; " + bram_latency);
    counts_port_ =
        &add_port("counts", *counts_, 4, 1, "estimate: two counts an access; " + bram_latency);
    lut_port_ = &add_port("lut", *lut_, 4, 1, "estimate: one LUT word an access; " + bram_latency);
    stats_port_ =
        &add_port("stats", *stats_, 4, 1, "estimate: one statistics word; " + bram_latency);
    for (const bram_port* port : {keys_port_, counts_port_})
        if (port->width_bytes() < 2)
            throw config::error(params.sub("port").sub(port->name()).key("width_bytes") +
                                " = 1: a histogram port carries whole 16-bit entries (2 or more)");

    const config::scope hist = params.sub("hist");
    compare_rate_ = unsigned(hist.get_int(
        "compare_rate", 2, 1, 4,
        "histogram keys compared a cycle in the sequential search, 1, 2 or 4, at most "
        "port.keys.width_bytes / 2 (estimate: our design, one keys-port word a cycle)"));
    if (compare_rate_ == 3 || compare_rate_ > keys_port_->width_bytes() / 2)
        throw config::error(hist.key("compare_rate") + " = " + std::to_string(compare_rate_) +
                            ": must be 1, 2 or 4 and at most the keys port's " +
                            std::to_string(keys_port_->width_bytes() / 2) + " keys an access");
    divide_cycles_ = unsigned(params.sub("divider").get_int(
        "cycles", 8, 1, 64,
        "cycles of one division (K-means and LUT updates; estimate: a radix-2 divider, one "
        "bit of the 8-bit quotient a cycle)"));
    const auto wide = unsigned(params.sub("wide").get_int(
        "slices", 4, 1, 32,
        "DSP48E1 slices of the wide multiplier for S7 and S8, each one 24x17-bit partial "
        "product a cycle (estimate: our design)"));
    min_tree_cycles_ = ceil_log2(unsigned(p.k));
    require_preg("CPE1's mean, variance, K-means and CMS accumulators");

    for (auto& s : mean_) s = add_slice(adder());
    var_sub_ = add_slice(dsp::four12_subtract_attributes());
    for (auto& s : var_macc_) s = add_slice(multiplier());
    for (int i = 0; i < 3 * p.k; ++i) kmeans_macc_.push_back(add_slice(multiplier()));
    cms_sub_ = add_slice(dsp::four12_subtract_attributes());
    for (auto& s : cms_prod_) s = add_slice(multiplier());
    for (int i = 0; i < 6 * p.k; ++i) cms_macc_.push_back(add_slice(multiplier()));
    for (unsigned i = 0; i < wide; ++i) wide_.push_back(add_slice(multiplier()));
}

uint64_t roi_cpe::fetch_pixel(uint64_t i, uint64_t at, uint8_t (&px)[3]) {
    // The word register keeps the last word read: only words not yet in it are read.
    const uint64_t width = m_port_->width_bytes();
    const uint64_t first = (3 * i) / width, last = (3 * i + 2) / width;
    const uint64_t from = fetched_words_ > first ? fetched_words_ : first;
    if (last + 1 > from) {
        pixel_ready_ = m_port_->burst(at, last + 1 - from) + m_port_->latency();
        fetched_words_ = last + 1;
    }
    std::memcpy(px, m_port_->bytes(3 * i, 3), 3);
    return pixel_ready_;
}

uint64_t roi_cpe::mean_and_histogram(uint64_t start, rgb3& mu, uint32_t& depth, uint64_t& probes) {
    begin_job(start);
    const auto n = uint64_t(p_.roi_pixels());
    const unsigned r = compare_rate_, lk = keys_port_->latency();
    const unsigned char* keys = keys_port_->bytes(0, keys_->size());
    fetched_words_ = 0;
    depth = 0;
    probes = 0;
    uint64_t sum[3] = {0, 0, 0};
    uint64_t request = start, search_free = start, end = start;
    for (uint64_t i = 0; i < n; ++i) {
        uint8_t px[3];
        const uint64_t avail = fetch_pixel(i, request, px);
        for (unsigned c = 0; c < 3; ++c) {
            dsp::inputs op;
            op.b = px[c]; // A:B = the byte
            op.opmode = i == 0 ? add_first : add_accumulate;
            op.alumode = dsp::alumode::add;
            uint64_t ready = 0;
            sum[c] = slice(mean_[c]).issue(op, avail, ready).p;
            end = std::max(end, ready);
        }
        const uint32_t key = pack_key(uint32_t(px[0]) >> p_.shift, uint32_t(px[1]) >> p_.shift,
                                      uint32_t(px[2]) >> p_.shift, p_.shift);
        const uint64_t s = std::max(avail, search_free);
        request = s; // the pixel register is free: the next pixel's fetch starts
        // The sequential search, `r` keys a cycle, over the keys as the memory holds them.
        uint32_t e = 0;
        while (e < depth && load16(keys + 2 * e) != key) ++e;
        const bool found = e < depth;
        probes += found ? e + 1 : depth;
        const uint64_t all_groups = (depth + r - 1) / r;
        const uint64_t groups = found ? e / r + 1 : all_groups;
        // The FSM issues a group a cycle until the last group's compare decides; reads issued
        // in the meantime are wasted accesses.
        const uint64_t decided = groups == 0 ? s : s + groups - 1 + lk;
        if (groups) keys_port_->burst(s, groups + std::min<uint64_t>(lk - 1, all_groups - groups));
        if (found) {
            uint16_t count = 0;
            const uint64_t got = counts_port_->read(2 * e, &count, 2, decided);
            ++count;
            end = std::max(end, counts_port_->write(2 * uint64_t(e), count, got) + 1);
        } else {
            const auto k16 = uint16_t(key);
            const uint16_t one = 1;
            end = std::max(end, keys_port_->write(2 * uint64_t(depth), k16, decided) + 1);
            end = std::max(end, counts_port_->write(2 * uint64_t(depth), one, decided) + 1);
            ++depth;
        }
        search_free = decided + 1;
    }
    const int log2_n = p_.roi_rows_log2 + p_.roi_cols_log2;
    for (unsigned c = 0; c < 3; ++c) mu[c] = int32_t(sum[c] >> log2_n); // the shift mux
    depth_ = depth;
    end_job("S2 mean and histogram", end);
    return end;
}

uint64_t roi_cpe::variance(uint64_t start, const rgb3& mu, rgb3& var) {
    begin_job(start);
    const auto n = uint64_t(p_.roi_pixels());
    const uint64_t mu_lanes = dsp::four12_lanes(mu[0], mu[1], mu[2]);
    fetched_words_ = 0;
    uint64_t sum[3] = {0, 0, 0};
    uint64_t issue = start, end = start;
    for (uint64_t i = 0; i < n; ++i) {
        uint8_t px[3];
        // One pixel a cycle: its fetch asked for on the cycle it is due.
        issue = std::max(fetch_pixel(i, start + i, px), i ? issue + 1 : start);
        uint64_t diff_ready = 0;
        const auto d = lane_differences(slice(var_sub_), dsp::four12_lanes(px[0], px[1], px[2]),
                                        mu_lanes, issue, diff_ready);
        for (unsigned c = 0; c < 3; ++c) {
            uint64_t ready = 0;
            sum[c] = slice(var_macc_[c])
                         .issue(multiply(d[c], d[c], i == 0 ? mult_first : mult_accumulate),
                                diff_ready, ready)
                         .p;
            end = std::max(end, ready);
        }
    }
    const int log2_n = p_.roi_rows_log2 + p_.roi_cols_log2;
    for (unsigned c = 0; c < 3; ++c) var[c] = int32_t(sum[c] >> log2_n);
    rgb3 mu_s, var_s;
    free_ctx ctx;
    shift_stats(ctx, mu, var, p_.shift, mu_s, var_s); // the shifters: wiring
    uint32_t words[stats_words] = {1};
    for (unsigned c = 0; c < 3; ++c) {
        words[1 + c] = uint32_t(mu_s[c]);
        words[4 + c] = uint32_t(var_s[c]);
        words[7 + c] = uint32_t(mu[c]);
        words[10 + c] = uint32_t(var[c]);
    }
    end = stats_port_->write(0, words, sizeof words, end) + 1;
    end_job("S3 variance", end);
    return end;
}

uint64_t roi_cpe::initial_centroids(uint64_t start, std::vector<rgb3>& c0) {
    begin_job(start);
    uint32_t w[3];
    const uint64_t ready = stats_port_->read(4, w, sizeof w, start);
    const rgb3 mu_s{int32_t(w[0]), int32_t(w[1]), int32_t(w[2])};
    free_ctx ctx;
    // K L1 distance units in parallel (a cycle), then the comparator tree.
    c0 = lnt::initial_centroids(ctx, p_.k, p_.levels(), mu_s);
    const uint64_t end = ready + 1 + min_tree_cycles_;
    end_job("S4 initial centroids", end);
    return end;
}

uint64_t roi_cpe::entry(uint64_t at, uint32_t e, uint32_t& key, uint32_t& count) {
    const unsigned per_key_word = keys_port_->width_bytes() / 2;
    const unsigned per_count_word = counts_port_->width_bytes() / 2;
    if (e % per_key_word == 0) entry_key_ready_ = keys_port_->access(at) + keys_port_->latency();
    if (e % per_count_word == 0)
        entry_count_ready_ = counts_port_->access(at) + counts_port_->latency();
    key = load16(keys_port_->bytes(2 * uint64_t(e), 2));
    count = load16(counts_port_->bytes(2 * uint64_t(e), 2));
    return std::max(entry_key_ready_, entry_count_ready_);
}

uint64_t roi_cpe::divide(uint64_t at, int64_t num, int64_t den, int64_t& q) const {
    q = den ? num / den : -1; // a divider's quotient for a zero divisor is all ones
    return at + divide_cycles_;
}

uint64_t roi_cpe::kmeans(uint64_t start, const std::vector<rgb3>& c0, kmeans_result& km) {
    begin_job(start);
    const int k = int(c0.size());
    if (k != p_.k)
        throw std::invalid_argument(std::string(name()) + ": kmeans with " + std::to_string(k) +
                                    " centroids, built for K = " + std::to_string(p_.k));
    const uint32_t depth = depth_;
    km = kmeans_result{};
    km.assign.assign(depth, 0);
    km.weights.assign(std::size_t(k), 0);
    std::vector<rgb3> centroids = c0;
    std::vector<uint64_t> sums(std::size_t(k) * 3);
    std::vector<bool> started(static_cast<std::size_t>(k));
    uint64_t t = start;
    for (int it = 0; it < p_.kmeans_max_iters; ++it) {
        ++km.iterations;
        std::fill(km.weights.begin(), km.weights.end(), 0);
        std::fill(sums.begin(), sums.end(), 0);
        std::fill(started.begin(), started.end(), false);
        // One pass, an entry a cycle: assignment (K L1 units, the comparator tree), then the
        // count-weighted channels into the cluster's three MACC slices.
        uint64_t a = 0, pass_end = t;
        for (uint32_t e = 0; e < depth; ++e) {
            uint32_t key = 0, count = 0;
            a = std::max(entry(t + e, e, key, count), e ? a + 1 : t);
            const rgb3 tc = unpack_key(key, p_.shift);
            int best = 0;
            int32_t best_d = INT32_MAX;
            for (int c = 0; c < k; ++c) {
                const int32_t d = std::abs(tc[0] - centroids[c][0]) +
                                  std::abs(tc[1] - centroids[c][1]) +
                                  std::abs(tc[2] - centroids[c][2]);
                if (d < best_d) best_d = d, best = c;
            }
            km.assign[e] = uint8_t(best);
            const uint64_t assigned = a + 1 + min_tree_cycles_;
            const std::size_t cl = std::size_t(best);
            for (unsigned ch = 0; ch < 3; ++ch) {
                uint64_t ready = 0;
                sums[cl * 3 + ch] =
                    slice(kmeans_macc_[cl * 3 + ch])
                        .issue(multiply(count, tc[ch], started[cl] ? mult_accumulate : mult_first),
                               assigned, ready)
                        .p;
                pass_end = std::max(pass_end, ready);
            }
            started[cl] = true;
            km.weights[cl] += count; // the weight adder, in the fabric
        }
        // The update: one divider, the clusters' channels in turn.
        bool changed = false;
        t = pass_end;
        for (int c = 0; c < k; ++c) {
            const int64_t w = km.weights[std::size_t(c)];
            if (w == 0) continue;
            for (unsigned ch = 0; ch < 3; ++ch) {
                int64_t q = 0;
                t = divide(t, int64_t(sums[std::size_t(c) * 3 + ch]) + (w >> 1), w, q);
                changed = changed || int32_t(q) != centroids[c][ch];
                centroids[c][ch] = int32_t(q);
            }
        }
        km.history.push_back(centroids);
        if (!changed) break;
    }
    km.centroids = std::move(centroids);
    end_job("S5 K-means", t);
    return t;
}

uint64_t roi_cpe::covariance_sums(uint64_t start, const kmeans_result& km,
                                  std::vector<training_model>& training) {
    begin_job(start);
    const std::size_t k = km.centroids.size();
    if (k != std::size_t(p_.k) || km.assign.size() != depth_ || km.weights.size() != k)
        throw std::invalid_argument(std::string(name()) +
                                    ": covariance_sums on a K-means result of another histogram");
    std::vector<bool> started(k * 6);
    std::vector<int64_t> acc(k * 6);
    uint64_t a = 0, end = start;
    for (uint32_t e = 0; e < depth_; ++e) {
        uint32_t key = 0, count = 0;
        a = std::max(entry(start + e, e, key, count), e ? a + 1 : start);
        const rgb3 tc = unpack_key(key, p_.shift);
        const std::size_t c = km.assign[e];
        const rgb3& mu = km.centroids[c];
        uint64_t diff_ready = 0;
        const auto d = lane_differences(slice(cms_sub_), dsp::four12_lanes(tc[0], tc[1], tc[2]),
                                        dsp::four12_lanes(mu[0], mu[1], mu[2]), a, diff_ready);
        for (unsigned el = 0; el < 6; ++el) {
            uint64_t prod_ready = 0, ready = 0;
            const int64_t prod = slice(cms_prod_[el])
                                     .issue(multiply(d[elem_a[el]], d[elem_b[el]], mult_first),
                                            diff_ready, prod_ready)
                                     .p_signed();
            const std::size_t s = c * 6 + el;
            acc[s] = slice(cms_macc_[s])
                         .issue(multiply(count, prod, started[s] ? mult_accumulate : mult_first),
                                prod_ready, ready)
                         .p_signed();
            started[s] = true;
            end = std::max(end, ready);
        }
    }
    // The regularisation: W_k into the diagonal MACCs (P = P + W * 1).
    training.clear();
    for (std::size_t c = 0; c < k; ++c) {
        const int64_t w = km.weights[c];
        if (w == 0) continue;
        for (unsigned el : {0u, 3u, 5u}) {
            const std::size_t s = c * 6 + el;
            uint64_t ready = 0;
            acc[s] = slice(cms_macc_[s])
                         .issue(multiply(w, 1, started[s] ? mult_accumulate : mult_first),
                                slice(cms_macc_[s]).free_cycle(), ready)
                         .p_signed();
            end = std::max(end, ready);
        }
        training_model t;
        t.mu = km.centroids[c];
        for (unsigned el = 0; el < 6; ++el) t.cms.e[el] = acc[c * 6 + el];
        t.w = w;
        training.push_back(t);
    }
    end_job("S6 CMS", end);
    return end;
}

i128 roi_cpe::wide_multiply(wide_level& lv, i128 a, unsigned a_limbs, i128 b, unsigned b_limbs,
                            bool* fits) {
    const bool negative = (a < 0) != (b < 0);
    const u128 ua = a < 0 ? u128(0) - u128(a) : u128(a);
    const u128 ub = b < 0 ? u128(0) - u128(b) : u128(b);
    // The adder tree's sum of the partials, 256 bits wide: low and high halves.
    u128 lo = 0, hi = 0;
    for (unsigned i = 0; i < a_limbs; ++i)
        for (unsigned j = 0; j < b_limbs; ++j) {
            const unsigned sa = 24 * i, sb = 17 * j, at = sa + sb;
            dsp::inputs op;
            op.a = sa < 128 ? uint32_t(ua >> sa) & 0xffffff : 0;
            op.b = sb < 128 ? uint32_t(ub >> sb) & 0x1ffff : 0;
            op.opmode = mult_first;
            op.alumode = dsp::alumode::add;
            uint64_t ready = 0;
            const u128 pp = slice(wide_[lv.next++ % wide_.size()]).issue(op, lv.at, ready).p;
            lv.ready = std::max(lv.ready, ready + 1); // the partials' adder tree
            if (at >= 128) {
                hi += pp << (at - 128);
                continue;
            }
            const u128 low_part = pp << at;
            if (at > 0) hi += pp >> (128 - at);
            lo += low_part;
            if (lo < low_part) ++hi;
        }
    constexpr u128 top = u128(1) << 127;
    if (fits) *fits = hi == 0 && (negative ? lo <= top : lo < top);
    return i128(negative ? u128(0) - lo : lo);
}

uint64_t roi_cpe::adjugate_and_determinant(uint64_t at, const sym3& m, sym3& adj, i128& det) {
    const auto mul = [&](wide_level& lv, int64_t x, int64_t y) {
        return wide_multiply(lv, x, 3, y, 4);
    };
    wide_level l1{at, at};
    const int64_t c00 = m.e[0], c01 = m.e[1], c02 = m.e[2], c11 = m.e[3], c12 = m.e[4],
                  c22 = m.e[5];
    adj.e[0] = int64_t(mul(l1, c11, c22) - mul(l1, c12, c12));
    adj.e[1] = int64_t(mul(l1, c02, c12) - mul(l1, c01, c22));
    adj.e[2] = int64_t(mul(l1, c01, c12) - mul(l1, c02, c11));
    adj.e[3] = int64_t(mul(l1, c00, c22) - mul(l1, c02, c02));
    adj.e[4] = int64_t(mul(l1, c01, c02) - mul(l1, c00, c12));
    adj.e[5] = int64_t(mul(l1, c00, c11) - mul(l1, c01, c01));
    wide_level l2{l1.ready, l1.ready};
    det = mul(l2, m.e[0], adj.e[0]) + mul(l2, m.e[1], adj.e[1]) + mul(l2, m.e[2], adj.e[2]);
    return l2.ready;
}

uint64_t roi_cpe::invert(uint64_t start, std::vector<training_model>& training) {
    begin_job(start);
    uint64_t t = start;
    for (training_model& m : training) t = adjugate_and_determinant(t, m.cms, m.acms, m.dcms);
    end_job("S7 ACMS and DCMS", t);
    return t;
}

bool roi_cpe::match_test(uint64_t at, const learned_model& l, const training_model& t,
                         uint64_t& ready) {
    // Levels of eq. 13 as models_match writes it; operands' limbs by their widths: 64-bit
    // values 3 x 24 / 4 x 17 bits, 128-bit 6 x 24 / 8 x 17, mean differences 2 x 17.
    wide_level l1{at, at};
    int64_t s[6];
    for (int i = 0; i < 6; ++i)
        s[i] = int64_t(wide_multiply(l1, l.cms.e[i], 3, t.w, 4) +
                       wide_multiply(l1, t.cms.e[i], 3, l.w, 4));
    wide_level l2{l1.ready, l1.ready};
    const auto m64 = [&](wide_level& lv, int64_t x, int64_t y) {
        return wide_multiply(lv, x, 3, y, 4);
    };
    const i128 a00 = m64(l2, s[3], s[5]) - m64(l2, s[4], s[4]);
    const i128 a01 = m64(l2, s[2], s[4]) - m64(l2, s[1], s[5]);
    const i128 a02 = m64(l2, s[1], s[4]) - m64(l2, s[2], s[3]);
    const i128 a11 = m64(l2, s[0], s[5]) - m64(l2, s[2], s[2]);
    const i128 a12 = m64(l2, s[1], s[2]) - m64(l2, s[0], s[4]);
    const i128 a22 = m64(l2, s[0], s[3]) - m64(l2, s[1], s[1]);
    const i128 d0 = i128(l.mu[0]) - t.mu[0], d1 = i128(l.mu[1]) - t.mu[1],
               d2 = i128(l.mu[2]) - t.mu[2];
    wide_level l3{l2.ready, l2.ready};
    const i128 det = wide_multiply(l3, a00, 6, s[0], 4) + wide_multiply(l3, a01, 6, s[1], 4) +
                     wide_multiply(l3, a02, 6, s[2], 4);
    const auto md = [&](wide_level& lv, i128 x, i128 d) { return wide_multiply(lv, x, 6, d, 2); };
    const i128 r0 = md(l3, a00, d0) + md(l3, a01, d1) + md(l3, a02, d2);
    const i128 r1 = md(l3, a01, d0) + md(l3, a11, d1) + md(l3, a12, d2);
    const i128 r2 = md(l3, a02, d0) + md(l3, a12, d1) + md(l3, a22, d2);
    wide_level l4{l3.ready, l3.ready};
    const i128 q = md(l4, r0, d0) + md(l4, r1, d1) + md(l4, r2, d2);
    const i128 ww = wide_multiply(l4, l.w, 3, t.w, 4);
    bool fits = false; // th * det in 127 bits (else the comparison holds when det > 0)
    const i128 scaled = wide_multiply(l4, det, 6, p_.th_match, 4, &fits);
    wide_level l5{l4.ready, l4.ready};
    const i128 lhs = wide_multiply(l5, ww, 6, q, 8);
    ready = l5.ready + 1; // the comparator
    return fits ? lhs <= scaled : det > 0;
}

uint64_t roi_cpe::update_lut(uint64_t start, const std::vector<training_model>& training,
                             lut_actions& actions) {
    begin_job(start);
    const auto slots = std::size_t(p_.n);
    actions = lut_actions{};
    std::vector<bool> used(slots);
    std::vector<std::size_t> aside;
    uint64_t t = start;
    const auto write_slot = [&](std::size_t s, const learned_model& m, unsigned from_word) {
        const std::vector<uint32_t> w = serialize_lut({m});
        t = lut_port_->write(s * slot_bytes + 4 * from_word, &w[from_word],
                             4 * (lut_slot_words - from_word), t) +
            1;
    };
    for (std::size_t ti = 0; ti < training.size(); ++ti) {
        const training_model& tm = training[ti];
        std::size_t slot = slots;
        learned_model l;
        for (std::size_t s = 0; s < slots && slot == slots; ++s) {
            uint32_t u = 0;
            t = lut_port_->read(s * slot_bytes, &u, 4, t);
            used[s] = u != 0;
            if (!used[s]) continue;
            // mu and w (words 1-5), then cms (words 22-33), back to back.
            uint32_t head[5], cms[12];
            const uint64_t head_ready = lut_port_->read(s * slot_bytes + 4, head, sizeof head, t);
            const uint64_t cms_ready = lut_port_->read(s * slot_bytes + 88, cms, sizeof cms,
                                                       t + lut_port_->words(0, sizeof head));
            l = learned_model{};
            l.used = true;
            for (int c = 0; c < 3; ++c) l.mu[c] = int32_t(head[c]);
            l.w = int64_t(uint64_t(head[3]) | uint64_t(head[4]) << 32);
            for (int i = 0; i < 6; ++i)
                l.cms.e[i] = int64_t(uint64_t(cms[2 * i]) | uint64_t(cms[2 * i + 1]) << 32);
            if (match_test(std::max(head_ready, cms_ready), l, tm, t)) slot = s;
        }
        if (slot < slots) {
            // The update: six products, three divisions, the CMS adders, halvings, S7 again.
            const int64_t wsum = l.w + tm.w;
            wide_level lv{t, t};
            int64_t num[3];
            for (int c = 0; c < 3; ++c)
                num[c] = int64_t(wide_multiply(lv, l.mu[c], 2, l.w, 4) +
                                 wide_multiply(lv, tm.mu[c], 2, tm.w, 4)) +
                         (wsum >> 1);
            t = lv.ready;
            for (int c = 0; c < 3; ++c) {
                int64_t q = 0;
                t = divide(t, num[c], wsum, q);
                l.mu[c] = int32_t(q);
            }
            for (int i = 0; i < 6; ++i) l.cms.e[i] += tm.cms.e[i];
            l.w = wsum;
            while (l.w > p_.w_cap) { // a shifter a cycle
                l.w >>= 1;
                for (auto& v : l.cms.e) v >>= 1;
                ++actions.halvings;
                ++t;
            }
            t = adjugate_and_determinant(t, l.cms, l.acms, l.dcms);
            write_slot(slot, l, 1);
            ++actions.updates;
            continue;
        }
        // No match: every slot's used word was read; the priority encoder finds an empty one.
        const auto empty = std::size_t(std::find(used.begin(), used.end(), false) - used.begin());
        ++t;
        if (empty < slots) {
            write_slot(empty, learned_model{true, tm.mu, tm.cms, tm.w, tm.acms, tm.dcms}, 0);
            used[empty] = true;
            ++actions.additions;
        } else {
            aside.push_back(ti);
        }
    }
    while (!aside.empty()) {
        // The heaviest set-aside model (registers, a comparator a cycle) while the slots'
        // weights stream in (two words each) into the lightest-slot comparator.
        std::size_t heaviest = 0;
        for (std::size_t i = 1; i < aside.size(); ++i)
            if (training[aside[i]].w > training[aside[heaviest]].w) heaviest = i;
        std::size_t lightest = 0;
        int64_t lightest_w = 0;
        uint64_t ready = t;
        for (std::size_t s = 0; s < slots; ++s) {
            uint32_t w[2];
            ready = lut_port_->read(s * slot_bytes + 16, w, sizeof w,
                                    t + s * lut_port_->words(0, sizeof w));
            const auto ws = int64_t(uint64_t(w[0]) | uint64_t(w[1]) << 32);
            if (s == 0 || ws < lightest_w) lightest = s, lightest_w = ws;
        }
        t = std::max(ready + 1, t + aside.size());
        const training_model& tm = training[aside[heaviest]];
        if (lightest_w < tm.w) {
            write_slot(lightest, learned_model{true, tm.mu, tm.cms, tm.w, tm.acms, tm.dcms}, 0);
            ++actions.replacements;
            aside.erase(aside.begin() + std::ptrdiff_t(heaviest));
        } else {
            actions.discards += int(aside.size());
            aside.clear();
        }
    }
    end_job("S8 LUT", t);
    return t;
}

} // namespace lnt::models::cpe
