// Test helpers: one blocking call into a target socket's forward interface, without a
// simulation (unit tests assert the annotated delay it returns).
#pragma once

#include "models/common/component.hpp"
#include "models/common/initiator.hpp"
#include "models/common/tlm_error.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <systemc>
#include <tlm>

namespace lnt::models::test {

struct result {
    tlm::tlm_response_status status;
    sc_core::sc_time delay;
    std::string message;
};

template <typename Socket>
result call(Socket& target, tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
            sc_core::sc_time delay = sc_core::SC_ZERO_TIME) {
    tlm::tlm_generic_payload t;
    error_info info;
    t.set_command(cmd);
    t.set_address(addr);
    t.set_data_ptr(static_cast<unsigned char*>(data));
    t.set_data_length(len);
    t.set_streaming_width(len);
    t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    t.set_extension(&info);
    target.get_base_export()->b_transport(t, delay);
    t.clear_extension(&info);
    return {t.get_response_status(), delay, info.message};
}

// A bus master that runs the test's `program` on its own thread once the simulation starts
// (firmware in miniature). `Self` is the test's derived class, so programs use its helpers.
template <class Self>
class programmed_master : public component {
  public:
    initiator_port port{"port", *this};
    std::function<void(Self&)> program;
    programmed_master(const sc_core::sc_module_name& n, const config::scope& s) : component(n, s) {
        sc_core::sc_spawn([this] {
            if (program) program(static_cast<Self&>(*this));
        });
    }
};

inline sc_core::sc_time ns(double v) {
    return sc_core::sc_time(v, sc_core::SC_NS);
}

} // namespace lnt::models::test
