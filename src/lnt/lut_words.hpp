// The LUT as units store and send it (PU1's and the scoring PUs' local memory, V3's LUT
// BRAMs, the words on the mailboxes), one slot of 32-bit words: used, mu[3], w (2 words),
// acms[6] (2 words each), dcms (4 words), cms[6] (2 words each); 64-bit values low word first.
#pragma once

#include "lnt/types.hpp"

#include <cstdint>
#include <vector>

namespace lnt {

inline constexpr unsigned lut_slot_words = 1 + 3 + 2 + 12 + 4 + 12;
std::vector<uint32_t> serialize_lut(const std::vector<learned_model>& lut);
// Throws std::invalid_argument when `words` is not `slots` slots.
std::vector<learned_model> deserialize_lut(const std::vector<uint32_t>& words, int slots);

} // namespace lnt
