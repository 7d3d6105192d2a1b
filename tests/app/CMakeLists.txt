exozero_add_test(NAME test_app SOURCES test_cli.cpp test_crash_safe.cpp LIBS exozero_exo_model nlohmann_json::nlohmann_json)
target_compile_definitions(test_app PRIVATE EXOZERO_BINARY="$<TARGET_FILE:exozero>")
add_dependencies(test_app exozero)
target_precompile_headers(test_app REUSE_FROM exozero_exo_model)
if(EXOZERO_LEARNING_MPI AND EXOZERO_MPIEXEC)
  # sweep, evaluate and tune over 2 ranks against one process (as root Open MPI needs --allow-run-as-root).
  add_test(NAME app_mpi_experiments_two_ranks
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_experiments.sh $<TARGET_FILE:exozero> ${EXOZERO_MPIEXEC}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(app_mpi_experiments_two_ranks PROPERTIES TIMEOUT 600 LABELS mpi)
endif()
