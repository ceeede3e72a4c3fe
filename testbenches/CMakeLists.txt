# The image-stream testbench (shared by every variant), then the tests.
add_library(lnt_testbench STATIC testbench/testbench.cpp testbench/reports.cpp testbench/faults.cpp)
target_include_directories(lnt_testbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lnt_testbench PUBLIC lnt_variants lnt_streams lnt_core nlohmann_json::nlohmann_json)
# Reports run once a frame, faults once a run (their hooks once a fault fires).
lnt_cold_sources(testbench/reports.cpp testbench/faults.cpp)

add_library(lnt_sc_test_main STATIC tests/support/sc_test_main.cpp)
target_link_libraries(lnt_sc_test_main PUBLIC GTest::gtest lnt_systemc)
if(NOT LNT_FUZZ)
    add_subdirectory(tests)
endif()
# The fuzz harnesses: libFuzzer executables with LNT_FUZZ, else corpus replays in the suite.
add_subdirectory(fuzz)
