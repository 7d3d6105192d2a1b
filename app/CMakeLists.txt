find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(exozero main.cpp)
target_link_libraries(exozero PRIVATE exozero_core exozero_human_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
