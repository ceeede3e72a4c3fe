#include "sweep/campaign.hpp"

#include "sweep/cache.hpp"
#include "sweep/plan.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

namespace lnt::sweep {
namespace {

// Uniform in [0, n): draws at or above the largest multiple of n below 2^64 are redrawn, since
// they would favour the low remainders.
uint64_t below(std::mt19937_64& gen, uint64_t n) {
    const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    for (;;)
        if (const uint64_t x = gen(); x < limit) return x % n;
}

std::string names_of(const std::vector<target_memory>& memories) {
    std::string s;
    for (const target_memory& m : memories) s += (s.empty() ? "" : ", ") + m.name;
    return s;
}

std::string printed(const char* format, double v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

// The outcomes that ran to one: the fractions' denominator.
std::size_t classified(const campaign_row& r) {
    return r.masked + r.sdc + r.detected;
}

} // namespace

std::vector<target_memory> read_memories(const std::string& map_text) {
    // "  NAME  SIZE bytes" lines; mailboxes and links are "  NAME", the address map's lines
    // have four fields.
    std::vector<target_memory> out;
    std::istringstream in(map_text);
    for (std::string line; std::getline(in, line);) {
        std::istringstream fields(line);
        std::string name, size, unit, more;
        if (line.rfind("  ", 0) != 0 || !(fields >> name >> size >> unit) || (fields >> more) ||
            unit != "bytes" ||
            !std::all_of(size.begin(), size.end(), [](unsigned char c) { return std::isdigit(c); }))
            continue;
        out.push_back({name, std::stoull(size)});
    }
    return out;
}

std::vector<target_memory> resolve_targets(const std::vector<std::string>& targets,
                                           const std::vector<std::string>& variants,
                                           const std::string& variant,
                                           const std::vector<target_memory>& memories) {
    std::vector<target_memory> out;
    for (const std::string& t : targets) {
        const std::string prefix = t.substr(0, t.find('.'));
        const bool prefixed = t.find('.') != std::string::npos &&
                              std::find(variants.begin(), variants.end(), prefix) != variants.end();
        if (prefixed && prefix != variant) continue; // another variant's memory
        const std::string name = prefixed ? t : variant + "." + t;
        const auto m = std::find_if(memories.begin(), memories.end(),
                                    [&](const target_memory& x) { return x.name == name; });
        if (m == memories.end())
            throw usage_error("--targets " + t + ": " + variant + " has no memory '" + name +
                              "' (its memories: " + names_of(memories) + ")");
        if (std::any_of(out.begin(), out.end(),
                        [&](const target_memory& x) { return x.name == name; }))
            throw usage_error("--targets " + t + ": " + name + " is named twice");
        out.push_back(*m);
    }
    if (out.empty())
        throw usage_error("--targets: none is " + variant +
                          "'s (its memories: " + names_of(memories) + ")");
    return out;
}

std::string inject_spec(const upset& u) {
    return "flip:" + u.memory + ":" + std::to_string(u.byte) + ":" + std::to_string(u.bit) + "@" +
           std::to_string(u.cycle);
}

std::vector<upset> draw_upsets(uint64_t seed, const std::string& variant,
                               const std::vector<target_memory>& targets, uint64_t run_cycles,
                               int n) {
    uint64_t total = 0;
    for (const target_memory& t : targets) total += t.bytes;
    if (!total || !run_cycles)
        throw std::invalid_argument("draw_upsets: no byte or no cycle to draw from");
    const uint64_t name = stable_hash(variant);
    std::seed_seq seq{uint32_t(seed), uint32_t(seed >> 32), uint32_t(name), uint32_t(name >> 32)};
    std::mt19937_64 gen(seq);
    std::vector<upset> out;
    for (int i = 0; i < n; ++i) {
        uint64_t byte = below(gen, total);
        std::size_t m = 0;
        while (byte >= targets[m].bytes) byte -= targets[m++].bytes;
        upset u{targets[m].name, byte, 0, 0};
        u.bit = unsigned(below(gen, 8));
        u.cycle = below(gen, run_cycles);
        out.push_back(u);
    }
    return out;
}

interval wilson_interval(std::size_t k, std::size_t n) {
    if (!n || k > n)
        throw std::invalid_argument("wilson_interval: k of n needs 0 <= k <= n, n > 0");
    const double z = 1.959963984540054; // the normal distribution's 97.5 % quantile
    const double p = double(k) / double(n), z2n = z * z / double(n);
    const double centre = (p + z2n / 2) / (1 + z2n);
    const double half = z / (1 + z2n) * std::sqrt(p * (1 - p) / double(n) + z2n / (4 * double(n)));
    return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<campaign_row> tabulate(const std::vector<std::string>& variants,
                                   const std::map<std::string, std::vector<target_memory>>& targets,
                                   const std::vector<upset_outcome>& outcomes) {
    std::vector<campaign_row> rows;
    std::map<std::pair<std::string, std::string>, std::size_t> at; // (variant, memory) -> row
    for (const std::string& v : variants) {
        uint64_t all_bytes = 0;
        for (const target_memory& t : targets.at(v)) {
            at[{v, t.name}] = rows.size();
            rows.push_back({v, t.name, t.bytes});
            all_bytes += t.bytes;
        }
        at[{v, "all"}] = rows.size();
        rows.push_back({v, "all", all_bytes});
    }
    for (const upset_outcome& o : outcomes) {
        const auto row = at.find({o.variant, o.memory});
        if (row == at.end() || o.memory == "all")
            throw std::logic_error("tabulate: an upset of " + o.variant + " in " + o.memory +
                                   ", which the campaign does not target");
        for (campaign_row* r : {&rows[row->second], &rows[at.at({o.variant, "all"})]}) {
            ++r->upsets;
            r->never_fired += !o.fired;
            if (o.outcome == "masked")
                ++r->masked;
            else if (o.outcome == "sdc") {
                ++r->sdc;
                r->sdc_wrong_mask += o.wrong_mask_pixels > 0;
                r->sdc_wrong_pixels_sum += o.wrong_mask_pixels;
                r->sdc_wrong_pixels_max = std::max(r->sdc_wrong_pixels_max, o.wrong_mask_pixels);
            } else if (o.outcome == "detected")
                ++r->detected;
            else if (o.outcome == "failed")
                ++r->failed;
            else
                throw std::logic_error("tabulate: unknown outcome '" + o.outcome + "'");
        }
    }
    return rows;
}

std::string campaign_csv(const std::vector<campaign_row>& rows) {
    std::string csv = "variant,memory,bytes,upsets,masked,sdc,detected,failed,never_fired";
    for (const char* c : {"masked", "sdc", "detected"})
        for (const char* f : {"_fraction", "_low", "_high"}) csv += std::string(",") + c + f;
    csv += ",sdc_wrong_mask,sdc_wrong_pixels_mean,sdc_wrong_pixels_max\n";
    for (const campaign_row& r : rows) {
        csv += r.variant + "," + r.memory + "," + std::to_string(r.bytes);
        for (std::size_t n : {r.upsets, r.masked, r.sdc, r.detected, r.failed, r.never_fired})
            csv += "," + std::to_string(n);
        const std::size_t n = classified(r);
        for (std::size_t k : {r.masked, r.sdc, r.detected}) {
            if (!n) {
                csv += ",,,";
                continue;
            }
            const interval ci = wilson_interval(k, n);
            csv += "," + printed("%.4f", double(k) / double(n)) + "," + printed("%.4f", ci.low) +
                   "," + printed("%.4f", ci.high);
        }
        csv += "," + std::to_string(r.sdc_wrong_mask);
        csv += "," + (r.sdc ? printed("%.1f", double(r.sdc_wrong_pixels_sum) / double(r.sdc)) : "");
        csv += "," + (r.sdc ? std::to_string(r.sdc_wrong_pixels_max) : "") + "\n";
    }
    return csv;
}

std::string campaign_md(const std::vector<campaign_row>& rows, const std::string& what) {
    auto share = [](std::size_t k, std::size_t n) -> std::string {
        if (!n) return "–";
        const interval ci = wilson_interval(k, n);
        return std::to_string(k) + " (" + printed("%.1f", 100.0 * double(k) / double(n)) + " %, " +
               printed("%.1f", 100 * ci.low) + "–" + printed("%.1f", 100 * ci.high) + ")";
    };
    std::string md = what + "\n\n";
    md += "| variant | memory | bytes | upsets | masked | sdc | detected | SDCs with a wrong mask "
          "| wrong mask pixels of an SDC (mean / max) | never fired | failed |\n";
    md += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const campaign_row& r : rows) {
        const std::size_t n = classified(r);
        const bool all = r.memory == "all";
        const std::string memory = all ? "**all**" : r.memory;
        md += "| " + r.variant + " | " + memory + " | " + std::to_string(r.bytes) + " | " +
              std::to_string(r.upsets) + " | " + share(r.masked, n) + " | " + share(r.sdc, n) +
              " | " + share(r.detected, n) + " | " + std::to_string(r.sdc_wrong_mask) + " | " +
              (r.sdc ? printed("%.1f", double(r.sdc_wrong_pixels_sum) / double(r.sdc)) + " / " +
                           std::to_string(r.sdc_wrong_pixels_max)
                     : std::string("–")) +
              " | " + std::to_string(r.never_fired) + " | " + std::to_string(r.failed) + " |\n";
    }
    md += "\nmasked, sdc, detected: upsets (% of those that ran to an outcome, 95 % Wilson "
          "interval).\n";
    return md;
}

} // namespace lnt::sweep
