# Precompiled headers: the third-party headers most translation units include, each 1-2 s of
# CPU to parse per unit (SystemC with TLM-2.0, GoogleTest, nlohmann/json, a few of the standard
# library's), parsed once per build into a header that targets with the same flags share
# (REUSE_FROM). Three of them:
#   lnt_models' (SystemC): the models, variants and testbench libraries;
#   lnt_sc_test_main's (SystemC, GoogleTest, JSON): the SystemC tests (lnt_add_gtest SYSTEMC);
#   lnt_test_pch's (GoogleTest, JSON): the other tests, which must not see SystemC (<systemc>
#   makes a unit need libsystemc).
# -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON builds without them (what a unit includes must suffice).
set(lnt_pch_std <algorithm> <array> <cstdint> <cstdlib> <filesystem> <fstream> <functional>
                <map> <memory> <set> <sstream> <string> <vector>)
set(lnt_pch_systemc ${CMAKE_CURRENT_LIST_DIR}/pch/systemc.hpp)
set(lnt_pch_tests <gtest/gtest.h> <nlohmann/json.hpp>)

add_library(lnt_test_pch OBJECT EXCLUDE_FROM_ALL ${CMAKE_CURRENT_LIST_DIR}/pch/empty.cpp)
target_link_libraries(lnt_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json)
target_precompile_headers(lnt_test_pch PRIVATE ${lnt_pch_tests} ${lnt_pch_std})

# Test executable `target` (lnt_add_gtest): the SystemC tests' header or the plain one.
function(lnt_test_precompiled_headers target systemc)
    if(systemc)
        target_precompile_headers(${target} REUSE_FROM lnt_sc_test_main)
    else()
        target_precompile_headers(${target} REUSE_FROM lnt_test_pch)
    endif()
endfunction()

# The libraries', once they exist (from the top-level CMakeLists, after its subdirectories).
function(lnt_library_precompiled_headers)
    target_precompile_headers(lnt_models PRIVATE ${lnt_pch_systemc} ${lnt_pch_std})
    foreach(library lnt_variants lnt_testbench)
        if(TARGET ${library})
            target_precompile_headers(${library} REUSE_FROM lnt_models)
        endif()
    endforeach()
    # Verilator's headers, included after SystemC's, take the oracle for a SystemC model (it is
    # not one) and fail to compile: the oracle's test includes them before SystemC.
    if(TARGET test_dsp48e1_diff)
        set_target_properties(test_dsp48e1_diff PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
    endif()
    target_link_libraries(lnt_sc_test_main PRIVATE nlohmann_json::nlohmann_json)
    target_precompile_headers(lnt_sc_test_main PRIVATE
        ${lnt_pch_systemc} ${lnt_pch_tests} ${lnt_pch_std})
endfunction()
