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
# --backend slurm on a single-node Slurm of this machine, which the fixture starts
# (scripts/slurm-local.sh; exit 77, a skip, where Slurm cannot run: the cases then skip saying
# why) and stops once the cases are done.
set(lnt_slurm_dir ${CMAKE_CURRENT_BINARY_DIR}/slurm-local)
add_test(NAME sweep_slurm.start
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh start ${lnt_slurm_dir})
set_tests_properties(sweep_slurm.start PROPERTIES FIXTURES_SETUP slurm SKIP_RETURN_CODE 77
                                                  LABELS sweep)
add_test(NAME sweep_slurm.stop
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh stop ${lnt_slurm_dir})
set_tests_properties(sweep_slurm.stop PROPERTIES FIXTURES_CLEANUP slurm LABELS sweep)
lnt_add_gtest(sweep_slurm LABEL sweep SOURCES test_sweep_slurm.cpp
              PROPERTIES FIXTURES_REQUIRED slurm COST 200)
target_compile_definitions(test_sweep_slurm PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>"
                                                    LNT_SLURM_DIR="${lnt_slurm_dir}")
add_dependencies(test_sweep_slurm lnt-sim)
# Soft-error campaigns: the draws and the table in-process, then small campaigns and single
# upsets of V1 through the real binary, and the campaign figure (scripts/figures.py).
lnt_add_gtest(sweep_campaign LABEL sweep SOURCES test_sweep_campaign.cpp
    LIBS lnt_sweep lnt_opencv nlohmann_json::nlohmann_json)
target_compile_definitions(test_sweep_campaign PRIVATE LNT_SIM_BINARY="$<TARGET_FILE:lnt-sim>")
add_dependencies(test_sweep_campaign lnt-sim)
