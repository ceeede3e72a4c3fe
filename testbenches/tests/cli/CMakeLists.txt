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
# lnt-sim must not link OpenCV's codecs itself: their 240 libraries cost every process 0.25-0.3 s
# of CPU at start; the plugin that links them (src/codecs) is loaded when a file is decoded or
# written. The plugin's own NEEDED entries show the check can see them.
add_test(NAME cli.lnt_sim_links_no_codecs
    COMMAND sh -c "! readelf -d \"$1\" | grep -E 'NEEDED.*opencv_(imgcodecs|videoio)' &&
                   readelf -d \"$2\" | grep -q 'NEEDED.*opencv_imgcodecs' &&
                   readelf -d \"$2\" | grep -q 'NEEDED.*opencv_videoio'"
            sh $<TARGET_FILE:lnt-sim> $<TARGET_FILE:lnt_codecs>)
set_tests_properties(cli.lnt_sim_links_no_codecs PROPERTIES LABELS cli)
