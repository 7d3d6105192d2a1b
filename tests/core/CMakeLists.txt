exozero_add_test(NAME test_core SOURCES test_atomic_file.cpp test_yaml_reader.cpp test_rng.cpp test_parallel.cpp test_serial_chain.cpp test_statistics.cpp
                 LIBS exozero_core exozero_simbody)
