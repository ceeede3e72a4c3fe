#include "variants/v2/pu1_clusters.hpp"

#include "models/coproc/ac.hpp"
#include "models/coproc/cms.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lnt::variants::v2 {

namespace {
using models::coproc::ac;
using models::coproc::cms;
using models::coproc::command_word;

// Estimates (mb-gcc -O2 as it would compile the loops below, not measured). K is a constant
// of a firmware build, so the loops over the clusters are unrolled, as in V1 (loop_costs.cpp);
// the loops over a group's eight entries are unrolled too (immediate offsets and shifts).
// FSL puts and gets are charged by themselves; loads through a view's load() by the view.

// A call's head: imm + ori (the command word), ori (the config word from K and the bits,
// kept in registers).
constexpr op_mix call_setup{3, 0, 0, 0, 0, 0, 0, 0};
// A centroid word: lwi x3 (c_R, c_G, c_B, LMB), bslli x2 (<< 16, << 8), or x2; then put.
constexpr op_mix centroid_word{2, 3, 0, 0, 2, 0, 0, 0};
// S5, per iteration and cluster: swi x4 (W_k and the three sums cleared).
constexpr op_mix clear_cluster{0, 0, 4, 0, 0, 0, 0, 0};
// S5, a key word: lwi (two 16-bit keys as one word, offset 0, 4, 8, 12 from the group's
// pointer); then put.
constexpr op_mix key_word{0, 1, 0, 0, 0, 0, 0, 0};
// S5, a group of eight: addik (key pointer += 16), addik (entry index += 8), cmp against
// depth, bltid back.
constexpr op_mix ac_group{3, 0, 0, 0, 0, 0, 1, 0};
// S5, a cluster word (after its get): swi into the assignment words S6 sends (LMB).
constexpr op_mix cluster_word{0, 0, 1, 0, 0, 0, 0, 0};
// S5, one entry of a cluster word (the key and the count: lhui x2 through the views):
// bsrli + andi (the cluster: word >> 4i & 15), bslli + addk (the cluster's record address:
// four words a cluster), bsrli x2 + andi x2 (R, G, B of the key), lwi x4 (W_k, three sums),
// mul x3 (n * t_ch), addk x4, swi x4.
constexpr op_mix accumulate_entry{8, 4, 4, 3, 4, 0, 0, 0};
// S5, an iteration's end: addik (iteration count), cmp against max_iters, the changed flag's
// bnei (falls through), bltid back.
constexpr op_mix iteration_end{2, 0, 0, 0, 0, 0, 1, 1};
// S6, a word of a group (cluster word, key pair or count pair): lwi from its array; then put.
constexpr op_mix entry_word{0, 1, 0, 0, 0, 0, 0, 0};
// S6, a group of eight: addik x3 (the assignment, key and count pointers), cmp against the
// key array's end, bltid back.
constexpr op_mix cms_group{4, 0, 0, 0, 0, 0, 1, 0};
// S6, a cluster's readout: lwi W_k; then put; after the six gets the beqi on W_k (falls
// through when it is a model), addik (cluster pointer), cmp, bltid.
constexpr op_mix readout_cluster{2, 1, 0, 0, 0, 0, 1, 1};
// S6, a result word of a model: swi (low word), bsrai 31 (the sign), swi (high word).
constexpr op_mix result_store{0, 0, 2, 0, 1, 0, 0, 0};
// S6, a model's other fields: lwi x3 + swi x3 (mu = c_k), swi x2 (W, 64 bits).
constexpr op_mix model_store{0, 3, 5, 0, 0, 0, 0, 0};

void check_shape(std::size_t k, int shift) {
    const uint32_t bits = key_bits(shift);
    if (k < ac::min_k || k > ac::max_k || bits < 1 || bits > 8)
        throw std::invalid_argument("v2 S5/S6: the AC and CMS co-processors take K = 2..16 and "
                                    "1..8 bits a channel; got K = " +
                                    std::to_string(k) + ", shift " + std::to_string(shift));
}

// Port cycles of `n` word reads the mixes count (a view's `at` does not count them).
void charge_port(pu_ctx& ctx, const local_view<uint32_t>& v, uint64_t n) {
    if (v.extra) ctx.pu().charge_cycles(v.extra * n);
}

void put_centroids(pu_ctx& ctx, unsigned port, const std::vector<rgb3>& c,
                   std::vector<uint32_t>& words) {
    words.clear();
    for (const rgb3& v : c)
        words.push_back(ac::centroid_word(uint32_t(v[0]), uint32_t(v[1]), uint32_t(v[2])));
    ctx.put_stream(port, words.data(), words.size(), centroid_word);
}
} // namespace

cluster_engine::cluster_engine(unsigned ac_port, unsigned cms_port)
    : ac_port_(ac_port), cms_port_(cms_port) {}

kmeans_result cluster_engine::kmeans(pu_ctx& ctx, half_view keys, half_view counts, uint32_t depth,
                                     int shift, std::vector<rgb3> centroids, int max_iters) {
    const std::size_t k = centroids.size();
    check_shape(k, shift);
    const uint32_t bits = key_bits(shift);
    const auto key_words = reinterpret<uint32_t>(keys);
    const uint32_t pairs = (depth + 1) / 2, groups = (depth + 7) / 8;
    kmeans_result r;
    r.assign.assign(depth, 0);
    r.weights.assign(k, 0);
    std::vector<int64_t> sums(k * 3);

    // Group g's cluster word: the assignment, and the software accumulation of its entries.
    const auto receive = [&](uint32_t g) {
        const models::fsl_word w = ctx.get(ac_port_);
        if (w.control != (g + 1 == groups))
            throw std::logic_error("v2 S5: AC result word " + std::to_string(g) + " of " +
                                   std::to_string(groups) + " with the end signal out of place");
        ctx.charge(cluster_word);
        const uint32_t first = 8 * g, n_entries = std::min<uint32_t>(8, depth - first);
        for (uint32_t i = 0; i < n_entries; ++i) {
            const uint32_t e = first + i;
            const unsigned c = (w.data >> (4 * i)) & 0xf;
            if (c >= k) throw std::logic_error("v2 S5: AC returned cluster " + std::to_string(c));
            r.assign[e] = uint8_t(c);
            const rgb3 t = unpack_key(keys.load(e), shift);
            const int64_t n = counts.load(e);
            r.weights[c] += n;
            for (int ch = 0; ch < 3; ++ch) sums[c * 3 + std::size_t(ch)] += n * t[ch];
        }
        ctx.charge(accumulate_entry, n_entries);
    };

    for (int it = 0; it < max_iters; ++it) {
        ++r.iterations;
        std::fill(r.weights.begin(), r.weights.end(), 0);
        std::fill(sums.begin(), sums.end(), 0);
        ctx.charge(clear_cluster, k);
        if (depth > 0) {
            ctx.charge(call_setup);
            ctx.put(ac_port_, command_word(ac::op_assign, depth), true);
            ctx.put(ac_port_, ac::config_word(unsigned(k), bits));
            put_centroids(ctx, ac_port_, centroids, words_);
            for (uint32_t g = 0; g < groups; ++g) {
                const uint32_t n = std::min<uint32_t>(4, pairs - 4 * g);
                words_.resize(n);
                for (uint32_t j = 0; j < n; ++j) words_[j] = *key_words.at(4 * g + j);
                ctx.put_stream(ac_port_, words_.data(), n, key_word);
                charge_port(ctx, key_words, n);
                ctx.charge(ac_group);
                if (g > 0) receive(g - 1);
            }
            receive(groups - 1);
        }
        // The update step, V1's code (and its loop-table cost).
        bool changed = false;
        for (std::size_t c = 0; c < k; ++c) {
            const int64_t w = r.weights[c];
            if (w == 0) continue;
            for (int ch = 0; ch < 3; ++ch) {
                const int32_t v = int32_t((sums[c * 3 + std::size_t(ch)] + (w >> 1)) / w);
                changed = changed || v != centroids[c][ch];
                centroids[c][ch] = v;
            }
        }
        ctx.loop(lnt::loop::update_cluster, k);
        ctx.charge(iteration_end);
        r.history.push_back(centroids);
        if (!changed) break;
    }
    ctx.flush();
    r.centroids = std::move(centroids);
    return r;
}

std::vector<training_model> cluster_engine::covariance_sums(pu_ctx& ctx, half_view keys,
                                                            half_view counts, uint32_t depth,
                                                            int shift, const kmeans_result& km) {
    const std::size_t k = km.centroids.size();
    check_shape(k, shift);
    std::vector<training_model> models;
    if (depth == 0) return models; // no entries: every W_k is 0, no model
    const auto key_words = reinterpret<uint32_t>(keys);
    const auto count_words = reinterpret<uint32_t>(counts);
    ctx.charge(call_setup);
    ctx.put(cms_port_, command_word(cms::op_cms, depth), true);
    ctx.put(cms_port_, cms::config_word(unsigned(k), key_bits(shift)));
    put_centroids(ctx, cms_port_, km.centroids, words_);
    // Per group: the cluster word S5 stored (its AC result word, rebuilt here from the
    // assignment it gave), then key and count words, a pair of entries each.
    for (uint32_t g = 0; g < depth; g += 8) {
        const uint32_t end = std::min(depth, g + 8);
        uint32_t clusters = 0;
        for (uint32_t e = g; e < end; ++e) clusters |= uint32_t(km.assign[e]) << (4 * (e - g));
        words_.clear();
        words_.push_back(clusters);
        for (uint32_t e = g; e < end; e += 2) {
            words_.push_back(*key_words.at(e / 2));
            words_.push_back(*count_words.at(e / 2));
        }
        ctx.put_stream(cms_port_, words_.data(), words_.size(), entry_word);
        charge_port(ctx, key_words, words_.size()); // the same port for the three arrays
        ctx.charge(cms_group);
    }
    for (std::size_t c = 0; c < k; ++c) {
        const int64_t w = km.weights[c];
        ctx.put(cms_port_, uint32_t(w));
        sym3 s;
        for (unsigned e = 0; e < cms::elements; ++e) {
            const models::fsl_word r = ctx.get(cms_port_);
            if (r.control != (c + 1 == k && e + 1 == cms::elements))
                throw std::logic_error("v2 S6: CMS result with the end signal out of place");
            s.e[e] = int64_t(int32_t(r.data));
        }
        ctx.charge(readout_cluster);
        if (w == 0) continue;
        ctx.charge(result_store, cms::elements);
        ctx.charge(model_store);
        models.push_back(training_model{km.centroids[c], s, w, {}, 0});
    }
    ctx.flush();
    return models;
}

} // namespace lnt::variants::v2
