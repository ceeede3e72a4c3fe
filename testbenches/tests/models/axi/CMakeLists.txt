lnt_add_gtest(axi LABEL models SOURCES test_axi.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
