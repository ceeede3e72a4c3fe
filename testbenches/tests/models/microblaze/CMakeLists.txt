lnt_add_gtest(microblaze LABEL models SOURCES test_microblaze.cpp LIBS lnt_models lnt_config SYSTEMC)
lnt_add_gtest(loop_costs LABEL models SOURCES test_loop_costs.cpp LIBS lnt_models lnt_core SYSTEMC)
lnt_add_gtest(mb_calibration LABEL models SYSTEMC SOURCES test_mb_calibration.cpp LIBS lnt_models lnt_core)
