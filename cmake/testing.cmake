# Tests: GoogleTest cases discovered by CTest, each case its own process (SystemC cannot restart a
# simulation in one process).
enable_testing()
include(GoogleTest)

# The flags of every test unit (and of the targets that precompile the tests' headers, which must
# match them; see compile_time.cmake). A test's own code sets up and checks; what it measures
# runs in the libraries, compiled at the build type's level. So the test sources are optimised
# less: Release -O1, Asan -O0 (still instrumented), which halves their compile time.
function(lnt_test_compile_settings target)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1> $<$<CONFIG:Asan>:-O0>)
    target_compile_definitions(${target} PRIVATE
        LNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        LNT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endfunction()

# lnt_add_gtest(<name> LABEL <label> SOURCES <files...> LIBS <targets...> [SYSTEMC]
#               [PROPERTIES <property> <value>...])
#   Builds test_<name>; CTest names each case <name>.<Suite>.<Case> and labels it <label>;
#   PROPERTIES are more test properties of every case (FIXTURES_REQUIRED, ...). COST: a fresh
#   build has no timings yet, and ctest -j starts the cases in descending COST, then in order;
#   the long cases get one so that they start first and do not run alone at the end (the
#   sanitizer suite ended with v1_parameters' 61 s on one core).
#   SYSTEMC: link the SystemC test main (sc_main running the tests, SystemC warnings and errors
#   turned into test failures) instead of gtest_main.
function(lnt_add_gtest name)
    cmake_parse_arguments(T "SYSTEMC" "LABEL" "SOURCES;LIBS;PROPERTIES" ${ARGN})
    add_executable(test_${name} ${T_SOURCES})
    if(T_SYSTEMC)
        target_link_libraries(test_${name} PRIVATE lnt_sc_test_main ${T_LIBS})
        # sc_main lives in a static library that nothing references before libsystemc does.
        target_link_options(test_${name} PRIVATE "LINKER:--undefined=sc_main")
    else()
        target_link_libraries(test_${name} PRIVATE GTest::gtest_main ${T_LIBS})
    endif()
    target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/tests)
    lnt_test_compile_settings(test_${name})
    set_property(GLOBAL APPEND PROPERTY LNT_GTEST_TARGETS test_${name})
    gtest_discover_tests(test_${name}
        TEST_PREFIX "${name}."
        PROPERTIES LABELS "${T_LABEL}" ENVIRONMENT "SC_COPYRIGHT_MESSAGE=DISABLE" ${T_PROPERTIES}
        DISCOVERY_TIMEOUT 60)
endfunction()
