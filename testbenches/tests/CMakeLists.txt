# Tests mirror the source layout: tests/<folder> covers src/<folder>, models/<family> and so on.
foreach(dir config lnt streams report cli sweep testbench asan)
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

find_package(Python3 COMPONENTS Interpreter)

# scripts/figures.py on a 2-frame V1 run: the stage figure and the schedule, as PNG and SVG
# (with a Python that has matplotlib: setup.sh installs Debian's for /usr/bin/python3).
foreach(py ${Python3_EXECUTABLE} /usr/bin/python3)
    execute_process(COMMAND ${py} -c "import matplotlib" RESULT_VARIABLE no_matplotlib
        OUTPUT_QUIET ERROR_QUIET)
    if(no_matplotlib EQUAL 0)
        set(LNT_PLOT_PYTHON ${py})
        break()
    endif()
endforeach()
if(LNT_PLOT_PYTHON)
    set(fig_dir ${CMAKE_CURRENT_BINARY_DIR}/figures-run)
    add_test(NAME scripts.figures
        COMMAND sh -c "rm -rf '${fig_dir}' && '$<TARGET_FILE:lnt-sim>' run --variant v1 --frames 2 --out '${fig_dir}' > /dev/null && '${LNT_PLOT_PYTHON}' '${PROJECT_SOURCE_DIR}/scripts/figures.py' '${fig_dir}'")
    set_tests_properties(scripts.figures PROPERTIES LABELS scripts
        PASS_REGULAR_EXPRESSION "wrote [^\n]*stages.png, [^\n]*stages.svg\nwrote [^\n]*schedule-v1.png")
    # On a sweep of two depths x two processing-unit counts (V1, 1 frame a point): the Pareto
    # plot, then the depth and the unit-scaling figures the points support, and no clock one.
    set(sweep_dir ${CMAKE_CURRENT_BINARY_DIR}/figures-sweep)
    add_test(NAME scripts.figures_sweep
        COMMAND sh -c "rm -rf '${sweep_dir}' && '$<TARGET_FILE:lnt-sim>' sweep --variant v1 --frames 1 --grid input=synthetic:1:depth=16,synthetic:1:depth=1024 --grid v1.ps_units=1,2 --out '${sweep_dir}' > /dev/null && '${LNT_PLOT_PYTHON}' '${PROJECT_SOURCE_DIR}/scripts/figures.py' '${sweep_dir}'")
    set_tests_properties(scripts.figures_sweep PROPERTIES LABELS scripts
        PASS_REGULAR_EXPRESSION "^wrote [^\n]*pareto.png, [^\n]*pareto.svg\nwrote [^\n]*depth.png, [^\n]*depth.svg\nwrote [^\n]*scaling-units.png, [^\n]*scaling-units.svg\n$")
endif()
