lnt_add_gtest(microblaze LABEL models SOURCES test_microblaze.cpp LIBS lnt_models lnt_config SYSTEMC)
