#include "models/cpe/mailbox_link.hpp"

namespace lnt::models::cpe {

mailbox_link::mailbox_link(const std::string& name, component& owner, mailbox& box, unsigned side,
                           const std::string** waiting)
    : name_(name), box_(box), side_(side), port_(name.c_str(), owner),
      room_("room in " + std::string(box.name())), word_("a word in " + std::string(box.name())),
      waiting_(waiting) {
    port_.socket.bind(box.side(side));
}

uint32_t mailbox_link::access(tlm::tlm_command cmd, uint32_t offset, uint32_t value) {
    const sc_core::sc_time done = port_.issue(cmd, offset, &value, 4, sc_core::sc_time_stamp());
    sc_core::wait(done - sc_core::sc_time_stamp());
    return value;
}

void mailbox_link::send(uint32_t word) {
    while (box_.room(side_) == 0) {
        *waiting_ = &room_;
        sc_core::wait(box_.space_event(side_));
    }
    *waiting_ = nullptr;
    access(tlm::TLM_WRITE_COMMAND, mailbox::WRITE, word);
}

uint32_t mailbox_link::receive() {
    while (box_.pending(side_) == 0) {
        *waiting_ = &word_;
        sc_core::wait(box_.data_event(side_));
    }
    *waiting_ = nullptr;
    return access(tlm::TLM_READ_COMMAND, mailbox::READ, 0);
}

} // namespace lnt::models::cpe
