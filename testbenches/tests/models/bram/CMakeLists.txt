lnt_add_gtest(bram LABEL models SOURCES test_bram.cpp LIBS lnt_models SYSTEMC)
