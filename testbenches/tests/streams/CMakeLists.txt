lnt_add_gtest(streams LABEL streams SOURCES test_streams.cpp LIBS lnt_streams lnt_opencv)
