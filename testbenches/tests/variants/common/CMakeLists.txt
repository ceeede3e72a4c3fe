# Every registered variant: bit-exact on the streams and conformance vectors.
lnt_add_gtest(every_variant LABEL variants SOURCES test_every_variant.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
# PU0's S1 with its RGBfil co-processors (V2, V3): the fused row against the HAL path.
lnt_add_gtest(pu0_rgbfil LABEL variants SOURCES test_pu0_rgbfil.cpp LIBS lnt_variants SYSTEMC)
