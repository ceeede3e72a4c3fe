# The plan, cache keys, Pareto front and results files, in-process (no point runs).
lnt_add_gtest(sweep_plan LABEL sweep SOURCES test_sweep_plan.cpp LIBS lnt_sweep)
# lnt-sim sweep as users run it: the real binary, 2-frame points of V1 on the synthetic input.
lnt_add_gtest(sweep LABEL sweep SOURCES test_sweep.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_sweep lnt-sim)
# Tied keys and the input as grid dimensions: the plan in-process, then a small sweep of V1.
lnt_add_gtest(sweep_axes LABEL sweep SOURCES test_sweep_axes.cpp
    LIBS lnt_sweep nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep_axes PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_sweep_axes lnt-sim)
