/* The few system hooks newlib and libstdc++ link against, for the harness under
   qemu-microblazeel: a fixed heap (deterministic, no brk), exit through the Linux exit call,
   and nothing else (the harness writes its output with its own write call). */
#include <errno.h>
#include <stddef.h>
#include <sys/stat.h>

static char heap[32 << 20];
static size_t heap_used;

void* _sbrk(ptrdiff_t increment) {
    if (increment < 0 || (size_t)increment > sizeof heap - heap_used) {
        errno = ENOMEM;
        return (void*)-1;
    }
    void* start = heap + heap_used;
    heap_used += (size_t)increment;
    return start;
}

void _exit(int status) {
    register int r12 __asm__("r12") = 1;
    register int r5 __asm__("r5") = status;
    __asm__ volatile("brki r14, 0x8" : : "r"(r12), "r"(r5));
    for (;;) {
    }
}

int _kill(int pid, int sig) {
    (void)pid;
    (void)sig;
    errno = EINVAL;
    return -1;
}
int _getpid(void) {
    return 1;
}
int _write(int fd, const void* buf, size_t n) {
    (void)fd;
    (void)buf;
    (void)n;
    errno = ENOSYS;
    return -1;
}
int _read(int fd, void* buf, size_t n) {
    (void)fd;
    (void)buf;
    (void)n;
    errno = ENOSYS;
    return -1;
}
int _close(int fd) {
    (void)fd;
    return -1;
}
int _lseek(int fd, int offset, int whence) {
    (void)fd;
    (void)offset;
    (void)whence;
    return -1;
}
int _fstat(int fd, struct stat* st) {
    (void)fd;
    st->st_mode = S_IFCHR;
    return 0;
}
int _isatty(int fd) {
    (void)fd;
    return 1;
}
