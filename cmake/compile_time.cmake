# What keeps the build affordable on two cores (CI builds it twice: Release, then ASan + UBSan).
#
# Precompiled headers: SystemC's and GoogleTest's headers take 2-3.5 CPU-s to parse in every unit
# that includes them, more than many units' own code. LNT_PCH=OFF builds without them (to check
# that every unit includes what it uses).
option(LNT_PCH "Precompile the SystemC and GoogleTest headers" ON)
if(LNT_FUZZ)
    set(LNT_PCH OFF)
endif()

set(lnt_pch_std_headers <algorithm> <cstdint> <functional> <map> <memory> <string> <vector>)
set(lnt_pch_systemc_headers <systemc> <tlm>)

# lnt_precompile_systemc(<target>): a library whose units mostly include SystemC gets its own
# precompiled SystemC and standard headers.
function(lnt_precompile_systemc target)
    if(LNT_PCH)
        target_precompile_headers(${target} PRIVATE ${lnt_pch_std_headers} ${lnt_pch_systemc_headers})
    endif()
endfunction()

# lnt_cold_code(<targets...>): code that runs once a run or once a command (the command line,
# reports, sweeps, configuration) is optimised less: Release -O1, Asan -O0 (still instrumented).
# The simulation itself (models, variants, the testbench's run loop, streams, the algorithm)
# keeps the build type's level.
set(lnt_cold_options $<$<CONFIG:Release>:-O1> $<$<CONFIG:Asan>:-O0>)
function(lnt_cold_code)
    foreach(target ${ARGN})
        target_compile_options(${target} PRIVATE ${lnt_cold_options})
    endforeach()
endfunction()
# lnt_cold_sources(<files...>): the same for sources of a library that is otherwise hot (call
# it in the directory that adds them).
function(lnt_cold_sources)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "${lnt_cold_options}")
endfunction()

# Does `target` link SystemC, directly or through the libraries it links?
function(lnt_links_systemc target result)
    set(pending ${target})
    set(seen)
    while(pending)
        list(POP_FRONT pending item)
        if(item STREQUAL "lnt_systemc")
            set(${result} TRUE PARENT_SCOPE)
            return()
        endif()
        if(NOT TARGET ${item} OR item IN_LIST seen)
            continue()
        endif()
        list(APPEND seen ${item})
        get_target_property(type ${item} TYPE)
        set(links)
        if(NOT type STREQUAL "INTERFACE_LIBRARY")
            get_target_property(links ${item} LINK_LIBRARIES)
        endif()
        get_target_property(interface_links ${item} INTERFACE_LINK_LIBRARIES)
        foreach(link ${links} ${interface_links})
            if(link AND NOT link MATCHES "-NOTFOUND$" AND NOT link MATCHES "^\\$<")
                list(APPEND pending ${link})
            endif()
        endforeach()
    endwhile()
    set(${result} FALSE PARENT_SCOPE)
endfunction()

# lnt_precompile_test_headers(): called once every test exists (lnt_add_gtest records them).
# Every test unit reuses one of two precompiled headers, GoogleTest's or GoogleTest's and
# SystemC's (a unit that does not link SystemC cannot include it: its headers reference the
# library), each built once by a target with the tests' flags. -Werror=invalid-pch: a header the
# compiler would silently not use fails the build instead.
function(lnt_precompile_test_headers)
    if(NOT LNT_PCH)
        return()
    endif()
    get_property(tests GLOBAL PROPERTY LNT_GTEST_TARGETS)
    set(donor_source ${CMAKE_CURRENT_BINARY_DIR}/lnt_test_pch.cpp)
    file(WRITE ${donor_source} "// The precompiled headers' own unit; nothing to compile.\n")
    foreach(kind gtest systemc)
        set(donor lnt_test_pch_${kind})
        add_library(${donor} OBJECT ${donor_source})
        target_link_libraries(${donor} PRIVATE GTest::gtest)
        set(headers <gtest/gtest.h> ${lnt_pch_std_headers})
        if(kind STREQUAL "systemc")
            target_link_libraries(${donor} PRIVATE lnt_systemc)
            list(APPEND headers ${lnt_pch_systemc_headers})
        endif()
        lnt_test_compile_settings(${donor})
        target_precompile_headers(${donor} PRIVATE ${headers})
        target_compile_options(${donor} PRIVATE -Werror=invalid-pch)
    endforeach()
    foreach(test ${tests})
        lnt_links_systemc(${test} with_systemc)
        if(with_systemc)
            target_precompile_headers(${test} REUSE_FROM lnt_test_pch_systemc)
        else()
            target_precompile_headers(${test} REUSE_FROM lnt_test_pch_gtest)
        endif()
        target_compile_options(${test} PRIVATE -Werror=invalid-pch)
    endforeach()
endfunction()

# The linker: lld where it is installed (setup.sh installs it), which links a test executable in
# about a fifth of GNU ld's CPU time. LNT_LLD=OFF links with the compiler's default.
option(LNT_LLD "Link with lld where it is installed" ON)
if(LNT_LLD)
    include(CheckCXXSourceCompiles)
    set(CMAKE_REQUIRED_LINK_OPTIONS -fuse-ld=lld)
    check_cxx_source_compiles("int main() { return 0; }" LNT_HAVE_LLD)
    unset(CMAKE_REQUIRED_LINK_OPTIONS)
    if(LNT_HAVE_LLD)
        add_link_options(-fuse-ld=lld)
    endif()
endif()
