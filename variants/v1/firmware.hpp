// V1 firmware: one function per PU, each running the golden kernels (src/lnt/kernels.hpp) on
// data in the modelled memories, moving data only through the CDMA and the mailboxes.
#pragma once

#include "lnt/types.hpp"
#include "models/microblaze/microblaze.hpp"

#include <cstdint>
#include <vector>

namespace lnt::variants::v1 {

class platform;

// PU0: frame in, S1, data distribution (ROI, sub-images, strips), T_S, mask out.
void pu0_firmware(platform& plat, models::microblaze& pu);
// PU1: S2-S8; sends mu', sigma'^2 and the LUT to the PS PUs.
void pu1_firmware(platform& plat, models::microblaze& pu);
// PS PU `index`: S9 on its sub-images (PS0 also T_HD), S10 on its strips.
void ps_firmware(platform& plat, models::microblaze& pu, int index);

// The LUT as the firmware stores it (memory_map.hpp, lut_slot_words a slot).
std::vector<uint32_t> serialize_lut(const std::vector<learned_model>& lut);
std::vector<learned_model> deserialize_lut(const std::vector<uint32_t>& words, int slots);

} // namespace lnt::variants::v1
