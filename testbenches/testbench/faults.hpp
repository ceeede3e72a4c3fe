// Fault injection (lnt-sim run --inject SPEC): faults planted in a variant's memories, CDMA
// transfers, mailbox and FSL words, and what each did.
//   flip:MEMORY:BYTE:BIT@CYCLE  at PU cycle CYCLE, flip bit BIT of byte BYTE of memory MEMORY
//                               (its component name, e.g. v1.m, v1.ddr, v1.pu1.lmb)
//   cdma-drop@N                 the N-th CDMA transfer (from 0) skips its last burst
//   cdma-flip:BIT@N             the N-th CDMA transfer delivers its last byte with BIT flipped
//   mailbox:NAME@N              the N-th word through mailbox NAME (e.g. v1.mb_pu0_pu1) arrives
//                               incremented by one
//   fsl:LINK[:BIT]@N            the N-th word (from 0) put on FSL link LINK (e.g.
//                               v2.pu1_rgbm.fsl_in) has data bit BIT (default 0) flipped
#pragma once

#include "variants/common/variant.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace lnt::testbench {

struct fault_spec {
    enum class kind { flip, cdma_drop, cdma_flip, mailbox, fsl };
    kind type = kind::flip;
    std::string text;   // as given
    std::string target; // memory, mailbox or FSL link name
    uint64_t byte = 0;
    unsigned bit = 0;
    uint64_t when = 0; // cycle (flip) or transfer/word number
};

// Parses one spec; a malformed one is a config::error that names it and the syntax.
fault_spec parse_fault(const std::string& text);

struct fault_record {
    std::string spec;
    bool fired = false;
    std::string what;   // what it did, as the model reported it
    uint64_t cycle = 0; // when, in PU cycles
};

// Plants `faults` in the elaborated variant (before sc_start). Unknown targets are
// config::errors listing what exists. `records` receives one entry per fault and is updated
// as they fire; it must outlive the simulation.
void plant_faults(variants::variant& v, const std::vector<fault_spec>& faults,
                  std::vector<fault_record>& records);

// A memory, mailbox or FSL link of the elaborated design that faults can name.
struct fault_target {
    std::string name;
    uint64_t bytes = 0; // a memory's size (flip's BYTE is below it); 0 for a mailbox or link
};
std::vector<fault_target> fault_targets();

} // namespace lnt::testbench
