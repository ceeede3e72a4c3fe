lnt_add_gtest(cdma LABEL models SOURCES test_cdma.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
