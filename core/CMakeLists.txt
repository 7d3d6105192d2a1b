# core: basics every library shares. Depends on Eigen, fmt and yaml-cpp (the checked YAML reader
# every loader uses, so all configuration errors read the same way).
add_library(exozero_core atomic_file.cpp yaml_reader.cpp)
target_include_directories(exozero_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_core PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp)
