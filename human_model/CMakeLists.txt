# human_model: the human arm (anthropometry, Simbody builder, Hill-type muscles, motor control,
# population sampler, subject YAML). docs/architecture.md "The human arm". meshes/ is not linked yet (no meshes
# library exists; segment inertias come from de Leva's tables).
find_package(nlohmann_json REQUIRED)
add_library(exozero_human_model
  human_params.cpp
  muscle_geometry.cpp
  muscle_model.cpp
  human_builder.cpp
  static_optimization.cpp
  motor_control.cpp
  impedance.cpp
  population.cpp
  subject_io.cpp
  human_report.cpp
  human_chain.cpp
  arm_forces.cpp
  arm_dynamics.cpp)
target_link_libraries(exozero_human_model
  PUBLIC exozero_core exozero_meshes exozero_simbody yaml-cpp
  PRIVATE nlohmann_json::nlohmann_json)
