// The variants this build has: adding one is adding an entry.
#include "variants/common/variant.hpp"
#include "variants/v1/v1.hpp"
#include "variants/v2/v2.hpp"
#include "variants/v3/v3.hpp"

namespace lnt::variants {

const std::vector<variant_entry>& registry() {
    static const std::vector<variant_entry> entries = {
        {"v1", "MicroBlaze PUs, AXI crossbar, CDMA and mailboxes; every stage in software",
         [](config::registry& reg, const lnt_params& p) -> std::unique_ptr<variant> {
             return std::make_unique<v1::platform>("v1", reg, p);
         }},
        {"v2", "V1 plus FSL co-processors built from DSP48E1 slices (S1-S3, S5, S6, S9, S10)",
         [](config::registry& reg, const lnt_params& p) -> std::unique_ptr<variant> {
             return std::make_unique<v2::platform>("v2", reg, p);
         }},
        {"v3",
         "custom processing elements on BRAM ports (CPE1: S2-S8; CPE2, CPE3: S9, S10), PU0 "
         "with V2's RGBfil",
         [](config::registry& reg, const lnt_params& p) -> std::unique_ptr<variant> {
             return std::make_unique<v3::platform>("v3", reg, p);
         }},
    };
    return entries;
}

const variant_entry* find_variant(const std::string& name) {
    for (const variant_entry& e : registry())
        if (e.name == name) return &e;
    return nullptr;
}

} // namespace lnt::variants
