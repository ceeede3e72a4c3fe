/* Entry of the calibration harness under qemu-microblazeel (Linux user mode): the loader has
   set the stack pointer (r1) and cleared .bss; the small-data anchors are the linker script's.
   main's return value is the exit status (system call exit: r12 = 1, status in r5). */
    .text
    .globl _start
_start:
    addik   r13, r0, _SDA_BASE_
    addik   r2, r0, _SDA2_BASE_
    brlid   r15, main
    nop
    addk    r5, r3, r0
    addik   r12, r0, 1
    brki    r14, 0x8
