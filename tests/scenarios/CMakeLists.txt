find_package(assimp REQUIRED)
exozero_add_test(NAME test_scenarios
  SOURCES test_metrics.cpp test_loader.cpp test_runs.cpp test_export_gltf.cpp test_paper_ordering.cpp
          test_plots.cpp test_tune.cpp test_scenario_format.cpp test_sweep.cpp test_strap_analysis.cpp
          test_training.cpp test_motion_file.cpp test_realistic_defaults.cpp test_run_path.cpp test_urdf_scenarios.cpp test_faults.cpp
          test_streaming.cpp test_series_h5.cpp
  LIBS exozero_scenarios assimp::assimp)
target_precompile_headers(test_scenarios REUSE_FROM exozero_exo_model)
# The libFuzzer targets (the scenario loader among them) are in tests/fuzz/.
# Its own binary: it interposes malloc (tests/common/alloc_counter.h).
exozero_add_test(NAME test_scenarios_step_alloc SOURCES test_step_alloc.cpp LIBS exozero_scenarios)
target_precompile_headers(test_scenarios_step_alloc REUSE_FROM exozero_exo_model)
