# Variant V3: what only V3 has (PU0 as V2's, the elements' control protocol, faults in their
# memories and on their mailboxes, their statistics).
lnt_add_gtest(v3 LABEL variants SOURCES test_v3.cpp LIBS lnt_testbench SYSTEMC)
