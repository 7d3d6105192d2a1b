find_package(nlohmann_json REQUIRED)
exozero_add_test(NAME test_human_model
  SOURCES test_anthropometry.cpp test_muscles.cpp test_motor_control.cpp test_population.cpp
  LIBS exozero_human_model nlohmann_json::nlohmann_json)
