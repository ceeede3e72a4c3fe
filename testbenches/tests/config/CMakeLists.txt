lnt_add_gtest(config LABEL config SOURCES test_params.cpp LIBS lnt_config)
