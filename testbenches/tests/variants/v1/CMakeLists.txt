lnt_add_gtest(v1 LABEL variants SOURCES test_v1.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
# The camera ring's stall and drop policies behind V1 (issue 7, section 7).
lnt_add_gtest(v1_camera_ring LABEL variants SOURCES test_v1_camera_ring.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
# Every V1 parameter doubled one at a time must change the run or be listed with its reason
# (issue 7, section 8); its own target so it can run alone (about a minute on 2 cores).
lnt_add_gtest(v1_parameters LABEL variants SOURCES test_parameter_effect.cpp
    LIBS lnt_testbench SYSTEMC PROPERTIES COST 1000)
# A PU's use_div selects the divider option set's measured loop table (issue 13): PU1's S4
# against the cycles loop-costs.csv predicts, default and divider.
lnt_add_gtest(v1_pu_option_sets LABEL variants SOURCES test_pu_option_sets.cpp
    LIBS lnt_testbench SYSTEMC)
