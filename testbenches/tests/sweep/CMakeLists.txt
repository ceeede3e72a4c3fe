# The plan, cache keys, Pareto front and results files, in-process (no point runs).
lnt_add_gtest(sweep_plan LABEL sweep SOURCES test_sweep_plan.cpp LIBS lnt_sweep)
# lnt-sim sweep as users run it: the real binary, 2-frame points of V1 on the synthetic input.
lnt_add_gtest(sweep LABEL sweep SOURCES test_sweep.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_sweep lnt-sim)
# Soft-error campaigns: the draws and the table in-process, then small campaigns and single
# upsets of V1 through the real binary, and the campaign figure (scripts/figures.py).
lnt_add_gtest(sweep_campaign LABEL sweep SOURCES test_sweep_campaign.cpp
    LIBS lnt_sweep lnt_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep_campaign PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_sweep_campaign lnt-sim)
