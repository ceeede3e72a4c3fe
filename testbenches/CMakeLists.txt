add_library(lnt_sc_test_main STATIC tests/support/sc_test_main.cpp)
target_link_libraries(lnt_sc_test_main PUBLIC GTest::gtest lnt_systemc)
add_subdirectory(tests)
