lnt_add_gtest(intc LABEL models SOURCES test_intc.cpp LIBS lnt_models SYSTEMC)
