lnt_add_gtest(dsp48e1 LABEL models SYSTEMC
              SOURCES test_dsp48e1.cpp test_dsp48e1_cycle.cpp test_dsp48e1_eval.cpp
              LIBS lnt_models)

# Against yosys's DSP48E1, Verilated (cmake/verilator_dsp48e1.cmake); skips, saying why, where
# yosys or Verilator is missing.
include(${PROJECT_SOURCE_DIR}/cmake/verilator_dsp48e1.cmake)
set(configs ${CMAKE_CURRENT_SOURCE_DIR}/oracle_configs.txt)
lnt_dsp48e1_oracle(dsp48e1_oracle CONFIGS ${configs})
if(dsp48e1_oracle_MISSING)
    lnt_add_gtest(dsp48e1_diff LABEL models SYSTEMC SOURCES test_dsp48e1_diff.cpp LIBS lnt_models)
    target_compile_definitions(test_dsp48e1_diff PRIVATE
        LNT_DSP48E1_ORACLE_MISSING="${dsp48e1_oracle_MISSING}")
else()
    lnt_add_gtest(dsp48e1_diff LABEL models SYSTEMC SOURCES test_dsp48e1_diff.cpp
                  LIBS lnt_models dsp48e1_oracle)
endif()
target_compile_definitions(test_dsp48e1_diff PRIVATE LNT_DSP48E1_CONFIGS="${configs}")
# Verilator's headers call SystemC's sc_time_stamp unqualified when SystemC came first, as the
# tests' precompiled headers would make it.
set_source_files_properties(test_dsp48e1_diff.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

# ns per slice::eval() for a few configurations (not a test: run it by hand, see the source).
add_executable(dsp48e1_eval_bench dsp48e1_eval_bench.cpp)
target_link_libraries(dsp48e1_eval_bench PRIVATE lnt_models)
# Its entry is sc_main, called by libsystemc's main: link libsystemc even where nothing else
# needs it (a Release build's --as-needed would drop it).
target_link_options(dsp48e1_eval_bench PRIVATE "LINKER:--no-as-needed")
