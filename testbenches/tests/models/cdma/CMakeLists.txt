lnt_add_gtest(cdma LABEL models SOURCES test_cdma.cpp LIBS lnt_models SYSTEMC)
