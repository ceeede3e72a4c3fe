#include "models/memory/memory.hpp"

#include "models/common/tlm_error.hpp"

#include <stdexcept>

namespace lnt::models {

memory::memory(const sc_core::sc_module_name& name, const config::scope& params,
               uint64_t default_size, const std::string& size_description,
               const std::vector<std::string>& port_names)
    : component(name, params),
      store_(static_cast<uint64_t>(params.get_int("size_bytes", static_cast<int64_t>(default_size),
                                                  4, int64_t{1} << 32, size_description))),
      busy_(port_names.size()) {
    for (size_t i = 0; i < port_names.size(); ++i) {
        sockets_.push_back(std::make_unique<socket_type>(port_names[i].c_str()));
        const int id = static_cast<int>(i);
        sockets_.back()->register_b_transport(this, &memory::b_transport, id);
        sockets_.back()->register_transport_dbg(this, &memory::transport_dbg, id);
        sockets_.back()->register_get_direct_mem_ptr(this, &memory::get_direct_mem_ptr, id);
    }
}

std::string memory::outside(const char* what, uint64_t offset, uint64_t len) const {
    return std::string(name()) + ": " + what + " of " + std::to_string(len) + " bytes at " +
           hex(offset) + " is outside the memory (size " + hex(size()) + ")";
}

void memory::peek(uint64_t offset, void* data, uint64_t len) const {
    if (offset > size() || len > size() - offset)
        throw std::out_of_range(outside("peek", offset, len));
    store_.read(offset, data, len);
}

void memory::poke(uint64_t offset, const void* data, uint64_t len) {
    if (offset > size() || len > size() - offset)
        throw std::out_of_range(outside("poke", offset, len));
    store_.write(offset, data, len);
}

unsigned char* memory::direct_pointer(uint64_t offset, uint64_t len) {
    if (offset > size() || len > size() - offset)
        throw std::out_of_range(outside("direct access", offset, len));
    const storage::page_view page = store_.page(offset);
    if (offset + len > page.start + page.length)
        throw std::out_of_range(outside("direct access across a storage page", offset, len));
    return page.bytes + (offset - page.start);
}

void memory::invalidate_dmi() {
    for (auto& s : sockets_) (*s)->invalidate_direct_mem_ptr(0, ~sc_dt::uint64{0});
}

void memory::b_transport(int port, tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
    const uint64_t offset = trans.get_address();
    const unsigned len = trans.get_data_length();
    const bool reading = trans.is_read();
    if (offset > size() || len > size() - offset) {
        fail(trans, tlm::TLM_ADDRESS_ERROR_RESPONSE,
             outside(reading ? "read" : "write", offset, len));
        return;
    }
    if (trans.get_byte_enable_ptr() != nullptr || trans.get_streaming_width() < len) {
        fail(trans, tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE,
             std::string(name()) + ": byte enables and streaming are not modelled");
        return;
    }
    const auto p = static_cast<unsigned>(port);
    const uint64_t n = access_cycles(p, trans.get_command(), offset, len);
    const sc_core::sc_time arrival = sc_core::sc_time_stamp() + delay;
    const sc_core::sc_time start = busy_[p].reserve(arrival, cycles(n));
    if (reading)
        store_.read(offset, trans.get_data_ptr(), len);
    else
        store_.write(offset, trans.get_data_ptr(), len);
    delay = start + cycles(n) - sc_core::sc_time_stamp();
    count_transaction(len);
    add_busy_cycles(n);
    add_stall_cycles(cycles_in(start - arrival));
    trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

unsigned memory::transport_dbg(int, tlm::tlm_generic_payload& trans) {
    const uint64_t offset = trans.get_address();
    if (offset >= size()) return 0;
    const uint64_t len = std::min<uint64_t>(trans.get_data_length(), size() - offset);
    if (trans.is_read())
        store_.read(offset, trans.get_data_ptr(), len);
    else if (trans.is_write())
        store_.write(offset, trans.get_data_ptr(), len);
    trans.set_response_status(tlm::TLM_OK_RESPONSE);
    return static_cast<unsigned>(len);
}

bool memory::get_direct_mem_ptr(int port, tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi) {
    const uint64_t offset = trans.get_address();
    const auto p = static_cast<unsigned>(port);
    const uint64_t rd = dmi_cycles(p, tlm::TLM_READ_COMMAND);
    if (offset >= size() || rd == 0) {
        // Refused for the whole memory, so the initiator does not ask again.
        dmi.set_start_address(0);
        dmi.set_end_address(size() - 1);
        return false;
    }
    const auto page = store_.page(offset);
    dmi.set_dmi_ptr(page.bytes);
    dmi.set_start_address(page.start);
    dmi.set_end_address(page.start + page.length - 1);
    dmi.allow_read_write();
    dmi.set_read_latency(cycles(rd));
    dmi.set_write_latency(cycles(dmi_cycles(p, tlm::TLM_WRITE_COMMAND)));
    return true;
}

} // namespace lnt::models
