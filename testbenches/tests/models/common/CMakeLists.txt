lnt_add_gtest(common LABEL models SOURCES test_common.cpp LIBS lnt_models SYSTEMC)
