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

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# OpenCV: only core, imgproc, imgcodecs and videoio. Their -dev packages ship no CMake config
# (that comes with the umbrella libopencv-dev, which pulls in GTK and Qt), so find them directly.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(lnt_opencv INTERFACE)
target_include_directories(lnt_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(module core imgproc imgcodecs videoio)
    find_library(OPENCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
    target_link_libraries(lnt_opencv INTERFACE ${OPENCV_${module}_LIBRARY})
endforeach()

find_package(GTest REQUIRED)
find_package(benchmark QUIET)
