find_package(assimp REQUIRED)
exozero_add_test(NAME test_scenarios
  SOURCES test_metrics.cpp test_loader.cpp test_runs.cpp test_export_gltf.cpp test_paper_ordering.cpp
          test_plots.cpp test_tune.cpp test_scenario_format.cpp test_sweep.cpp test_strap_analysis.cpp
  LIBS exozero_scenarios assimp::assimp)
target_precompile_headers(test_scenarios REUSE_FROM exozero_exo_model)

# libFuzzer on the scenario loader: only with -DEXOZERO_FUZZ=ON and clang++ (see the top-level
# CMakeLists.txt). ctest runs it for a bounded number of inputs from the corpus.
if(EXOZERO_FUZZ)
  add_executable(fuzz_scenario_loader fuzz_scenario_loader.cpp)
  target_link_libraries(fuzz_scenario_loader PRIVATE exozero_scenarios)
  target_link_options(fuzz_scenario_loader PRIVATE -fsanitize=fuzzer)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
  # New inputs go to the first directory (in the build tree); the shipped corpus is read only.
  add_test(NAME fuzz_scenario_loader
           COMMAND fuzz_scenario_loader -runs=2000 -max_len=4096 -timeout=10
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)
endif()
