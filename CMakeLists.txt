cmake_minimum_required(VERSION 3.16)
project(lnt_sim VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type: Release, Debug, RelWithDebInfo, Asan" FORCE)
endif()
# Asan: AddressSanitizer + UndefinedBehaviorSanitizer, for `cmake -DCMAKE_BUILD_TYPE=Asan`.
set(CMAKE_CXX_FLAGS_ASAN "-O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined")
set(CMAKE_EXE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_ASAN "-fsanitize=address,undefined")
set(CMAKE_MODULE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined")

# LNT_FUZZ: the libFuzzer harnesses of testbenches/fuzz (clang only), every library instrumented
# for them and built with AddressSanitizer and UndefinedBehaviorSanitizer; the tests are left out.
option(LNT_FUZZ "Build the libFuzzer harnesses (testbenches/fuzz) instead of the tests" OFF)
if(LNT_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "LNT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/dependencies.cmake)
include(cmake/testing.cmake)
include(cmake/compile_time.cmake)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
include(cmake/asan/asan.cmake)

add_subdirectory(src)
add_subdirectory(models)
add_subdirectory(variants)
add_subdirectory(testbenches)
target_link_libraries(lnt-sim PRIVATE lnt_testbench)
lnt_asan_setup()
lnt_precompile_test_headers()
