exozero_add_test(NAME test_meshes
                 SOURCES test_mass_properties.cpp
                 LIBS exozero_meshes)
