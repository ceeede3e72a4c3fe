// Calibration harness of the firmware's own loops (loop_costs.hpp's firmware_loop entries): the
// HAL routines and firmware loops that variants/common (bsp.cpp, pu0_firmware.cpp,
// processing_firmware.cpp) model, written as the MicroBlaze firmware's C++ would be, compiled
// with the firmware's flags and run under qemu-microblazeel (scripts/microblaze-calibrate.py).
//
// Each measured call is a function of its own (noinline) between two marker nops
// (`lnt_call_begin_<n>`, `lnt_call_end_<n>`, as harness.cpp's), and before it the harness
// prints what the call does (`case <loop> <trips> <segments> <sources>`), so the script can fit
// each loop's instructions per trip over calls of several sizes. Local memory is plain memory
// (the LMB: the firmware's buffers, the LUT), so mb-gcc may turn a copy loop into a library
// call; device registers (M_AXI_DP) are volatile. Two pieces cannot run in Linux user mode:
// the interrupt handler's prologue and epilogue (rtid and the MSR restore are privileged) and a
// poll round that is not the last (no device changes the register); the script counts those
// from the linked ELF's disassembly (`lnt_interrupt_handler`, `poll32`'s loop).
#include "linux_syscall.hpp" // beside this file: the calibration builds with -I src only
#include "lnt/lut_words.hpp"
#include "lnt/types.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace {

// ---- output: Linux's write under qemu-microblazeel (linux_syscall.hpp) -----------------------

void print_case(const char* loop, uint32_t trips, uint32_t segments, uint32_t sources) {
    char line[96];
    std::size_t n = 0;
    const auto text = [&](const char* s) {
        while (*s && n < sizeof line - 12) line[n++] = *s++;
    };
    const auto number = [&](uint32_t v) {
        char digits[10];
        int d = 0;
        do {
            digits[d++] = char('0' + v % 10);
            v /= 10;
        } while (v);
        line[n++] = ' ';
        while (d) line[n++] = digits[--d];
    };
    text("case ");
    text(loop);
    number(trips);
    number(segments);
    number(sources);
    line[n++] = '\n';
    linux_syscall(4, 1, long(line), long(n));
}

__attribute__((always_inline)) inline void call_begin() {
    asm volatile("lnt_call_begin_%=:\n\tnop" : :);
}
__attribute__((always_inline)) inline void call_end() {
    asm volatile("lnt_call_end_%=:\n\tnop" : :);
}

// ---- the firmware's loops ---------------------------------------------------------------------

// A word copy between local buffers (pu0_firmware.cpp: a row pair into the decimation window).
__attribute__((noipa)) void copy_words(uint32_t* to, const uint32_t* from, uint32_t words) {
    for (uint32_t w = 0; w < words; ++w) to[w] = from[w];
}

// The mask rows above the horizon cleared (processing_firmware.cpp, S10).
__attribute__((noipa)) void clear_words(uint32_t* to, uint32_t words) {
    for (uint32_t w = 0; w < words; ++w) to[w] = 0;
}

// A strided copy: `segments` runs of `words`, each at its own stride on both sides
// (pu0_firmware.cpp: a row's strip segments into the partition buffer; T_S's mask blocks).
__attribute__((noipa)) void copy_segments(uint32_t* to, uint32_t to_stride, const uint32_t* from,
                                          uint32_t from_stride, uint32_t segments, uint32_t words) {
    for (uint32_t s = 0; s < segments; ++s)
        for (uint32_t w = 0; w < words; ++w) to[s * to_stride + w] = from[s * from_stride + w];
}

// The LUT in local memory, slot by slot, in lut_words.hpp's layout (lut_words.cpp's
// serialize_lut / deserialize_lut, on the local memory's words instead of a std::vector: the
// firmware has no exceptions and reads the words where they are; det(CMS) is int128.hpp's two
// 64-bit words, low first, as the host's four 32-bit words).
void put64(uint32_t* w, int64_t v) {
    w[0] = uint32_t(uint64_t(v));
    w[1] = uint32_t(uint64_t(v) >> 32);
}
int64_t get64(const uint32_t* w) {
    return int64_t(uint64_t(w[0]) | uint64_t(w[1]) << 32);
}

__attribute__((noipa)) void store_lut(const lnt::learned_model* lut, int slots, uint32_t* mem) {
    for (int s = 0; s < slots; ++s) {
        const lnt::learned_model& l = lut[s];
        uint32_t* w = mem + std::size_t(s) * lnt::lut_slot_words;
        w[0] = l.used ? 1 : 0;
        for (int c = 0; c < 3; ++c) w[1 + c] = uint32_t(l.mu[c]);
        put64(w + 4, l.w);
        for (int i = 0; i < 6; ++i) put64(w + 6 + 2 * i, l.acms.e[i]);
        put64(w + 18, int64_t(l.dcms.low_word()));
        put64(w + 20, int64_t(l.dcms.high_word()));
        for (int i = 0; i < 6; ++i) put64(w + 22 + 2 * i, l.cms.e[i]);
    }
}

__attribute__((noipa)) void load_lut(const uint32_t* mem, int slots, lnt::learned_model* lut) {
    for (int s = 0; s < slots; ++s) {
        const uint32_t* w = mem + std::size_t(s) * lnt::lut_slot_words;
        lnt::learned_model& l = lut[s];
        l.used = w[0] != 0;
        for (int c = 0; c < 3; ++c) l.mu[c] = int32_t(w[1 + c]);
        l.w = get64(w + 4);
        for (int i = 0; i < 6; ++i) l.acms.e[i] = get64(w + 6 + 2 * i);
        l.dcms = lnt::i128::from_words(uint64_t(get64(w + 20)), uint64_t(get64(w + 18)));
        for (int i = 0; i < 6; ++i) l.cms.e[i] = get64(w + 22 + 2 * i);
    }
}

// poll32 (microblaze.hpp): a device register read until (value & mask) == want.
__attribute__((noipa)) uint32_t poll32(const volatile uint32_t* reg, uint32_t mask, uint32_t want) {
    for (;;) {
        const uint32_t v = *reg;
        if ((v & mask) == want) return v;
    }
}

// The interrupt controller (models/intc, XIntc's registers) and the PU's sources, as bsp.cpp's
// sleep_on handles them: IPR read once, each pending source cleared at its device, then all
// acknowledged at once in IAR.
struct intc_registers {
    uint32_t isr, ipr, ier, iar, sie, cie, ivr, mer;
};
struct irq_source {
    uint32_t mask;          // 1 << its input
    volatile uint32_t* ack; // the device's register that clears it
    uint32_t ack_value;
};
volatile intc_registers* intc;
irq_source sources[8];
unsigned source_count;

__attribute__((noipa)) void dispatch_interrupts() {
    const uint32_t pending = intc->ipr;
    for (unsigned i = 0; i < source_count; ++i)
        if (pending & sources[i].mask) *sources[i].ack = sources[i].ack_value;
    if (pending) intc->iar = pending;
}

} // namespace

// The handler the vector at 0x10 branches to: mb-gcc saves what the call may clobber and MSR,
// and returns with rtid. Never called here (user mode); counted from the disassembly.
extern "C" __attribute__((interrupt_handler, used)) void lnt_interrupt_handler() {
    dispatch_interrupts();
}

namespace {

template <class Call>
__attribute__((noinline)) void measured(const char* loop, uint32_t trips, uint32_t segments,
                                        uint32_t n_sources, Call&& call) {
    print_case(loop, trips, segments, n_sources);
    call_begin();
    call();
    call_end();
}

// Buffers in .bss, word aligned as the firmware's local regions are.
uint32_t source_words[4096], target_words[4096];
constexpr int lut_slots = 16;
lnt::learned_model lut_in[lut_slots], lut_out[lut_slots];
uint32_t lut_mem[lut_slots * lnt::lut_slot_words];
intc_registers intc_block;
uint32_t device_registers[8];

int run() {
    for (uint32_t i = 0; i < 4096; ++i) source_words[i] = i * 2654435761u;
    // Whole 16-byte blocks, as the firmware's rows and strip segments are.
    for (uint32_t words : {16u, 48u, 160u, 480u, 960u, 2048u})
        measured("copy_element", words, 1, 0,
                 [&] { copy_words(target_words, source_words, words); });
    // The clear compiles to newlib's memset, 16 bytes a trip and then a word a trip: whole
    // blocks, and blocks with 1-3 words left over (the mask rows of S10 are 5 words a row).
    for (uint32_t words : {16u, 48u, 160u, 480u, 960u, 2048u, 17u, 50u, 163u, 482u, 963u})
        measured("clear", words, 1, 0, [&] { clear_words(target_words, words); });
    for (uint32_t segments : {1u, 2u, 4u, 8u})
        for (uint32_t words : {16u, 40u, 80u, 160u})
            measured("copy_segment", segments * words, segments, 0, [&] {
                copy_segments(target_words, words + 8, source_words, words, segments, words);
            });

    for (int s = 0; s < lut_slots; ++s) {
        lnt::learned_model& l = lut_in[s];
        l.used = s % 3 != 0;
        l.mu = {s * 7 - 40, s * 11, 255 - s};
        l.w = (int64_t(s) << 33) + s;
        for (int i = 0; i < 6; ++i) {
            l.cms.e[i] = int64_t(s + 1) * (i + 1) * -123457;
            l.acms.e[i] = int64_t(s + 3) * (i + 2) * 987654321;
        }
        l.dcms = lnt::i128(l.acms.e[0]) * lnt::i128(l.acms.e[1]);
    }
    for (int slots : {1, 2, 4, 8, 16}) {
        const uint32_t words = uint32_t(slots) * lnt::lut_slot_words;
        measured("lut_store", words, uint32_t(slots), 0,
                 [&] { store_lut(lut_in, slots, lut_mem); });
        measured("lut_load", words, uint32_t(slots), 0, [&] { load_lut(lut_mem, slots, lut_out); });
        for (int s = 0; s < slots; ++s)
            if (!(lut_out[s] == lut_in[s])) return 3; // the round trip must give the LUT back
    }

    // The last round of a poll: the register already holds what is wanted.
    device_registers[0] = 0x2;
    uint32_t polled = 0;
    measured("poll_round", 1, 1, 0, [&] { polled = poll32(&device_registers[0], 0x2, 0x2); });
    if (polled != 0x2) return 4;

    intc = &intc_block;
    for (unsigned n = 1; n <= 6; ++n)
        for (unsigned pending = 1; pending <= n; ++pending) {
            source_count = n;
            for (unsigned i = 0; i < n; ++i)
                sources[i] = {1u << (2 * i), &device_registers[i], 1u << i};
            // The pending sources spread over the table, the first always among them.
            uint32_t ipr = 0;
            for (unsigned k = 0; k < pending; ++k) ipr |= 1u << (2 * (k * n / pending));
            intc_block.ipr = ipr;
            measured("irq_dispatch", pending, 1, n, [] { dispatch_interrupts(); });
            if (intc_block.iar != ipr) return 5;
        }
    return 0;
}

} // namespace

int main() {
    return run();
}
