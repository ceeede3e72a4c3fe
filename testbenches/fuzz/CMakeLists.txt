# libFuzzer harnesses, one per parser a user feeds (README, "Fuzzing"). With -DLNT_FUZZ=ON (clang)
# each is fuzz_<name>, linked with libFuzzer; in the normal build each is fuzz_replay_<name>,
# which runs the committed corpus corpus/<name>/ once (CTest fuzz.<name>, label fuzz).
#
# lnt_fuzz_harness(<name> LIBS <targets...>): the harness <name>.cpp and the libraries it needs.
add_custom_target(fuzzers)
if(NOT LNT_FUZZ)
    # The replays' shared main, compiled once for all of them.
    add_library(lnt_fuzz_replay_main OBJECT replay_main.cpp)
endif()
function(lnt_fuzz_harness name)
    cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
    if(LNT_FUZZ)
        set(target fuzz_${name})
        add_executable(${target} ${name}.cpp)
        target_link_options(${target} PRIVATE -fsanitize=fuzzer)
        add_dependencies(fuzzers ${target})
    else()
        set(target fuzz_replay_${name})
        add_executable(${target} ${name}.cpp $<TARGET_OBJECTS:lnt_fuzz_replay_main>)
        add_test(NAME fuzz.${name}
            COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
        set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 60)
    endif()
    target_link_libraries(${target} PRIVATE ${F_LIBS})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE LNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

lnt_fuzz_harness(config_file LIBS lnt_core)
lnt_fuzz_harness(set_value LIBS lnt_config)
lnt_fuzz_harness(roi_valid LIBS lnt_streams)
lnt_fuzz_harness(inject LIBS lnt_testbench)
lnt_fuzz_harness(compare_summary LIBS lnt_report)
lnt_fuzz_harness(truth_mask LIBS lnt_streams lnt_opencv)
lnt_fuzz_harness(image_frame LIBS lnt_streams lnt_opencv)

# Each finding by name, with the error it gives now (the normal build's tests only). faults.cpp
# brings the component library, hence SystemC's test main.
if(NOT LNT_FUZZ)
    lnt_add_gtest(fuzz_regressions LABEL fuzz SYSTEMC SOURCES regressions.cpp
        LIBS lnt_config lnt_report lnt_streams lnt_testbench)
endif()
