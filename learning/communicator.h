#pragma once
/// Collective operations PPO needs across processes (the OpenAI-Baselines MpiAdam pattern:
/// parameters broadcast at start, gradients averaged with Allreduce, normaliser statistics
/// combined). LocalCommunicator is the single-process no-op; MpiCommunicator (mpi_communicator.h,
/// target exozero_learning_mpi, built when MPI is found) does it with Open MPI.
#include <cstddef>

namespace exo::learning {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// In-place element-wise sum over all ranks.
  virtual void allreduceSum(double* data, std::size_t n) = 0;
  virtual void allreduceSum(float* data, std::size_t n) = 0;
  /// In-place broadcast from rank 0.
  virtual void broadcast(double* data, std::size_t n) = 0;
  virtual void broadcast(float* data, std::size_t n) = 0;
};

class LocalCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allreduceSum(double*, std::size_t) override {}
  void allreduceSum(float*, std::size_t) override {}
  void broadcast(double*, std::size_t) override {}
  void broadcast(float*, std::size_t) override {}
};

}  // namespace exo::learning
