// Run under mpirun with 2 ranks (ctest does): every rank trains on its own rollouts with
// gradients averaged by Allreduce; afterwards the ranks must hold bit-identical parameters and
// normaliser statistics while their rollouts differed. Own main (MPI must wrap gtest).
#include <gtest/gtest.h>

#include <cstring>

#include "learning/mpi_communicator.h"
#include "learning/ppo.h"
#include "tests/learning/test_envs.h"

namespace exo::learning {
namespace {

MpiCommunicator* g_comm = nullptr;

/// 1 if the buffer differs from rank 0's on any rank.
int differsFromRankZero(const double* data, std::size_t n) {
  std::vector<double> root(data, data + n);
  g_comm->broadcast(root.data(), n);
  double differs = std::memcmp(root.data(), data, n * sizeof(double)) != 0 ? 1.0 : 0.0;
  g_comm->allreduceSum(&differs, 1);
  return differs > 0 ? 1 : 0;
}

TEST(PpoMpi, RanksHoldIdenticalParametersAfterUpdatesOnDifferentData) {
  ASSERT_EQ(g_comm->size(), 2);
  PpoConfig c;
  c.seed = 5;
  c.network.inputDim = 4;
  c.network.window = 3;
  c.network.actionDim = 2;
  c.network.lstmHidden = 8;
  c.network.dense = {8};
  c.numWorkers = 2;
  c.stepsPerWorker = 64;
  c.minibatchSize = 32;
  c.epochs = 2;
  c.totalUpdates = 2;
  PpoTrainer t(c, [](int) { return std::make_unique<testing::PointMassReach>(); }, g_comm);
  const Eigen::VectorXd initial = t.network().params();
  const auto stats = t.train();
  const Eigen::VectorXd& p = t.network().params();
  EXPECT_GT((p - initial).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(differsFromRankZero(p.data(), static_cast<std::size_t>(p.size())), 0);
  const Eigen::VectorXd mean = t.normalizer().mean(), var = t.normalizer().var();
  EXPECT_EQ(differsFromRankZero(mean.data(), static_cast<std::size_t>(mean.size())), 0);
  EXPECT_EQ(differsFromRankZero(var.data(), static_cast<std::size_t>(var.size())), 0);
  // The ranks' own rollouts were different (otherwise the check above proves nothing).
  double reward = stats[0].meanReward;
  EXPECT_EQ(differsFromRankZero(&reward, 1), 1);
  EXPECT_EQ(stats.back().totalSteps, 2LL * 2 * 2 * 64);  // updates * ranks * workers * steps
}

}  // namespace
}  // namespace exo::learning

int main(int argc, char** argv) {
  exo::learning::MpiCommunicator comm(&argc, &argv);
  exo::learning::g_comm = &comm;
  ::testing::InitGoogleTest(&argc, argv);
  if (comm.rank() != 0) {  // one rank prints
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  double failed = RUN_ALL_TESTS() != 0 ? 1.0 : 0.0;
  comm.allreduceSum(&failed, 1);  // fail on every rank if any rank failed
  return failed > 0 ? 1 : 0;
}
