lnt_add_gtest(microblaze LABEL models SOURCES test_microblaze.cpp LIBS lnt_models lnt_config SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
