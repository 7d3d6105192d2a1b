#include "learning/mpi_communicator.h"

#include <mpi.h>

#include <climits>

#include "core/error.h"

namespace exo::learning {

namespace {
void check(int rc, const char* what) {
  EXO_DEMAND(rc == MPI_SUCCESS, "{} failed with MPI error {}", what, rc);
}
int count(std::size_t n) {
  EXO_DEMAND(n <= static_cast<std::size_t>(INT_MAX), "MPI message of {} elements is too long", n);
  return static_cast<int>(n);
}
}  // namespace

MpiCommunicator::MpiCommunicator(int* argc, char*** argv) {
  int initialized = 0;
  check(MPI_Initialized(&initialized), "MPI_Initialized");
  if (!initialized) {
    check(MPI_Init(argc, argv), "MPI_Init");
    m_owned = true;
  }
  check(MPI_Comm_rank(MPI_COMM_WORLD, &m_rank), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &m_size), "MPI_Comm_size");
}

MpiCommunicator::~MpiCommunicator() {
  if (m_owned) MPI_Finalize();
}

void MpiCommunicator::allreduceSum(double* data, std::size_t n) {
  check(MPI_Allreduce(MPI_IN_PLACE, data, count(n), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD),
        "MPI_Allreduce");
}
void MpiCommunicator::allreduceSum(float* data, std::size_t n) {
  check(MPI_Allreduce(MPI_IN_PLACE, data, count(n), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD),
        "MPI_Allreduce");
}
void MpiCommunicator::broadcast(double* data, std::size_t n) {
  check(MPI_Bcast(data, count(n), MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
}
void MpiCommunicator::broadcast(float* data, std::size_t n) {
  check(MPI_Bcast(data, count(n), MPI_FLOAT, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

}  // namespace exo::learning
