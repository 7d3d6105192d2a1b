# scenarios/run: the run path (docs/architecture.md "Design decisions"): one controller (or the human alone) on the
# world of a scenario, a control period at a time; the trained gain policy's binding.
add_library(exozero_run plan.cpp episode.cpp runner.cpp learned_policy.cpp recorder.cpp run_metrics.cpp run_result.cpp run_recorder.cpp)
target_include_directories(exozero_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_run PUBLIC exozero_scenario_format exozero_coupling exozero_control exozero_learning)
target_precompile_headers(exozero_run REUSE_FROM exozero_exo_model)
# The shipped policies (compare and evaluate use policies/aitsmc_default.policy by default).
target_compile_definitions(exozero_run PRIVATE EXOZERO_POLICY_DIR="${PROJECT_SOURCE_DIR}/policies")
