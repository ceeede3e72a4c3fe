// A soft-error campaign, `lnt-sim sweep --campaign N --targets MEM[,MEM...]`: per variant, N
// single-bit upsets drawn uniformly over the target memories' bytes (a bigger memory gets more),
// their bits and the cycles of the variant's fault-free run, each run as a point with one
// `--inject flip:MEMORY:BYTE:BIT@CYCLE`; then per variant and memory the fractions masked,
// silent data corruption and detected (README, "Soft-error campaigns").
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace lnt::sweep {

struct target_memory {
    std::string name; // its component name, v1.m
    uint64_t bytes = 0;
};

// The memories `lnt-sim map --variant V` lists with their sizes, in its order.
std::vector<target_memory> read_memories(const std::string& map_text);

// --targets for `variant`, in the order given: a name with the prefix of a variant in
// `variants` is that variant's memory only (v2.m), any other name the variant's own copy (m is
// v1.m for v1). A name the variant lacks, or no target left for it, is a usage_error.
std::vector<target_memory> resolve_targets(const std::vector<std::string>& targets,
                                           const std::vector<std::string>& variants,
                                           const std::string& variant,
                                           const std::vector<target_memory>& memories);

struct upset {
    std::string memory;
    uint64_t byte = 0;
    unsigned bit = 0;
    uint64_t cycle = 0; // PU cycle
};

// flip:MEMORY:BYTE:BIT@CYCLE
std::string inject_spec(const upset& u);

// `n` upsets for `variant`: the byte uniform over the union of `targets`' bytes, the bit over
// 0-7, the cycle over [0, run_cycles). The draws depend on the seed and the variant's name
// alone (std::seed_seq and std::mt19937_64 are fixed by the standard; the mapping to a range
// is ours, without bias), so listing another variant beside it changes none of them.
std::vector<upset> draw_upsets(uint64_t seed, const std::string& variant,
                               const std::vector<target_memory>& targets, uint64_t run_cycles,
                               int n);

// The 95 % Wilson score interval of a proportion of k in n (n > 0).
struct interval {
    double low = 0, high = 0;
};
interval wilson_interval(std::size_t k, std::size_t n);

// What an upset's run ended as: masked, sdc, detected, or failed (the point did not run to a
// summary; its error is in results.csv).
struct upset_outcome {
    std::string variant, memory, outcome;
    bool fired = true;
    uint64_t wrong_mask_pixels = 0;
};

// A variant's row for one target memory, or for all of them ("all").
struct campaign_row {
    std::string variant, memory;
    uint64_t bytes = 0;
    std::size_t upsets = 0, masked = 0, sdc = 0, detected = 0, failed = 0, never_fired = 0;
    std::size_t sdc_wrong_mask = 0; // SDCs whose masks differ from golden's
    uint64_t sdc_wrong_pixels_sum = 0, sdc_wrong_pixels_max = 0;
};

// Per variant (in order) a row per target (in order) and an "all" row. An outcome that names
// no listed variant and target is a logic_error.
std::vector<campaign_row> tabulate(const std::vector<std::string>& variants,
                                   const std::map<std::string, std::vector<target_memory>>& targets,
                                   const std::vector<upset_outcome>& outcomes);

// DIR/campaign.csv: the rows with each fraction (of the upsets that ran to an outcome) and its
// Wilson interval.
std::string campaign_csv(const std::vector<campaign_row>& rows);
// DIR/campaign.md: the same as a Markdown table under a line saying what was run.
std::string campaign_md(const std::vector<campaign_row>& rows, const std::string& what);

} // namespace lnt::sweep
