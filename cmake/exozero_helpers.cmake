# exozero_add_test(NAME name SOURCES a.cpp b.cpp LIBS lib...)
# One gtest executable per call; ctest discovers the individual tests when they run.
function(exozero_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
    EXOZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EXOZERO_SHARED_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/reference")
  gtest_discover_tests(${T_NAME} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES TIMEOUT 600)
endfunction()
