lnt_add_gtest(dsp48e1 LABEL models SOURCES test_dsp48e1.cpp test_dsp48e1_cycle.cpp LIBS lnt_models)
