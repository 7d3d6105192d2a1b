add_executable(exozero main.cpp commands_exo.cpp commands_bench.cpp commands_scenarios.cpp)
target_link_libraries(exozero PRIVATE exozero_scenarios exozero_control exozero_coupling
                      exozero_human_model exozero_exo_model exozero_meshes CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_precompile_headers(exozero REUSE_FROM exozero_exo_model)
