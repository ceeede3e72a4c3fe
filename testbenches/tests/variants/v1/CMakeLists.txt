lnt_add_gtest(v1 LABEL variants SOURCES test_v1.cpp test_v1_conformance.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
