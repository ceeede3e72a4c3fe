lnt_add_gtest(v1 LABEL variants SOURCES test_v1.cpp LIBS lnt_testbench SYSTEMC)
