exozero_add_test(NAME test_scenarios
  SOURCES test_metrics.cpp test_loader.cpp test_runs.cpp
  LIBS exozero_scenarios)
target_precompile_headers(test_scenarios REUSE_FROM exozero_exo_model)
