// Counts what qemu-microblazeel executed, by class, between the harness's markers, from its log
// (`-d nochain,exec,in_asm`): each translated block's instructions (the `IN:` listing), then a
// `Trace` line for every execution of a block (nochain: every one is logged). The blocks'
// listings, in the order they ran, are the executed instructions. The calibration's hot loop
// (scripts/microblaze-calibrate.py), here because Python took minutes for it; logging blocks
// rather than single instructions (-singlestep) makes QEMU's log about 7 times shorter.
//
// Usage: trace_count TABLE LOG
//   TABLE: one line per instruction address of the ELF, `address kind ...` in hex/decimal:
//            `A c n`    a non-branch of class c (index in the script's COLUMNS), n = 1 for a nop
//            `B k s n`  a branch: k = 1 conditional, s = 1 with a delay slot, n as above
//            `M e`      a marker nop: e = -1 call begin, -2 call end, else a loop index
//   LOG:   the log (a FIFO QEMU writes to). A log of single instructions (-singlestep, no
//          in_asm) counts the same: each Trace line then starts a block of one.
// Output: per marker executed, `e` and the counts of the segment before it (columns as the
// script's COLUMNS: the classes, then delay_slot, delay_slot_nop).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace {

// Column indices, as in scripts/microblaze-calibrate.py's COLUMNS.
constexpr int branch_taken = 6, branch_taken_unfilled = 7, branch_not_taken = 8, delay_slot = 11,
              delay_slot_nop = 12, columns = 13;

struct instruction {
    enum kind_t : uint8_t { plain, branch, marker } kind = plain;
    int cls = 0; // plain: its class column
    bool conditional = false, has_slot = false, is_nop = false;
    int event = 0; // marker: its event
};

[[noreturn]] void fail(const char* what, const char* detail) {
    std::fprintf(stderr, "trace_count: %s%s\n", what, detail);
    std::exit(1);
}

std::unordered_map<uint32_t, instruction> read_table(const char* path) {
    std::FILE* f = std::fopen(path, "r");
    if (!f) fail("cannot read table ", path);
    std::unordered_map<uint32_t, instruction> table;
    char kind[4];
    unsigned long address;
    while (std::fscanf(f, "%lx %3s", &address, kind) == 2) {
        instruction in;
        int a = 0, b = 0, c = 0;
        if (kind[0] == 'A' && std::fscanf(f, "%d %d", &a, &b) == 2 && a >= 0 && a < columns) {
            in.cls = a;
            in.is_nop = b;
        } else if (kind[0] == 'B' && std::fscanf(f, "%d %d %d", &a, &b, &c) == 3) {
            in.kind = instruction::branch;
            in.conditional = a;
            in.has_slot = b;
            in.is_nop = c;
        } else if (kind[0] == 'M' && std::fscanf(f, "%d", &a) == 1) {
            in.kind = instruction::marker;
            in.event = a;
        } else {
            fail("malformed table line in ", path);
        }
        table[uint32_t(address)] = in;
    }
    std::fclose(f);
    if (table.empty()) fail("empty table ", path);
    return table;
}

// The PC of a `Trace 0: 0x... [flags/pc/...]` line; false for other lines.
bool pc_of(const char* line, uint32_t& pc) {
    if (std::strncmp(line, "Trace", 5) != 0) return false;
    const char* p = std::strchr(line, '[');
    if (!p || !(p = std::strchr(p, '/'))) return false;
    pc = uint32_t(std::strtoul(p + 1, nullptr, 16));
    return true;
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s TABLE LOG\n", argv[0]);
        return 2;
    }
    const auto table = read_table(argv[1]);
    std::FILE* log = std::fopen(argv[2], "r");
    if (!log) fail("cannot read log ", argv[2]);
    static char buffer[1 << 20];
    std::setvbuf(log, buffer, _IOFBF, sizeof buffer);

    uint64_t counts[columns] = {};
    // The conditional branch whose outcome the next instruction after its slot tells.
    bool pending = false, pending_slot = false, slot_next = false;
    int pending_stage = 0;
    uint32_t pending_pc = 0;
    const auto execute = [&](uint32_t pc) {
        if (pending) {
            if (pending_slot && pending_stage == 0) {
                pending_stage = 1;
            } else {
                const uint32_t fallthrough = pending_pc + (pending_slot ? 8 : 4);
                ++counts[pc == fallthrough ? branch_not_taken
                                           : (pending_slot ? branch_taken : branch_taken_unfilled)];
                pending = false;
            }
        }
        const auto it = table.find(pc);
        if (it == table.end()) {
            std::fprintf(stderr, "trace_count: executed address %#x is not in the table\n", pc);
            std::exit(1);
        }
        const instruction& in = it->second;
        if (in.kind == instruction::marker) {
            std::printf("%d", in.event);
            for (uint64_t& n : counts) {
                std::printf(" %llu", static_cast<unsigned long long>(n));
                n = 0;
            }
            std::printf("\n");
            return;
        }
        if (slot_next) {
            ++counts[delay_slot];
            counts[delay_slot_nop] += in.is_nop;
            slot_next = false;
        }
        if (in.kind == instruction::branch) {
            if (in.conditional) {
                pending = true;
                pending_pc = pc;
                pending_slot = in.has_slot;
                pending_stage = 0;
            } else {
                ++counts[in.has_slot ? branch_taken : branch_taken_unfilled];
            }
            slot_next = in.has_slot;
        } else {
            ++counts[in.cls];
        }
    };

    std::unordered_map<uint32_t, std::vector<uint32_t>> blocks; // first address -> addresses
    std::vector<uint32_t>* listing = nullptr; // the block whose IN: listing is being read
    char line[512];
    while (std::fgets(line, sizeof line, log)) {
        const std::size_t len = std::strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n') { // a long line: skip its rest
            int ch;
            while ((ch = std::fgetc(log)) != EOF && ch != '\n') {
            }
        }
        if (std::strncmp(line, "IN:", 3) == 0) {
            listing = nullptr;
            continue;
        }
        if (line[0] == '0' && line[1] == 'x') { // `0x00000050:  imm 3` of an IN: listing
            const uint32_t address = uint32_t(std::strtoul(line + 2, nullptr, 16));
            if (!listing) {
                listing = &blocks[address];
                listing->clear();
            }
            listing->push_back(address);
            continue;
        }
        listing = nullptr;
        uint32_t pc;
        if (!pc_of(line, pc)) continue;
        const auto block = blocks.find(pc);
        if (block != blocks.end()) {
            for (uint32_t address : block->second) execute(address);
        } else if (blocks.empty()) {
            execute(pc); // -singlestep without in_asm: the line is the instruction
        } else {
            std::fprintf(stderr, "trace_count: block at %#x ran before its IN: listing\n", pc);
            return 1;
        }
    }
    std::fclose(log);
    return std::fflush(stdout) == 0 ? 0 : 1;
}
