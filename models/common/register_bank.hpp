// Memory-mapped 32-bit registers declared once with their behaviour, for AXI-Lite slaves
// (CDMA, mailbox). Each register has a reset value, an access mode and optional read/write
// hooks; the bank decodes an AXI-Lite payload to the register it addresses.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <tlm>

namespace lnt::models {

class register_bank;

class reg {
  public:
    enum class access { read_write, read_only, write_only };

    const std::string& name() const { return name_; }
    uint32_t offset() const { return offset_; }
    uint32_t value = 0; // the stored value; hooks and the model read and write it directly

    // Value a bus read returns (default: `value`).
    reg& on_read(std::function<uint32_t(reg&)> f) {
        read_ = std::move(f);
        return *this;
    }
    // What a bus write does with the data (default: `value = data`).
    reg& on_write(std::function<void(reg&, uint32_t)> f) {
        write_ = std::move(f);
        return *this;
    }

  private:
    friend class register_bank;
    std::string name_;
    uint32_t offset_ = 0;
    uint32_t reset_ = 0;
    access access_ = access::read_write;
    std::function<uint32_t(reg&)> read_;
    std::function<void(reg&, uint32_t)> write_;
};

class register_bank {
  public:
    // `owner` names the bank in error messages (usually the component's name).
    explicit register_bank(std::string owner) : owner_(std::move(owner)) {}
    register_bank(const register_bank&) = delete;
    register_bank& operator=(const register_bank&) = delete;

    // Declares a register; a second register at the same offset or name is an error.
    reg& add(const std::string& name, uint32_t offset, uint32_t reset = 0,
             reg::access mode = reg::access::read_write);
    reg& operator[](const std::string& name);
    // Sets every register to its reset value.
    void reset();

    // A bus access at `offset` within the bank: one aligned 32-bit word. Unmapped offsets
    // answer TLM_ADDRESS_ERROR_RESPONSE, other sizes TLM_BURST_ERROR_RESPONSE, writes to a
    // read-only register TLM_COMMAND_ERROR_RESPONSE; failures carry a message (tlm_error.hpp).
    void access(tlm::tlm_generic_payload& trans, uint64_t offset);
    // Bus-visible read/write with hooks, without a payload (testbench, debug transport).
    uint32_t read(uint32_t offset);
    void write(uint32_t offset, uint32_t value);
    // Debug transport of a register slave: 32-bit reads only, since a write (or the read of a
    // register with side effects on write) must not act; returns the bytes transferred.
    unsigned debug_read(tlm::tlm_generic_payload& trans);

  private:
    reg* find(uint64_t offset);
    std::string owner_;
    std::map<uint32_t, reg> regs_;
};

} // namespace lnt::models
