add_executable(bench_learning bench_learning.cpp)
target_link_libraries(bench_learning PRIVATE exozero_learning benchmark::benchmark)
target_compile_definitions(bench_learning PRIVATE EIGEN_NO_DEBUG)
if(EXOZERO_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(bench_learning PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)  # see learning/CMakeLists.txt
endif()
