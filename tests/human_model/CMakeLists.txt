exozero_add_test(NAME test_human_model
  SOURCES test_anthropometry.cpp test_muscles.cpp
  LIBS exozero_human_model)
