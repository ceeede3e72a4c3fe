lnt_add_gtest(ddr LABEL models SOURCES test_ddr.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
