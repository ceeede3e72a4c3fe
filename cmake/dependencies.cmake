# Every dependency is a Debian package (scripts/setup.sh installs them).

# SystemC 2.3 (with TLM-2.0): its CMake config where the install has one, else pkg-config
# (Debian ships only systemc.pc).
find_package(SystemCLanguage CONFIG QUIET)
if(SystemCLanguage_FOUND)
    add_library(lnt_systemc INTERFACE)
    target_link_libraries(lnt_systemc INTERFACE SystemC::systemc)
else()
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc>=2.3)
    add_library(lnt_systemc INTERFACE)
    target_link_libraries(lnt_systemc INTERFACE PkgConfig::SYSTEMC)
endif()
# sc_spawn for every unit that includes SystemC, not only those that define it first: one
# <systemc> for all, which its precompiled header can be (compile_time.cmake).
target_compile_definitions(lnt_systemc INTERFACE SC_INCLUDE_DYNAMIC_PROCESSES)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED) # the PNG files a run writes (src/report/png.cpp)
find_package(Threads REQUIRED)

# OpenCV: only core, imgproc, imgcodecs and videoio. Their -dev packages ship no CMake config
# (that comes with the umbrella libopencv-dev, which pulls in GTK and Qt), so find them directly.
# lnt_opencv_core is core and imgproc; lnt_opencv adds the codecs, which pull in about 240 shared
# libraries (GDAL, FFmpeg, GStreamer): only the codecs plugin (src/codecs) and tests that decode
# or write files themselves link it.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs videoio)
    find_library(OPENCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
endforeach()
add_library(lnt_opencv_core INTERFACE)
target_include_directories(lnt_opencv_core SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(lnt_opencv_core INTERFACE ${OPENCV_core_LIBRARY} ${OPENCV_imgproc_LIBRARY})
add_library(lnt_opencv INTERFACE)
target_link_libraries(lnt_opencv INTERFACE lnt_opencv_core ${OPENCV_imgcodecs_LIBRARY}
                                           ${OPENCV_videoio_LIBRARY})

find_package(GTest REQUIRED)
find_package(benchmark QUIET)
