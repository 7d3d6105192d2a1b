# scenarios: scenario files (data, *.yaml) + loader + runner (one controller on the co-simulation
# world) + metrics + the controller comparison behind `exozero compare`.
find_package(muparser REQUIRED CONFIG)
add_library(exozero_scenarios time_function.cpp scenario.cpp metrics.cpp episode.cpp runner.cpp compare.cpp
            strap_analysis.cpp sweep.cpp csv_table.cpp analyze.cpp
            export_gltf.cpp plots.cpp tune.cpp)
target_include_directories(exozero_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_scenarios PUBLIC exozero_coupling exozero_control exozero_meshes muparser::muparser
                      nlohmann_json::nlohmann_json)
target_precompile_headers(exozero_scenarios REUSE_FROM exozero_exo_model)
