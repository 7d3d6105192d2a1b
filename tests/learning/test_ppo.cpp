// PPO: GAE against its definition, learning on small tasks across seeds, memory, determinism,
// checkpoint/resume, CSV log.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "learning/ppo.h"
#include "tests/learning/test_envs.h"

namespace fs = std::filesystem;

namespace exo::learning {
namespace {

using testing::CueRecall;
using testing::Pendulum;
using testing::PointMassReach;

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

template <typename Env>
EnvironmentFactory factoryOf() {
  return [](int) { return std::make_unique<Env>(); };
}

TEST(Gae, MatchesTheDiscountedSumOfTdResidualsAcrossEpisodeEnds) {
  const int T = 7;
  const double r[T] = {1.0, -0.5, 2.0, 0.3, 0.0, 1.5, -1.0};
  const std::uint8_t done[T] = {0, 0, 1, 0, 0, 0, 0};
  const double v[T] = {0.2, 0.1, -0.3, 0.5, 0.4, -0.2, 0.9};
  const double last = 0.7, g = 0.9, l = 0.8;
  double adv[T];
  computeGae(r, done, v, last, T, g, l, adv);
  for (int t = 0; t < T; ++t) {
    // A_t = sum_k (g l)^k delta_{t+k} up to and including the episode's last step.
    double ref = 0, w = 1;
    for (int k = t; k < T; ++k) {
      const double next = k == T - 1 ? last : v[k + 1];
      ref += w * (r[k] + (done[k] ? 0.0 : g * next) - v[k]);
      if (done[k]) break;
      w *= g * l;
    }
    EXPECT_NEAR(adv[t], ref, 1e-14) << t;
  }
}

PpoConfig pointMassConfig(std::uint64_t seed) {
  PpoConfig c;
  c.seed = seed;
  c.network.inputDim = 4;
  c.network.window = 1;
  c.network.actionDim = 2;
  c.network.trunk = TrunkKind::kLastFrameMlp;
  c.network.dense = {64, 64};
  c.network.initLogStd = -0.5;
  c.numWorkers = 2;
  c.stepsPerWorker = 500;
  c.totalUpdates = 30;
  c.epochs = 10;
  c.minibatchSize = 100;
  c.learningRate = 1e-3;
  c.gamma = 0.95;
  return c;
}

PpoConfig pendulumConfig(std::uint64_t seed) {
  PpoConfig c;
  c.seed = seed;
  c.network.inputDim = 3;
  c.network.window = 1;
  c.network.actionDim = 1;
  c.network.trunk = TrunkKind::kLastFrameMlp;
  c.network.dense = {64, 64};
  c.actionBounds = {{BoundKind::kSigmoid, -Pendulum::kMaxTorque, Pendulum::kMaxTorque}};
  c.numWorkers = 2;
  c.stepsPerWorker = 1000;
  c.totalUpdates = 60;
  c.epochs = 10;
  c.minibatchSize = 200;
  c.learningRate = 1e-3;
  c.gamma = 0.97;
  c.rewardScale = 0.1;
  return c;
}

/// Seeds 1-3 in the default precision (fp32) and seed 1 in fp64.
struct LearnCase {
  std::uint64_t seed;
  Precision precision;
};
void PrintTo(const LearnCase& c, std::ostream* os) { *os << "seed " << c.seed << ", " << toString(c.precision); }
class PpoLearns : public ::testing::TestWithParam<LearnCase> {
 protected:
  PpoConfig withPrecision(PpoConfig c) const {
    c.precision = GetParam().precision;
    return c;
  }
  std::uint64_t seed() const { return GetParam().seed; }
};

TEST_P(PpoLearns, PointMassReachWithin30kSteps) {
  PpoTrainer trainer(withPrecision(pointMassConfig(seed())), factoryOf<PointMassReach>());
  const double before = trainer.evaluate(20, 99);
  trainer.train();
  const double after = trainer.evaluate(20, 99);
  std::printf("point mass seed %llu: return %.2f -> %.2f\n",
              static_cast<unsigned long long>(seed()), before, after);
  // Untrained (mean action ~0): about -41. Trained seeds 1-3 measured -7.2, -7.4, -7.1.
  EXPECT_GT(after, -10.0);
}

TEST_P(PpoLearns, PendulumSwingUpAndBalanceWithin120kSteps) {
  PpoTrainer trainer(withPrecision(pendulumConfig(seed())), factoryOf<Pendulum>());
  const double before = trainer.evaluate(20, 99);
  trainer.train();
  const double after = trainer.evaluate(20, 99);
  std::printf("pendulum seed %llu: return %.2f -> %.2f\n",
              static_cast<unsigned long long>(seed()), before, after);
  // Untrained: about -640. Trained seeds 1-3 measured -62, -49, -50.
  EXPECT_GT(after, -100.0);
}

TEST_P(PpoLearns, PointMassReachWithTheLstmAttentionPolicyWithin30kSteps) {
  // The paper's architecture (LSTM over a 4-frame window, attention, linear heads) on the same
  // task and budget as the MLP above.
  PpoConfig c = withPrecision(pointMassConfig(seed()));
  c.network.trunk = TrunkKind::kLstmAttention;
  c.network.window = 4;
  c.network.lstmHidden = 32;
  c.network.dense = {};
  PpoTrainer trainer(c, factoryOf<PointMassReach>());
  trainer.train();
  const double after = trainer.evaluate(20, 99);
  std::printf("point mass (lstm+attention) seed %llu: return %.2f\n",
              static_cast<unsigned long long>(seed()), after);
  // Untrained about -41; trained seeds 1-3 measured -9.6, -9.0, -8.9 (the MLP reaches -7.2).
  EXPECT_GT(after, -12.0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, PpoLearns,
                         ::testing::Values(LearnCase{1, Precision::kFloat32}, LearnCase{2, Precision::kFloat32},
                                           LearnCase{3, Precision::kFloat32}, LearnCase{1, Precision::kFloat64}),
                         [](const auto& info) {
                           return "seed" + std::to_string(info.param.seed) + "_" + toString(info.param.precision);
                         });

PpoConfig cueConfig(std::uint64_t seed, TrunkKind trunk) {
  PpoConfig c;
  c.seed = seed;
  c.network.inputDim = 2;
  c.network.window = CueRecall::kLength;
  c.network.actionDim = 1;
  c.network.trunk = trunk;
  c.network.lstmHidden = 16;
  c.network.dense = trunk == TrunkKind::kLastFrameMlp ? std::vector<int>{32, 32} : std::vector<int>{};
  c.network.initLogStd = -0.5;
  c.numWorkers = 2;
  c.stepsPerWorker = 256;
  c.totalUpdates = 40;
  c.epochs = 8;
  c.minibatchSize = 64;
  c.learningRate = 3e-3;
  c.gamma = 0.9;
  return c;
}

TEST(PpoMemory, LstmAttentionRecallsACueThatOnlyOlderFramesCarry) {
  // The memoryless optimum is -7 in expectation (a = 0 after step 0); the window policy can reach
  // 0. Same seeds, budget (20k steps) and optimiser for both.
  for (std::uint64_t seed : {1, 2, 3}) {
    PpoTrainer lstm(cueConfig(seed, TrunkKind::kLstmAttention), factoryOf<CueRecall>());
    PpoTrainer mlp(cueConfig(seed, TrunkKind::kLastFrameMlp), factoryOf<CueRecall>());
    lstm.train();
    mlp.train();
    const double rl = lstm.evaluate(40, 5), rm = mlp.evaluate(40, 5);
    std::printf("cue recall seed %llu: lstm+attention %.3f, memoryless %.3f\n",
                static_cast<unsigned long long>(seed), rl, rm);
    EXPECT_GT(rl, -2.0);
    EXPECT_LT(rm, -6.0);  // cannot beat -7 by more than sampling noise of 40 episodes
    EXPECT_GT(rl, rm + 4.0);
  }
}

}  // namespace
}  // namespace exo::learning

namespace exo::learning {
namespace {

PpoConfig smallLstmConfig(std::uint64_t seed) {
  PpoConfig c = pointMassConfig(seed);
  c.network.trunk = TrunkKind::kLstmAttention;
  c.network.window = 4;
  c.network.lstmHidden = 8;
  c.network.dense = {16};
  c.stepsPerWorker = 64;
  c.minibatchSize = 32;
  c.epochs = 3;
  c.totalUpdates = 4;
  c.targetKl = 0.05;
  c.loss.clipValueLoss = true;
  c.loss.entropyCoef = 0.01;
  return c;
}

bool sameParams(const ActorCritic<double>& a, const ActorCritic<double>& b) {
  return a.numParams() == b.numParams() &&
         std::memcmp(a.params().data(), b.params().data(), sizeof(double) * a.numParams()) == 0;
}

TEST(PpoDeterminism, SameSeedAndWorkersGiveIdenticalCurvesAndParameters) {
  for (int workers : {1, 3}) {
    PpoConfig c = smallLstmConfig(8);
    c.numWorkers = workers;
    PpoTrainer a(c, factoryOf<PointMassReach>()), b(c, factoryOf<PointMassReach>());
    const auto sa = a.train(), sb = b.train();
    ASSERT_EQ(sa.size(), sb.size());
    for (std::size_t k = 0; k < sa.size(); ++k)
      EXPECT_EQ(sa[k].deterministicFields(), sb[k].deterministicFields()) << "update " << k;
    EXPECT_TRUE(sameParams(a.network(), b.network())) << workers << " workers";
    // A different seed gives a different run (the comparison above can fail).
    c.seed = 9;
    PpoTrainer other(c, factoryOf<PointMassReach>());
    other.train();
    EXPECT_FALSE(sameParams(a.network(), other.network()));
  }
}

TEST(PpoOptimizerThreads, ShardedGradientsMatchOneThreadAndAreDeterministic) {
  PpoConfig c = smallLstmConfig(12);
  c.totalUpdates = 2;
  c.minibatchSize = 37;  // shards of unequal size
  {  // fp32: the same thread count gives the same run
    c.optimizerThreads = 3;
    PpoTrainer a(c, factoryOf<PointMassReach>()), b(c, factoryOf<PointMassReach>());
    a.train();
    b.train();
    EXPECT_TRUE(sameParams(a.network(), b.network()));
  }
  // Against one thread in fp64, where summation rounding stays far below the tolerance (in fp32
  // Adam's normalisation can turn a 1e-7 difference of a near-zero gradient into a full step).
  c.precision = Precision::kFloat64;
  c.optimizerThreads = 1;
  PpoTrainer one(c, factoryOf<PointMassReach>());
  one.train();
  c.optimizerThreads = 3;
  PpoTrainer three(c, factoryOf<PointMassReach>()), again(c, factoryOf<PointMassReach>());
  const auto s3 = three.train(), sa = again.train();
  for (std::size_t k = 0; k < s3.size(); ++k)
    EXPECT_EQ(s3[k].deterministicFields(), sa[k].deterministicFields()) << k;
  EXPECT_TRUE(sameParams(three.network(), again.network()));
  // Only the summation order differs from one thread: parameters agree to rounding (two updates
  // of Adam amplify a relative 1e-16 difference to about 1e-12 at most).
  const Eigen::VectorXd d = three.network().params() - one.network().params();
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((three.network().params() - PpoTrainer(c, factoryOf<PointMassReach>()).network().params())
                .cwiseAbs()
                .maxCoeff(),
            1e-6);  // and training moved them
}

void resumeEqualsAnUninterruptedRun(Precision precision) {
  const fs::path d = freshDir(std::string("ppo_ckpt_") + toString(precision));
  PpoConfig c = smallLstmConfig(4);
  c.precision = precision;
  c.numWorkers = 2;
  c.checkpointPath = d / "run.ckpt";
  c.checkpointEvery = 2;
  c.csvLog = d / "log.csv";
  PpoTrainer full(c, factoryOf<PointMassReach>());
  const auto sf = full.train();  // 4 updates; checkpoints after 2 and 4
  ASSERT_TRUE(fs::exists(c.checkpointPath));

  PpoConfig c2 = c;
  c2.checkpointPath = d / "half.ckpt";
  c2.csvLog.clear();
  c2.checkpointEvery = 0;
  std::vector<UpdateStats> sr;
  {
    PpoTrainer first(c2, factoryOf<PointMassReach>());
    sr.push_back(first.update());
    sr.push_back(first.update());
    first.saveCheckpoint(c2.checkpointPath);
  }  // the first process ends here
  PpoTrainer resumed(c2, factoryOf<PointMassReach>());
  resumed.loadCheckpoint(c2.checkpointPath);
  EXPECT_EQ(resumed.updatesDone(), 2);
  for (auto& s : resumed.train()) sr.push_back(s);
  ASSERT_EQ(sr.size(), sf.size());
  for (std::size_t k = 0; k < sf.size(); ++k)
    EXPECT_EQ(sr[k].deterministicFields(), sf[k].deterministicFields()) << "update " << k;
  EXPECT_TRUE(sameParams(resumed.network(), full.network()));
  if (precision == Precision::kFloat32) {  // the rollout network holds the fp32 master's values
    const Eigen::VectorXd p = full.network().params();
    EXPECT_EQ(p, p.cast<float>().cast<double>());
  } else {
    const Eigen::VectorXd p = full.network().params();
    EXPECT_NE(p, p.cast<float>().cast<double>());
  }

  // The last periodic checkpoint of the full run also resumes to the same state.
  PpoTrainer fromPeriodic(c2, factoryOf<PointMassReach>());
  fromPeriodic.loadCheckpoint(c.checkpointPath);
  EXPECT_EQ(fromPeriodic.updatesDone(), 4);
  EXPECT_TRUE(sameParams(fromPeriodic.network(), full.network()));

  // A checkpoint of another configuration is refused with the file's name.
  PpoConfig c3 = c2;
  c3.numWorkers = 1;
  PpoTrainer mismatched(c3, factoryOf<PointMassReach>());
  try {
    mismatched.loadCheckpoint(c.checkpointPath);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run.ckpt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 workers"), std::string::npos) << e.what();
  }

  // A run that crashed after logging update 3 resumes from its update-2 checkpoint: the CSV
  // keeps rows 1-2, then gets 3-4 again, matching the uninterrupted run's columns.
  {
    PpoConfig cc = c;
    cc.csvLog = d / "crashed.csv";
    cc.checkpointPath = d / "crashed.ckpt";
    {
      PpoTrainer crashed(cc, factoryOf<PointMassReach>());
      for (int k = 0; k < 3; ++k) crashed.update();
    }
    PpoTrainer again(cc, factoryOf<PointMassReach>());
    again.loadCheckpoint(cc.checkpointPath);
    again.train();
    auto rows = [](const fs::path& p) {
      std::ifstream in(p);
      std::vector<std::string> out;
      for (std::string l; std::getline(in, l);)  // drop the two timing columns
        out.push_back(l.substr(0, l.rfind(',', l.rfind(',') - 1)));
      return out;
    };
    EXPECT_EQ(rows(cc.csvLog), rows(c.csvLog));
  }

  // The CSV log has a header naming every diagnostic and one row per update.
  std::ifstream csv(c.csvLog);
  std::string header, line;
  std::getline(csv, header);
  for (const char* col : {"policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction",
                          "explained_variance", "grad_norm", "mean_step_cost", "learning_rate"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 4);

  // A checkpoint written in the other precision is refused, naming both.
  PpoConfig other = c2;
  other.precision = precision == Precision::kFloat32 ? Precision::kFloat64 : Precision::kFloat32;
  PpoTrainer otherPrecision(other, factoryOf<PointMassReach>());
  try {
    otherPrecision.loadCheckpoint(c.checkpointPath);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::string("training in ") + toString(precision)), std::string::npos)
        << e.what();
  }
  fs::remove_all(d);
}

TEST(PpoCheckpoint, ResumeEqualsAnUninterruptedRunAndFilesAreWrittenEveryKInFp32) {
  resumeEqualsAnUninterruptedRun(Precision::kFloat32);
}

TEST(PpoCheckpoint, ResumeEqualsAnUninterruptedRunAndFilesAreWrittenEveryKInFp64) {
  resumeEqualsAnUninterruptedRun(Precision::kFloat64);
}

/// PointMassReach whose reward is already r - 0.5 (1/2 |p|^2 + 0.2 |p|_1) (beta = 0.5, lambda = 0.2).
class CostInRewardPointMass final : public Environment {
 public:
  int observationDim() const override { return m_env.observationDim(); }
  int actionDim() const override { return m_env.actionDim(); }
  Eigen::VectorXd reset(Rng& rng) override { return m_env.reset(rng); }
  StepResult step(const Eigen::VectorXd& a, Rng& rng) override {
    StepResult r = m_env.step(a, rng);
    const Eigen::VectorXd& p = r.lyapunovState;
    r.reward -= 0.5 * (0.5 * p.squaredNorm() + 0.2 * p.lpNorm<1>());
    return r;
  }
  std::string saveState() const override { return m_env.saveState(); }
  void loadState(const std::string& s) override { m_env.loadState(s); }

 private:
  PointMassReach m_env;
};

TEST(PpoLyapunovCost, IsSubtractedPerStepFromTheRewardAsEq37) {
  // With beta > 0 the logged per-step cost is beta mean(1/2 |p|^2 + lambda |p|_1) over the
  // rollout, and the policy is trained on reward - cost.
  PpoConfig c = smallLstmConfig(3);
  c.totalUpdates = 1;
  c.numWorkers = 1;  // the counting hook below is not thread-safe
  c.lyapunovBeta = 0.5;
  c.lyapunovLambda = 0.2;
  double expected = 0;
  int calls = 0;
  PpoTrainer t(c, factoryOf<PointMassReach>());
  t.setStepCost([&](const StepResult& r) {
    const double v = 0.5 * (0.5 * r.lyapunovState.squaredNorm() +
                            0.2 * r.lyapunovState.lpNorm<1>());
    expected += v;
    ++calls;
    return v;
  });
  const UpdateStats s = t.update();
  EXPECT_EQ(calls, c.numWorkers * c.stepsPerWorker);
  EXPECT_NEAR(s.meanStepCost, expected / calls, 1e-12);
  EXPECT_GT(s.meanStepCost, 0.0);
  // The built-in cost gives the same numbers as the hook that re-implements it.
  PpoTrainer builtIn(c, factoryOf<PointMassReach>());
  const UpdateStats sb = builtIn.update();
  EXPECT_EQ(sb.meanStepCost, s.meanStepCost);
  EXPECT_EQ(sb.policyLoss, s.policyLoss);
  // Both of those go through the same reward path, so a sign error there would pass them. The
  // independent reference: beta = 0 on an environment whose own reward already has the cost
  // taken off (computed here). Training on r - cost must give exactly the same network; on
  // r + cost it would not.
  PpoConfig c0 = c;
  c0.lyapunovBeta = 0.0;
  PpoTrainer reference(c0, factoryOf<CostInRewardPointMass>());
  reference.update();
  EXPECT_TRUE(sameParams(builtIn.network(), reference.network()));
  PpoTrainer noCost(c0, factoryOf<PointMassReach>());
  noCost.update();
  EXPECT_FALSE(sameParams(builtIn.network(), noCost.network()));  // the cost does change training
}

class Exploding final : public Environment {
 public:
  int observationDim() const override { return 1; }
  int actionDim() const override { return 1; }
  Eigen::VectorXd reset(Rng&) override { m_t = 0; return Eigen::VectorXd::Zero(1); }
  StepResult step(const Eigen::VectorXd&, Rng&) override {
    StepResult r;
    r.observation = Eigen::VectorXd::Constant(1, ++m_t == 5 ? std::nan("") : 1.0);
    r.reward = 1.0;
    return r;
  }
  int m_t{0};
};

TEST(PpoDivergence, NonFiniteEpisodesAreDroppedNotThrownAndTrainingGoesOn) {
  PpoConfig c;
  c.network.inputDim = 1;
  c.network.trunk = TrunkKind::kLastFrameMlp;
  c.network.dense = {4};
  c.stepsPerWorker = 20;
  c.minibatchSize = 10;
  c.totalUpdates = 2;
  PpoTrainer t(c, factoryOf<Exploding>());
  const UpdateStats s = t.update();
  EXPECT_EQ(s.diverged, 4);  // episodes of 5 steps end at the NaN
  EXPECT_EQ(s.episodes, 4);
  EXPECT_TRUE(t.network().params().allFinite());
  EXPECT_TRUE(t.normalizer().mean().allFinite());
}

TEST(PpoKlEarlyStop, StopsTheEpochsWhenApproxKlExceedsTheTarget) {
  PpoConfig c = smallLstmConfig(6);
  c.totalUpdates = 1;
  c.epochs = 10;
  c.learningRate = 1e-2;
  c.targetKl = 1e-7;  // the first minibatch is at KL 0; any later one exceeds 1.5e-7
  PpoTrainer t(c, factoryOf<PointMassReach>());
  const UpdateStats s = t.update();
  EXPECT_TRUE(s.earlyStopped);
  EXPECT_EQ(s.epochsDone, 0);
  EXPECT_GE(s.minibatches, 1);
  EXPECT_LT(s.minibatches, c.numWorkers * c.stepsPerWorker / c.minibatchSize);
  c.targetKl = 0;  // off: all epochs run
  PpoTrainer u(c, factoryOf<PointMassReach>());
  const UpdateStats su = u.update();
  EXPECT_FALSE(su.earlyStopped);
  EXPECT_EQ(su.epochsDone, 10);
  EXPECT_EQ(su.minibatches, 10 * c.numWorkers * c.stepsPerWorker / c.minibatchSize);
}

/// Observations far from zero with a small spread, recorded as they are emitted.
class Drifting final : public Environment {
 public:
  explicit Drifting(std::vector<Eigen::VectorXd>* log) : m_log(log) {}
  int observationDim() const override { return 2; }
  int actionDim() const override { return 1; }
  Eigen::VectorXd reset(Rng&) override {
    m_t = 0;
    return emit();
  }
  StepResult step(const Eigen::VectorXd&, Rng&) override {
    StepResult r;
    ++m_t;
    r.observation = emit();
    r.truncated = m_t >= 10;
    return r;
  }

 private:
  Eigen::VectorXd emit() {
    ++m_k;
    Eigen::VectorXd o(2);
    o << 1000.0 + 0.01 * std::sin(0.7 * m_k), 5.0 - 0.1 * m_k;
    m_log->push_back(o);
    return o;
  }
  std::vector<Eigen::VectorXd>* m_log;
  int m_t{0}, m_k{0};
};

TEST(PpoNormalizer, StatisticsEqualThoseOfEveryFrameSeen) {
  std::vector<Eigen::VectorXd> log;
  PpoConfig c;
  c.network.inputDim = 2;
  c.network.trunk = TrunkKind::kLastFrameMlp;
  c.network.dense = {4};
  c.stepsPerWorker = 45;
  c.minibatchSize = 15;
  c.totalUpdates = 2;
  PpoTrainer t(c, [&](int) { return std::make_unique<Drifting>(&log); });
  t.update();
  // Every frame emitted so far (first reset, 45 steps, 4 resets) entered the statistics.
  const std::size_t seen = log.size();
  ASSERT_EQ(seen, 50u);
  Eigen::MatrixXd frames(2, static_cast<Eigen::Index>(seen));
  for (std::size_t k = 0; k < seen; ++k) frames.col(static_cast<Eigen::Index>(k)) = log[k];
  RunningNormalizer ref(2);
  ref.update(frames);  // independent: two-pass mean and variance of the batch
  EXPECT_NEAR(t.normalizer().count(), ref.count(), 1e-9);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(t.normalizer().mean()[i], ref.mean()[i], 1e-9 * std::abs(ref.mean()[i]));
    EXPECT_NEAR(t.normalizer().var()[i], ref.var()[i], 1e-7 * ref.var()[i]);
  }
}

TEST(PpoConfig, BadValuesNameTheField) {
  PpoConfig c;
  c.gamma = 1.5;
  try {
    c.validate();
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.gamma"), std::string::npos);
  }
}

}  // namespace
}  // namespace exo::learning
