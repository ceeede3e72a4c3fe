# Runs the real lnt-sim binary, so the test depends on it and is told where it is; lnt_report
# for the summary's side-by-side table with a made-up second variant.
lnt_add_gtest(cli LABEL cli SOURCES test_cli.cpp
    LIBS lnt_report lnt_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_cli lnt-sim)
# The signal handling of lnt-sim (src/cli/interrupt.cpp) against a real simulation: a signal
# stops it inside a frame.
lnt_add_gtest(cli_interrupt LABEL cli SOURCES test_interrupt.cpp
    LIBS lnt_cli_simulation lnt_testbench SYSTEMC)
