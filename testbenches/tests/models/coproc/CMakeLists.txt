lnt_add_gtest(coproc LABEL models SOURCES test_rgbfil.cpp LIBS lnt_models SYSTEMC)
