// Corrects SystemC's stack-switch annotations for AddressSanitizer. Linked into every executable
// of a CMAKE_BUILD_TYPE=Asan build (cmake/asan/asan.cmake), and only there.
//
// Debian's libsystemc 2.3.4 announces each coroutine switch through ASan's fiber API
// (__sanitizer_start_switch_fiber), but two of its announcements are wrong:
//   1. a switch back to the main coroutine is announced as a switch to an empty stack
//      (bottom nullptr, size 0): ASan then takes (0, 0) as the main stack's bounds;
//   2. the switch away from a thread coroutine that terminates is not announced: ASan keeps
//      the dead coroutine's stack as the current one. The coroutine switched to may be one
//      never entered before (a thread that had not run yet): then no announcement at all ever
//      named its stack.
// Either way, the next C++ throw (ASan unpoisons the stack in __asan_handle_no_return) finds the
// stack pointer outside the stack ASan believes current; ASan unpoisons the memory between the
// two, or, when that is more than 64 MiB (depending on where the stacks were mapped, so only
// now and then), warns ("ASan is ignoring requested __asan_handle_no_return"), leaves stale
// poison behind, and reports false errors later on that stack.
//
// So this file defines three functions ahead of ASan's (an executable's definition comes first
// in symbol lookup) and forwards to ASan's (dlsym RTLD_NEXT):
//   - mmap records every stack SystemC creates (sc_cor_pkg_qt::create maps each coroutine's
//     stack, and that is libsystemc's only mmap call);
//   - __sanitizer_start_switch_fiber replaces the empty stack by the main thread's real stack
//     and records every other stack announced to it;
//   - __asan_handle_no_return first re-announces the stack the code is really on (the main
//     stack, or the recorded stack that holds the frame address, the most recently created or
//     entered one when memory of a freed stack was reused for another) and then calls ASan's.
// No report is hidden: ASan checks everything as before, on the right stack bounds.
//
// Only the main thread (where SystemC runs in every program here) is corrected; other threads
// reach ASan unchanged. The hooks do not allocate: the records are a fixed table, and a program
// with more coroutine stacks than it holds stops with a message naming the limit. This file is
// compiled without instrumentation, so that the hooks cannot call themselves.
#include <dlfcn.h>
#include <pthread.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {

using start_switch_fn = void (*)(void**, const void*, std::size_t);
using finish_switch_fn = void (*)(void*, const void**, std::size_t*);
using handle_no_return_fn = void (*)();
using mmap_fn = void* (*)(void*, std::size_t, int, int, int, off_t);

struct stack_range {
    const char* bottom = nullptr;
    std::size_t size = 0;
    std::uint64_t entered = 0; // record count when created or last switched to
    bool holds(const void* p) const {
        const auto* c = static_cast<const char*>(p);
        return c >= bottom && c < bottom + size;
    }
};

// A hash table by stack bottom. A stack that SystemC frees and allocates again at the same
// address keeps its slot, so what counts is distinct stack addresses: `lnt-sim run --variant
// v1`, `v2` or `v3` has 6 (counted with gdb at the end of 1-frame runs), and
// short-lived spawned threads reuse freed memory. 3,072 leaves room for far larger systems.
constexpr int table_bits = 12;
constexpr std::size_t table_size = std::size_t{1} << table_bits;
constexpr std::size_t max_stacks = table_size * 3 / 4; // keeps probe sequences short
stack_range stacks[table_size];
std::size_t stack_count = 0;
std::uint64_t records = 0; // stacks created and switches announced, in order

stack_range main_stack;
pthread_t main_thread;
bool main_stack_known = false;
const void* systemc_base = nullptr; // where libsystemc is loaded: its mmap calls create stacks

[[noreturn]] void fail(const char* message) {
    const char prefix[] = "systemc_fiber_stacks (cmake/asan/systemc_fiber_stacks.cpp): ";
    (void)!write(STDERR_FILENO, prefix, sizeof prefix - 1);
    (void)!write(STDERR_FILENO, message, std::strlen(message));
    (void)!write(STDERR_FILENO, "\n", 1);
    std::abort();
}

template <typename Function>
Function next_definition(const char* name) {
    void* f = dlsym(RTLD_NEXT, name);
    if (!f) fail("the function this one wraps is not found after it (not an ASan build?)");
    return reinterpret_cast<Function>(f);
}

start_switch_fn asan_start_switch() {
    static const auto f = next_definition<start_switch_fn>("__sanitizer_start_switch_fiber");
    return f;
}

finish_switch_fn asan_finish_switch() {
    static const auto f = next_definition<finish_switch_fn>("__sanitizer_finish_switch_fiber");
    return f;
}

// At load, on the main thread: pthread_getattr_np reads /proc and allocates, which the hooks
// must not. libsystemc is loaded by then (the executable needs it).
__attribute__((constructor)) void find_main_stack_and_systemc() {
    Dl_info systemc{};
    if (void* create = dlsym(RTLD_DEFAULT, "_ZN7sc_core13sc_cor_pkg_qt6createEmPFvPvES1_"))
        if (dladdr(create, &systemc) != 0) systemc_base = systemc.dli_fbase;
    pthread_attr_t attributes;
    if (pthread_getattr_np(pthread_self(), &attributes) != 0) return;
    void* bottom = nullptr;
    std::size_t size = 0;
    if (pthread_attr_getstack(&attributes, &bottom, &size) == 0 && size > 0) {
        main_stack.bottom = static_cast<const char*>(bottom);
        main_stack.size = size;
        main_thread = pthread_self();
        main_stack_known = true;
    }
    pthread_attr_destroy(&attributes);
}

bool on_main_thread() {
    return main_stack_known && pthread_equal(pthread_self(), main_thread);
}

void record_stack(const void* bottom, std::size_t size) {
    ++records;
    const auto address = reinterpret_cast<std::uintptr_t>(bottom);
    std::size_t slot = (address * 0x9E3779B97F4A7C15ull) >> (64 - table_bits); // Fibonacci hash
    for (;; slot = (slot + 1) % table_size) {
        stack_range& s = stacks[slot];
        if (s.bottom == bottom) break;
        if (s.bottom == nullptr) {
            if (++stack_count > max_stacks)
                fail("more distinct SystemC coroutine stacks than max_stacks: raise table_size");
            break;
        }
    }
    stacks[slot] = {static_cast<const char*>(bottom), size, records};
}

const stack_range* stack_holding(const void* address) {
    if (main_stack.holds(address)) return &main_stack;
    const stack_range* newest = nullptr;
    for (const stack_range& s : stacks)
        if (s.bottom && s.holds(address) && (!newest || s.entered > newest->entered)) newest = &s;
    return newest;
}

bool called_from_systemc(const void* return_address) {
    Dl_info caller{};
    return systemc_base && dladdr(return_address, &caller) != 0 && caller.dli_fbase == systemc_base;
}

} // namespace

// A coroutine's first entry may be unannounced (see above), so its stack is recorded here, when
// SystemC maps it.
extern "C" void* mmap(void* address, std::size_t length, int protection, int flags, int fd,
                      off_t offset) {
    static const auto next_mmap = next_definition<mmap_fn>("mmap");
    void* mapped = next_mmap(address, length, protection, flags, fd, offset);
    if (mapped != MAP_FAILED && on_main_thread() &&
        called_from_systemc(__builtin_return_address(0)))
        record_stack(mapped, length);
    return mapped;
}

extern "C" void __sanitizer_start_switch_fiber(void** fake_stack_save, const void* bottom,
                                               std::size_t size) {
    if (on_main_thread()) {
        if (bottom == nullptr && size == 0) { // SystemC's switch back to the main coroutine
            bottom = main_stack.bottom;
            size = main_stack.size;
        } else {
            record_stack(bottom, size);
        }
    }
    asan_start_switch()(fake_stack_save, bottom, size);
}

extern "C" void __asan_handle_no_return() {
    static const auto asan_handle_no_return =
        next_definition<handle_no_return_fn>("__asan_handle_no_return");
    if (records > 0 && on_main_thread()) {
        if (const stack_range* current = stack_holding(__builtin_frame_address(0))) {
            void* fake_stack = nullptr;
            asan_start_switch()(&fake_stack, current->bottom, current->size);
            asan_finish_switch()(fake_stack, nullptr, nullptr);
        }
    }
    asan_handle_no_return();
}
