# Variant V2: what only V2 has (the co-processors' protocols, FSL faults, V1's cycles where it
# has no co-processor).
lnt_add_gtest(v2 LABEL variants SOURCES test_v2.cpp LIBS lnt_testbench SYSTEMC)
