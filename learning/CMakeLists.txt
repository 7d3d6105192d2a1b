# learning: Eigen neural networks (LSTM, attention, heads), Adam, PPO. Depends on core and Eigen
# only; it knows nothing of exoskeletons (docs/architecture.md "The libraries").
add_library(exozero_learning
  layers.cpp action_map.cpp network.cpp ppo_loss.cpp optim.cpp normalizer.cpp
  keyvalue_file.cpp policy.cpp ppo.cpp cmaes.cpp)
target_include_directories(exozero_learning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_learning PUBLIC exozero_core Eigen3::Eigen Threads::Threads)
# The project strips -DNDEBUG for Simbody's sake (docs/architecture.md "Facts about the dependencies"); that would leave Eigen's
# bounds assertions on in every inner loop here. This library never touches Simbody, so turn
# Eigen's assertions off in its own translation units (the hot code is all in .cpp files).
target_compile_definitions(exozero_learning PRIVATE EIGEN_NO_DEBUG)

# Multi-machine training (MpiAdam pattern) when MPI is available; a separate target so the core
# library never needs MPI.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_library(exozero_learning_mpi mpi_communicator.cpp)
  target_link_libraries(exozero_learning_mpi PUBLIC exozero_learning MPI::MPI_CXX)
  set(EXOZERO_LEARNING_MPI ON PARENT_SCOPE)
  set(EXOZERO_MPIEXEC "${MPIEXEC_EXECUTABLE}" PARENT_SCOPE)
else()
  message(STATUS "MPI not found: exozero_learning_mpi is not built")
endif()

# GCC 12 reports -W(maybe-)uninitialized inside avx512fintrin.h (_mm512_undefined_ps/pd used by
# Eigen's AVX-512 packet code) when built with -march=native; a known false positive in the
# compiler's own intrinsics header, not in our code. PUBLIC: every target that instantiates
# Eigen's AVX-512 code through these headers (tests, benchmarks) hits the same false positive.
if(EXOZERO_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(exozero_learning PUBLIC -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
