# Everything under src/ is plain C++17: no SystemC here, except that lnt-sim stops a running
# simulation on a signal (cli/interrupt.cpp).
# Config files are TOML (toml++, Debian's shared library); the command line is CLI11's.
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
add_library(lnt_config STATIC config/params.cpp)
target_include_directories(lnt_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(lnt_config PRIVATE tomlplusplus::tomlplusplus)

file(GLOB LNT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lnt/*.cpp)
if(LNT_CORE_SOURCES)
    add_library(lnt_core STATIC ${LNT_CORE_SOURCES})
    target_link_libraries(lnt_core PUBLIC lnt_config Eigen3::Eigen)
endif()

# OpenCV's image and video codecs, in a plugin the streams load when they first decode or write
# a file (streams/codecs.hpp): linking them costs every process 0.25-0.3 s of CPU at start. It
# is built next to lnt-sim, where the loader looks first.
add_library(lnt_codecs MODULE codecs/plugin.cpp)
target_include_directories(lnt_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lnt_codecs PRIVATE lnt_opencv)

file(GLOB LNT_STREAM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/streams/*.cpp)
if(LNT_STREAM_SOURCES)
    add_library(lnt_streams STATIC ${LNT_STREAM_SOURCES})
    target_link_libraries(lnt_streams PUBLIC lnt_core lnt_opencv_core ${CMAKE_DL_LIBS})
    target_compile_definitions(lnt_streams PRIVATE
        LNT_CODECS_BUILD_PATH="$<TARGET_FILE:lnt_codecs>"
        LNT_CODECS_FILE_NAME="$<TARGET_FILE_NAME:lnt_codecs>")
    add_dependencies(lnt_streams lnt_codecs)
endif()

file(GLOB LNT_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp)
if(LNT_REPORT_SOURCES)
    add_library(lnt_report STATIC ${LNT_REPORT_SOURCES})
    target_link_libraries(lnt_report PUBLIC lnt_core lnt_streams nlohmann_json::nlohmann_json
                          PRIVATE ZLIB::ZLIB)
endif()

# What lnt-sim and the sweep both use: the signal state and the child processes' bookkeeping.
add_library(lnt_cli_support STATIC cli/children.cpp cli/interrupt.cpp)
target_include_directories(lnt_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Stopping a running simulation with sc_stop is the one SystemC use under src/; it is a library
# of its own so that the sweep (and its tests, which have no sc_main) link without SystemC.
add_library(lnt_cli_simulation STATIC cli/simulation_interrupter.cpp)
target_link_libraries(lnt_cli_simulation PUBLIC lnt_cli_support lnt_systemc)

file(GLOB LNT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM LNT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/children.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/simulation_interrupter.cpp)
if(LNT_CLI_SOURCES)
    add_executable(lnt-sim ${LNT_CLI_SOURCES})
    target_link_libraries(lnt-sim PRIVATE lnt_cli_simulation lnt_report lnt_streams lnt_core
                                          CLI11::CLI11)
    target_compile_definitions(lnt-sim PRIVATE LNT_SIM_VERSION="${PROJECT_VERSION}")
    # lnt_testbench (testbenches/) is linked from the top-level CMakeLists, once it exists.
endif()

# lnt-sim sweep (src/sweep/): the plan, the cache, the point processes, the results. It
# checks for signals and counts CPUs with lnt_cli_support.
add_library(lnt_sweep STATIC
    sweep/cache.cpp sweep/campaign.cpp sweep/pareto.cpp sweep/plan.cpp sweep/results.cpp
    sweep/runner.cpp sweep/slurm.cpp sweep/sweep.cpp)
target_link_libraries(lnt_sweep PUBLIC lnt_report lnt_cli_support nlohmann_json::nlohmann_json)
target_compile_definitions(lnt_sweep PRIVATE LNT_SIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(lnt-sim PRIVATE lnt_sweep)
lnt_cold_code(lnt_config lnt_report lnt_cli_support lnt-sim lnt_sweep)
