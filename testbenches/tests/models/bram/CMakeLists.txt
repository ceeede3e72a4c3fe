lnt_add_gtest(bram LABEL models SOURCES test_bram.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
