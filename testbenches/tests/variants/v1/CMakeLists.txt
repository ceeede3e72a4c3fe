lnt_add_gtest(v1 LABEL variants SOURCES test_v1.cpp test_v1_conformance.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
# The camera ring's stall and drop policies behind V1 (issue 7, section 7).
lnt_add_gtest(v1_camera_ring LABEL variants SOURCES test_v1_camera_ring.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
