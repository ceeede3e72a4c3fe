// Base of the modelled memories: real data, enforced size, one or more target ports, each with
// its own reservation so accesses through one port serialise and ports work in parallel.
//
// Ports see local offsets (0 .. size-1); the interconnect translates system addresses. An
// access outside the memory answers TLM_ADDRESS_ERROR_RESPONSE with a message naming the
// memory and the offset. Debug transport copies without timing; DMI, where a memory grants
// it, hands out one storage page at a time with the port's per-word latency.
#pragma once

#include "models/common/component.hpp"
#include "models/common/reservation.hpp"
#include "models/memory/storage.hpp"

#include <memory>
#include <string>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>
#include <vector>

namespace lnt::models {

class memory : public component {
  public:
    using socket_type = tlm_utils::simple_target_socket_tagged<memory>;

    uint64_t size() const { return store_.size(); }
    unsigned ports() const { return static_cast<unsigned>(sockets_.size()); }
    socket_type& port(unsigned i) { return *sockets_.at(i); }

    // Testbench backdoor: no timing, no statistics; throws std::out_of_range naming the
    // memory when outside it.
    void peek(uint64_t offset, void* data, uint64_t len) const;
    void poke(uint64_t offset, const void* data, uint64_t len);
    // Withdraws every DMI pointer handed out (e.g. before the testbench rewrites contents).
    void invalidate_dmi();
    // The bytes of [offset, offset+len), for a unit wired to this memory's port that reads and
    // writes it directly (what DMI hands out); the range must lie inside one storage page.
    // Throws std::out_of_range naming the memory.
    unsigned char* direct_pointer(uint64_t offset, uint64_t len);

  protected:
    // Declares `<params>.size_bytes` with `default_size`, creates one socket per port name.
    memory(const sc_core::sc_module_name& name, const config::scope& params, uint64_t default_size,
           const std::string& size_description, const std::vector<std::string>& port_names);

    // Cycles an access of `len` bytes at `offset` holds `port`, from start to its last word;
    // the access completes that many cycles after it starts.
    virtual uint64_t access_cycles(unsigned port, tlm::tlm_command cmd, uint64_t offset,
                                   unsigned len) = 0;
    // Per 32-bit word latency under DMI, or 0 when the port grants no DMI.
    virtual uint64_t dmi_cycles(unsigned port, tlm::tlm_command cmd) const = 0;

  private:
    void b_transport(int port, tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
    unsigned transport_dbg(int port, tlm::tlm_generic_payload& trans);
    bool get_direct_mem_ptr(int port, tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
    std::string outside(const char* what, uint64_t offset, uint64_t len) const;

    storage store_;
    std::vector<std::unique_ptr<socket_type>> sockets_;
    std::vector<reservation> busy_;
};

} // namespace lnt::models
