# Runs the real lnt-sim binary, so the test depends on it and is told where it is.
lnt_add_gtest(cli LABEL cli SOURCES test_cli.cpp
    LIBS lnt_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_cli lnt-sim)
