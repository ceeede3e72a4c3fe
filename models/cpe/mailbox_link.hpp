// A processing element's control FSM at one side of a mailbox: an AXI4-Lite master wired
// straight to that side (no interconnect: V3's elements are on no bus), which watches the
// mailbox's EMPTY and FULL flags and reads READ / writes WRITE when they allow, each access
// taking the mailbox's AXI4-Lite cycles. PU0's end is its ordinary firmware driver, so the
// protocol between PU0 and the processing system is the same in every variant.
#pragma once

#include "models/common/initiator.hpp"
#include "models/mailbox/mailbox.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace lnt::models::cpe {

// A word the control FSM cannot take in its state (a corrupted or out-of-order message).
class control_error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class mailbox_link {
  public:
    // Port `name` of `owner` on side `side` of `box` (binds the socket). While the FSM waits,
    // `*waiting` says for what (for a blocked run's report), null otherwise.
    mailbox_link(const std::string& name, component& owner, mailbox& box, unsigned side,
                 const std::string** waiting);

    // Blocking, from the owner's thread: waits for room (a word), then writes (reads) it.
    void send(uint32_t word);
    uint32_t receive();

    const std::string& name() const { return name_; }
    const mailbox& box() const { return box_; }

  private:
    uint32_t access(tlm::tlm_command cmd, uint32_t offset, uint32_t value);

    std::string name_;
    mailbox& box_;
    unsigned side_;
    initiator_port port_;
    std::string room_, word_; // what send and receive wait for
    const std::string** waiting_;
};

} // namespace lnt::models::cpe
