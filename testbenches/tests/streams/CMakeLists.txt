lnt_add_gtest(streams LABEL streams SOURCES test_streams.cpp test_depth.cpp
    LIBS lnt_streams lnt_opencv)
# S2 and S5 against synthetic:SEED:depth=N on every registered variant.
lnt_add_gtest(depth_every_variant LABEL variants SOURCES test_depth_every_variant.cpp
    LIBS lnt_testbench SYSTEMC)
