exozero_add_test(NAME test_exo_model
  SOURCES test_kinematics.cpp test_dynamics.cpp test_params_io.cpp test_actuator_model.cpp test_nominal_errors.cpp test_nominal_recursive.cpp
          test_urdf_import.cpp test_urdf_export.cpp
  LIBS exozero_exo_model)
target_precompile_headers(test_exo_model REUSE_FROM exozero_exo_model)
# The URDF import is checked against Orocos KDL built from the same file (tests only; Debian's
# orocos_kdl config gives the bare library name and no imported target) and against urdfdom's own
# model, which the test reads to build the KDL tree.
find_package(orocos_kdl REQUIRED CONFIG)
target_link_libraries(test_exo_model PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model)
target_compile_definitions(test_exo_model PRIVATE
  EXOZERO_URDF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}/urdf")
