#include "models/memory/ddr.hpp"

namespace lnt::models {

ddr::ddr(const sc_core::sc_module_name& name, const config::scope& params)
    : memory(name, params, 512ull * 1024 * 1024,
             "DDR3 size in bytes (timing-facts: ML605 DDR3 512 MB)", {"socket"}) {
    auto& t = timing_;
    t.read_latency_cycles = static_cast<uint64_t>(params.get_int(
        "read_latency_cycles", 20, 1, 200,
        "cycles from request to the first read word (timing-facts: MIG DDR3 first-word read "
        "through AXI 15-30 cycles at 100 MHz, page hit, estimate)"));
    t.write_latency_cycles = static_cast<uint64_t>(params.get_int(
        "write_latency_cycles", 10, 1, 200,
        "cycles from request to accepting the first write word and answering (estimate: MIG "
        "posts writes into its write FIFO)"));
    t.beat_bytes = static_cast<unsigned>(params.get_int(
        "beat_bytes", 4, 1, 64,
        "bytes per beat at the controller's AXI port (timing-facts: 32-bit AXI at 100 MHz)"));
    t.row_model =
        params.get_bool("row_model", false, "model open rows per bank (estimate; off: page hit)");
    t.row_bytes = static_cast<uint64_t>(params.get_int(
        "row_bytes", 8192, 256, 1 << 20, "bytes per DDR row across the device (estimate)"));
    t.banks = static_cast<unsigned>(params.get_int("banks", 8, 1, 64, "DDR3 banks (estimate)"));
    t.row_miss_cycles = static_cast<uint64_t>(
        params.get_int("row_miss_cycles", 10, 0, 200,
                       "extra cycles to precharge and activate another row (estimate)"));
    open_row_.assign(t.banks, -1);
}

uint64_t ddr::nominal_cycles(tlm::tlm_command cmd, unsigned len) const {
    const uint64_t beats = (uint64_t{len} + timing_.beat_bytes - 1) / timing_.beat_bytes;
    const uint64_t first =
        cmd == tlm::TLM_READ_COMMAND ? timing_.read_latency_cycles : timing_.write_latency_cycles;
    return first + (beats > 0 ? beats - 1 : 0);
}

uint64_t ddr::access_cycles(unsigned, tlm::tlm_command cmd, uint64_t offset, unsigned len) {
    uint64_t n = nominal_cycles(cmd, len);
    if (timing_.row_model) {
        // Row-interleaved banks: consecutive rows fall in consecutive banks. A burst stays in
        // the row of its first byte (AXI bursts do not cross 4 KB; rows are larger).
        const uint64_t row_index = offset / timing_.row_bytes;
        const unsigned bank = static_cast<unsigned>(row_index % timing_.banks);
        const auto row = static_cast<int64_t>(row_index / timing_.banks);
        if (open_row_[bank] != row) {
            n += timing_.row_miss_cycles;
            ++counter("row_misses");
            open_row_[bank] = row;
        }
    }
    return n;
}

} // namespace lnt::models
