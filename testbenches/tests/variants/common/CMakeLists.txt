# Every registered variant: bit-exact on the streams and conformance vectors.
lnt_add_gtest(every_variant LABEL variants SOURCES test_every_variant.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
