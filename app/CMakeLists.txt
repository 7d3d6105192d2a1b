add_executable(exozero main.cpp commands_exo.cpp)
target_link_libraries(exozero PRIVATE exozero_exo_model exozero_meshes exozero_scenarios CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_precompile_headers(exozero REUSE_FROM exozero_exo_model)
