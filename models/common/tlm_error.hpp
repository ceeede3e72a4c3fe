// How a target says *why* a transaction failed: it sets the TLM response status and, when the
// initiator attached an error_info extension, a message naming itself and the address. The
// initiator helper turns both into a bus_error.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <tlm>

namespace lnt::models {

class error_info : public tlm::tlm_extension<error_info> {
  public:
    std::string message;
    tlm::tlm_extension_base* clone() const override { return new error_info(*this); }
    void copy_from(const tlm::tlm_extension_base& other) override {
        message = static_cast<const error_info&>(other).message;
    }
};

// A failed bus transaction seen by an initiator.
class bus_error : public std::runtime_error {
  public:
    bus_error(const std::string& what, tlm::tlm_response_status status)
        : std::runtime_error(what), status_(status) {}
    tlm::tlm_response_status status() const { return status_; }

  private:
    tlm::tlm_response_status status_;
};

// Target side: fail `trans` with `status` and explain it (message names target and address).
inline void fail(tlm::tlm_generic_payload& trans, tlm::tlm_response_status status,
                 const std::string& message) {
    trans.set_response_status(status);
    if (auto* info = trans.get_extension<error_info>()) {
        if (info->message.empty()) info->message = message;
    }
}

std::string hex(uint64_t value);

} // namespace lnt::models
