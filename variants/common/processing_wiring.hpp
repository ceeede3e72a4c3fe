// What every processing system (V1/V2's MicroBlaze PUs, V3's processing elements) wires the
// same way: the mailboxes between the units that talk, and the buffers PU0's CDMA fills (M for
// the ROI, a double buffer and a mask-strip buffer per scoring unit). Units are numbered as the
// firmware's mailbox peers: 0 = PU0, 1 = the ROI unit, 2.. = the scoring units.
#pragma once

#include "models/mailbox/mailbox.hpp"
#include "variants/common/distribution.hpp"
#include "variants/common/pu0_firmware.hpp"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace lnt::variants {

// `<scope>.ps_units`: the scoring units (`what` describes them), checked against the frame
// geometry (config::error naming the key).
int scoring_units(const config::scope& s, const lnt_params& p, const std::string& what);

// Pairs of units with a mailbox between them: PU0-ROI unit, then for every scoring unit i:
// PU0-i, ROI unit-i, and the first scoring unit-i for the others.
std::vector<std::pair<int, int>> mailbox_pairs(int scoring);

// Mailbox `name` (parameters `<s>.<name>.*`), deep enough for the firmware's double buffering.
std::unique_ptr<models::mailbox> make_mailbox(const config::scope& s, const std::string& name);

// Side `side` of mailbox `name` on the bus, a 4 KB window of the mailbox area, its interrupt
// line into `irq` (the handler clears RTA and STA at the mailbox).
void add_mailbox_side(bus_plan& bus, models::mailbox& box, const std::string& name, unsigned side,
                      unit_interrupts& irq);

// The processing system's buffers on the bus: M, and per scoring unit `<unit>_ma`, `_mb`, `_k`.
struct processing_buffers {
    lmb_buffer m;
    std::vector<lmb_buffer> ma, mb, k;
};
processing_buffers make_processing_buffers(distribution_system& dist, bus_plan& bus,
                                           const std::vector<std::string>& scoring_unit_names);

// Where PU0 hands the work out, for scoring units named `scoring_unit_names`.
processing_targets make_targets(const std::vector<std::string>& scoring_unit_names);

} // namespace lnt::variants
