/* The calibration input (make_input.cpp), linked into the harness: LNT_INPUT_FILE is its
   path, a quoted string given on the command line. */
    .section .rodata
    .balign 4
    .globl lnt_input, lnt_input_end
lnt_input:
    .incbin LNT_INPUT_FILE
lnt_input_end:
