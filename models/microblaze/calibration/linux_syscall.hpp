// A Linux system call as qemu-microblazeel's user mode takes it (brki r14, 0x8; the number in
// r12, the arguments from r5): how the calibration programs write their counts out.
#pragma once

inline long linux_syscall(long number, long a, long b, long c) {
    register long r12 asm("r12") = number;
    register long r5 asm("r5") = a;
    register long r6 asm("r6") = b;
    register long r7 asm("r7") = c;
    register long r3 asm("r3");
    asm volatile("brki r14, 0x8" : "=r"(r3) : "r"(r12), "r"(r5), "r"(r6), "r"(r7) : "memory");
    return r3;
}
