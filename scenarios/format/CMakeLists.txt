# scenarios/format: the scenario file format (docs/architecture.md "The run path"): the loader (YAML, --set
# overrides, the resolved scenario as JSON) and the time functions (muParser expressions).
find_package(muparser REQUIRED CONFIG)
add_library(exozero_scenario_format scenario.cpp time_function.cpp motion_file.cpp)
target_include_directories(exozero_scenario_format PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_scenario_format PUBLIC exozero_coupling exozero_control muparser::muparser
                      nlohmann_json::nlohmann_json)
target_precompile_headers(exozero_scenario_format REUSE_FROM exozero_exo_model)
