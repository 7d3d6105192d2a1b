#pragma once
/// Communicator over Open MPI (target exozero_learning_mpi, built when CMake finds MPI). Run
/// with `mpirun -np N program`; as root Open MPI also needs --allow-run-as-root.
#include "learning/communicator.h"

namespace exo::learning {

class MpiCommunicator final : public Communicator {
 public:
  /// Initialises MPI unless it already is (argc/argv may be null); finalises at destruction if
  /// it initialised. Uses MPI_COMM_WORLD.
  MpiCommunicator(int* argc, char*** argv);
  ~MpiCommunicator() override;
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return m_rank; }
  int size() const override { return m_size; }
  void allreduceSum(double* data, std::size_t n) override;
  void allreduceSum(float* data, std::size_t n) override;
  void broadcast(double* data, std::size_t n) override;
  void broadcast(float* data, std::size_t n) override;

 private:
  int m_rank{0}, m_size{1};
  bool m_owned{false};
};

}  // namespace exo::learning
