# Tests mirror the source layout: tests/<folder> covers src/<folder>, models/<family> and so on.
foreach(dir config lnt streams report cli sweep testbench)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
# One CMakeLists.txt per model family, so each family's tests are added by its own folder.
file(GLOB LNT_MODEL_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/models/*)
foreach(dir ${LNT_MODEL_TEST_DIRS})
    if(EXISTS ${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
# One CMakeLists.txt per variant, likewise.
file(GLOB LNT_VARIANT_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/variants/*)
foreach(dir ${LNT_VARIANT_TEST_DIRS})
    if(EXISTS ${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()

# scripts/: the schedule plot on the committed V1 baseline (frames 0-2: 13 spans a frame on
# PU0, PU1, PU2, PU3).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
    add_test(NAME scripts.plot_schedule
        COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/plot-schedule.py
            ${PROJECT_SOURCE_DIR}/traces/v1/synthetic-1.stages.csv --frames 0:2
            -o ${CMAKE_CURRENT_BINARY_DIR}/schedule.svg)
    set_tests_properties(scripts.plot_schedule PROPERTIES LABELS scripts
        PASS_REGULAR_EXPRESSION "wrote .*schedule.svg: 39 spans on 4 units")
endif()
