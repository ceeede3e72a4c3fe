#include "models/common/register_bank.hpp"

#include "models/common/tlm_error.hpp"

#include <cstring>
#include <stdexcept>

namespace lnt::models {

reg& register_bank::add(const std::string& name, uint32_t offset, uint32_t reset,
                        reg::access mode) {
    for (const auto& [off, r] : regs_)
        if (r.name_ == name)
            throw std::logic_error(owner_ + ": register '" + name + "' declared twice");
    if (offset % 4 != 0)
        throw std::logic_error(owner_ + ": register '" + name + "' at unaligned " + hex(offset));
    auto [it, fresh] = regs_.try_emplace(offset);
    if (!fresh)
        throw std::logic_error(owner_ + ": registers '" + it->second.name_ + "' and '" + name +
                               "' both at " + hex(offset));
    reg& r = it->second;
    r.name_ = name;
    r.offset_ = offset;
    r.reset_ = reset;
    r.access_ = mode;
    r.value = reset;
    return r;
}

reg& register_bank::operator[](const std::string& name) {
    for (auto& [off, r] : regs_)
        if (r.name_ == name) return r;
    throw std::out_of_range(owner_ + ": no register '" + name + "'");
}

void register_bank::reset() {
    for (auto& [off, r] : regs_) r.value = r.reset_;
}

unsigned register_bank::debug_read(tlm::tlm_generic_payload& trans) {
    if (!trans.is_read() || trans.get_data_length() != 4) return 0;
    const uint32_t v = read(static_cast<uint32_t>(trans.get_address()));
    std::memcpy(trans.get_data_ptr(), &v, 4);
    return 4;
}

reg* register_bank::find(uint64_t offset) {
    const auto it = regs_.find(static_cast<uint32_t>(offset));
    return it == regs_.end() || offset > UINT32_MAX ? nullptr : &it->second;
}

uint32_t register_bank::read(uint32_t offset) {
    reg* r = find(offset);
    if (!r) throw std::out_of_range(owner_ + ": no register at " + hex(offset));
    if (r->access_ == reg::access::write_only) return 0;
    return r->read_ ? r->read_(*r) : r->value;
}

void register_bank::write(uint32_t offset, uint32_t value) {
    reg* r = find(offset);
    if (!r) throw std::out_of_range(owner_ + ": no register at " + hex(offset));
    if (r->access_ == reg::access::read_only) return;
    if (r->write_)
        r->write_(*r, value);
    else
        r->value = value;
}

void register_bank::access(tlm::tlm_generic_payload& trans, uint64_t offset) {
    const bool reading = trans.is_read();
    // Only an error names the access: formatting it on every access cost more than the access.
    const auto what = [&] {
        return owner_ + ": " + (reading ? "read" : "write") + " at offset " + hex(offset);
    };
    if (trans.get_data_length() != 4 || trans.get_streaming_width() < 4 || offset % 4 != 0 ||
        trans.get_byte_enable_ptr() != nullptr) {
        fail(trans, tlm::TLM_BURST_ERROR_RESPONSE,
             what() + ": registers take single aligned 32-bit accesses");
        return;
    }
    reg* r = find(offset);
    if (!r) {
        fail(trans, tlm::TLM_ADDRESS_ERROR_RESPONSE, what() + ": no register there");
        return;
    }
    if (!reading && r->access_ == reg::access::read_only) {
        fail(trans, tlm::TLM_COMMAND_ERROR_RESPONSE,
             what() + ": register " + r->name_ + " is read-only");
        return;
    }
    uint32_t v = 0;
    if (reading) {
        v = read(static_cast<uint32_t>(offset));
        std::memcpy(trans.get_data_ptr(), &v, 4);
    } else {
        std::memcpy(&v, trans.get_data_ptr(), 4);
        write(static_cast<uint32_t>(offset), v);
    }
    trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

} // namespace lnt::models
