// The few system and C++ runtime hooks the harness links against under qemu-microblazeel: a
// fixed heap for newlib's malloc (deterministic, no brk), exit through the Linux exit call,
// and the library parts of libstdc++ that the kernels' templates call (the toolchain installs
// libstdc++'s headers only: scripts/microblaze-toolchain.sh). Nothing here runs in a kernel
// loop but operator new/delete (K-means, S8 and S10 build vectors).
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
char heap[32 << 20];
std::size_t heap_used;
} // namespace

extern "C" {

// newlib's hooks on MicroBlaze have no leading underscore (but _exit).
void* sbrk(std::ptrdiff_t increment) {
    if (increment < 0 || std::size_t(increment) > sizeof heap - heap_used) {
        errno = ENOMEM;
        return reinterpret_cast<void*>(-1);
    }
    void* start = heap + heap_used;
    heap_used += std::size_t(increment);
    return start;
}

void _exit(int status) {
    register int r12 asm("r12") = 1;
    register int r5 asm("r5") = status;
    asm volatile("brki r14, 0x8" : : "r"(r12), "r"(r5));
    for (;;) {
    }
}

// abort() raises SIGABRT: no signals here, so it falls through to _exit.
int kill(int, int) {
    errno = EINVAL;
    return -1;
}
int getpid() {
    return 1;
}

} // extern "C"

// -fno-exceptions: running out of heap or a vector's length error ends the run.
void* operator new(std::size_t n) {
    if (void* p = std::malloc(n ? n : 1)) return p;
    std::abort();
}
void* operator new[](std::size_t n) {
    return operator new(n);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}

namespace std {
void __throw_length_error(const char*) {
    std::abort();
}
void __throw_bad_alloc() {
    std::abort();
}
void __throw_bad_array_new_length() {
    std::abort();
}
} // namespace std
