lnt_add_gtest(fsl LABEL models SOURCES test_fsl.cpp LIBS lnt_models SYSTEMC)
