lnt_add_gtest(common LABEL models SOURCES test_common.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
