// The variant interface the testbench and the CLI drive, and the registry of variants. A
// variant elaborates its platform from parameters (checked before anything runs), runs the
// stream the camera is fed, reports each frame's end through the stage log, and reads what
// its units produced back from the modelled memories (debug transport, no timing).
#pragma once

#include "config/params.hpp"
#include "lnt/params.hpp"
#include "lnt/types.hpp"
#include "variants/common/distribution.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lnt::variants {

// A value a unit left in a modelled memory, and where.
template <class T>
struct observed {
    T value{};
    std::string memory;         // the memory component's name, e.g. "v1.pu1.lmb"
    uint64_t address = 0;       // the first byte: system address (DDR) or offset in the memory
    unsigned element_bytes = 1; // bytes per element, to name the address of element i
};

// What the units produced for one frame, read when its mask is in DDR: the data as it moved
// (the decimated frame in DDR, the statistics and histogram PU1 built, the row sums and the
// horizon as PU0 received them, the LUT as each scoring unit received it) and the results.
struct frame_observation {
    observed<std::vector<uint8_t>> decimated; // S1
    bool roi_valid = true;
    observed<std::vector<int32_t>> roi_stats;     // S3: mu[3], var[3] (8-bit)
    observed<std::vector<int32_t>> shifted_stats; // S3: mu'[3], sigma'^2[3] (last valid ROI)
    observed<std::vector<uint16_t>> hist_keys, hist_counts;         // S2, depth entries
    observed<std::vector<uint32_t>> row_sums;                       // S9, at the consolidating unit
    observed<int> horizon_at_pu0;                                   // S9 as PU0 received it
    observed<std::vector<learned_model>> lut;                       // S8, the learning unit's
    std::vector<observed<std::vector<learned_model>>> lut_received; // per scoring unit
    observed<std::vector<uint8_t>> mask;                            // S10, in DDR
};

class variant {
  public:
    virtual ~variant() = default;
    // The block every variant shares: camera, DDR, CDMA, PU0, the stage log.
    virtual distribution_system& distribution() = 0;
    // Reads frame `frame`'s results and intermediates from the memories (call from the
    // frame-done callback, while they are intact).
    virtual frame_observation observe(int frame) = 0;
    virtual std::string name() const = 0;
};

struct variant_entry {
    std::string name;
    std::string description;
    // Elaborates the variant (parameters under `name.*` in `reg`).
    std::function<std::unique_ptr<variant>(config::registry& reg, const lnt_params& p)> build;
};

// Every simulated variant this build has, in presentation order.
const std::vector<variant_entry>& registry();
const variant_entry* find_variant(const std::string& name);

} // namespace lnt::variants
