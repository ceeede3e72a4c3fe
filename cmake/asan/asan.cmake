# CMAKE_BUILD_TYPE=Asan (AddressSanitizer + UndefinedBehaviorSanitizer): LNT_ASAN is set, and
# lnt_asan_setup(), called once every target exists, links systemc_fiber_stacks.cpp (it
# corrects SystemC's stack-switch annotations; see its header) into every executable and leaves
# the benchmark, which no test runs, out of `all` (build it with --target). Other build types
# get none of this.
string(TOUPPER "${CMAKE_BUILD_TYPE}" lnt_build_type)
if(lnt_build_type STREQUAL "ASAN")
    set(LNT_ASAN ON)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        # clang links its sanitizer runtime statically by default; systemc_fiber_stacks.cpp
        # must come ahead of the runtime's definitions in symbol lookup and reach them through
        # dlsym(RTLD_NEXT), as with GCC's libasan.so: so the shared runtime, found by rpath.
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-runtime-dir
                        OUTPUT_VARIABLE lnt_clang_runtime_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
        add_link_options(-shared-libasan "LINKER:-rpath,${lnt_clang_runtime_dir}")
    endif()
    add_library(lnt_asan_fiber_stacks OBJECT ${CMAKE_CURRENT_LIST_DIR}/systemc_fiber_stacks.cpp)
    # The hooks must not be instrumented: ASan would call them from within themselves.
    target_compile_options(lnt_asan_fiber_stacks PRIVATE -fno-sanitize=all)
    target_link_libraries(lnt_asan_fiber_stacks INTERFACE ${CMAKE_DL_LIBS} Threads::Threads)
else()
    set(LNT_ASAN OFF)
endif()

# Every executable defined in `dir` and below it.
function(lnt_asan_link_fiber_stacks dir)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target ${targets})
        get_target_property(type ${target} TYPE)
        if(type STREQUAL "EXECUTABLE")
            target_link_libraries(${target} PRIVATE lnt_asan_fiber_stacks)
        endif()
    endforeach()
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(subdir ${subdirs})
        lnt_asan_link_fiber_stacks(${subdir})
    endforeach()
endfunction()

function(lnt_asan_setup)
    if(NOT LNT_ASAN)
        return()
    endif()
    lnt_asan_link_fiber_stacks(${PROJECT_SOURCE_DIR})
    if(TARGET dsp48e1_eval_bench)
        set_target_properties(dsp48e1_eval_bench PROPERTIES EXCLUDE_FROM_ALL ON)
    endif()
endfunction()
