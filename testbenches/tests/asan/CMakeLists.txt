# Only in an Asan build (cmake/asan/asan.cmake): SystemC programs that throw after a thread
# terminated, run with every sanitizer report sent to a directory that must stay empty.
if(LNT_ASAN)
    add_executable(fiber_stacks_probe fiber_stacks_probe.cpp)
    target_link_libraries(fiber_stacks_probe PRIVATE lnt_systemc)
    # Its entry is sc_main, called by libsystemc's main: keep libsystemc linked.
    target_link_options(fiber_stacks_probe PRIVATE "LINKER:--no-as-needed")
    lnt_add_gtest(asan LABEL asan SOURCES test_fiber_stacks.cpp)
    target_compile_definitions(test_asan PRIVATE
        FIBER_STACKS_PROBE="$<TARGET_FILE:fiber_stacks_probe>")
    add_dependencies(test_asan fiber_stacks_probe)
endif()
