lnt_add_gtest(ddr LABEL models SOURCES test_ddr.cpp LIBS lnt_models SYSTEMC)
