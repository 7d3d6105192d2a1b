# core: basics every library shares. Depends on Eigen, fmt and yaml-cpp (the checked YAML reader
# every loader uses, so all configuration errors read the same way).
# libyaml (Debian libyaml-dev) parses every configuration text a second time: the strict YAML 1.2
# checks in front of yaml-cpp 0.7's leniencies (core/yaml_strict.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)
add_library(exozero_core atomic_file.cpp yaml_reader.cpp yaml_strict.cpp statistics.cpp)
target_include_directories(exozero_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_core PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp PRIVATE PkgConfig::LIBYAML)
