lnt_add_gtest(fsl LABEL models SOURCES test_fsl.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
