exozero_add_test(NAME test_coupling SOURCES test_straps.cpp test_world.cpp test_sensors.cpp test_plant.cpp test_urdf_world.cpp test_rk2.cpp test_cuff_loads.cpp
                 LIBS exozero_coupling exozero_control)
target_precompile_headers(test_coupling REUSE_FROM exozero_exo_model)
