lnt_add_gtest(axi LABEL models SOURCES test_axi.cpp LIBS lnt_models SYSTEMC)
