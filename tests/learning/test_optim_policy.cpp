// Adam, gradient clipping, the normaliser and policy files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rng.h"
#include "learning/optim.h"
#include "learning/policy.h"

namespace fs = std::filesystem;

namespace exo::learning {
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

fs::path freshDir(const char* name) {
  fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Mat randomMat(Rng& rng, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  Mat m(r, c);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = scale * sampleNormal(rng);
  return m;
}

TEST(Adam, StepsMatchTheScalarAlgorithmOfKingmaAndBa) {
  Rng rng = makeRng(1);
  const AdamConfig cfg{0.9, 0.99, 1e-8};
  Adam<double> adam(3, cfg);
  Vec theta = randomMat(rng, 3, 1), ref = theta;
  Vec m = Vec::Zero(3), v = Vec::Zero(3);
  for (int t = 1; t <= 5; ++t) {
    const Vec g = randomMat(rng, 3, 1);
    adam.step(theta, g, 0.01);
    for (int i = 0; i < 3; ++i) {
      m[i] = 0.9 * m[i] + 0.1 * g[i];
      v[i] = 0.99 * v[i] + 0.01 * g[i] * g[i];
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.99, t));
      ref[i] -= 0.01 * mh / (std::sqrt(vh) + 1e-8);
    }
    EXPECT_LT((theta - ref).cwiseAbs().maxCoeff(), 1e-14) << "step " << t;
  }
}

TEST(Adam, MinimisesAnIllConditionedQuadratic) {
  Adam<double> adam(2, AdamConfig{});
  Vec x(2);
  x << 3.0, -2.0;
  for (int k = 0; k < 3000; ++k) {
    Vec g(2);
    g << 100.0 * x[0], 0.01 * x[1];  // f = 50 x0^2 + 0.005 x1^2
    adam.step(x, g, linearDecay(0.05, true, k, 3000));
  }
  EXPECT_LT(x.norm(), 1e-2);
}

TEST(GradientClipping, ScalesToMaxNormAndLeavesSmallGradients) {
  Vec g(3);
  g << 3.0, 4.0, 0.0;
  EXPECT_DOUBLE_EQ(clipGradientNorm(g, 1.0), 5.0);
  EXPECT_NEAR(g.norm(), 1.0, 1e-15);
  EXPECT_NEAR(g[0] / g[1], 0.75, 1e-15);  // direction kept
  Vec h(2);
  h << 0.1, 0.1;
  clipGradientNorm(h, 1.0);
  EXPECT_EQ(h[0], 0.1);
  EXPECT_DOUBLE_EQ(linearDecay(1.0, true, 5, 10), 0.5);
  EXPECT_DOUBLE_EQ(linearDecay(1.0, false, 5, 10), 1.0);
}

TEST(RunningNormalizer, MergedBatchesEqualStatisticsOfAllData) {
  Rng rng = makeRng(2);
  Mat all = randomMat(rng, 3, 1000, 2.0);
  all.row(0).array() += 5.0;
  RunningNormalizer n(3);
  n.update(all.leftCols(10));
  n.update(all.middleCols(10, 390));
  n.update(all.rightCols(600));
  const Vec mean = all.rowwise().mean();
  const Vec var = (all.colwise() - mean).array().square().rowwise().mean();
  // The 1e-4 pseudo-count of the prior (mean 0, var 1) shifts the result by ~1e-7 relative.
  EXPECT_LT((n.mean() - mean).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(((n.var() - var).array() / var.array()).abs().maxCoeff(), 1e-6);
  Mat out(3, 1);
  n.normalize(all.col(0), out);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(out(i, 0), (all(i, 0) - n.mean()[i]) / std::sqrt(n.var()[i] + 1e-8), 1e-12);
  Mat big = Mat::Constant(3, 1, 1e6), clipped(3, 1);
  n.normalize(big, clipped);
  EXPECT_EQ(clipped.maxCoeff(), 10.0);
}

Policy makePolicy(std::uint64_t seed) {
  NetworkSpec s;
  s.inputDim = 4;
  s.window = 6;
  s.actionDim = 3;
  s.lstmHidden = 8;
  s.dense = {7};
  ActorCritic<double> net(s, seed);
  Rng rng = makeRng(seed);
  net.params() += 0.5 * randomMat(rng, net.numParams(), 1);  // non-trivial means
  RunningNormalizer norm(4);
  norm.update(randomMat(rng, 4, 50, 3.0));
  ActionMap map({{BoundKind::kSoftplus, 0.0, 0.0},
                 {BoundKind::kSoftplus, 0.0, 0.0},
                 {BoundKind::kSoftplus, 1.0, 0.0}});
  return Policy(std::move(net), std::move(norm), std::move(map),
                {{"alpha1", "2"}, {"policy_period", "0.01"}});
}

TEST(PolicyFile, RoundTripGivesBitIdenticalActionsAndParameters) {
  const fs::path d = freshDir("policy_roundtrip");
  const Policy p = makePolicy(3);
  p.save(d / "p.policy");
  const Policy q = Policy::load(d / "p.policy");
  EXPECT_EQ(q.network().spec(), p.network().spec());
  ASSERT_EQ(q.network().numParams(), p.network().numParams());
  EXPECT_EQ(std::memcmp(q.network().params().data(), p.network().params().data(),
                        sizeof(double) * p.network().numParams()),
            0);
  EXPECT_EQ(q.pins(), p.pins());
  Rng rng = makeRng(4);
  Policy::Workspace wp, wq;
  for (int k = 0; k < 20; ++k) {
    const Mat w = randomMat(rng, 4, 6, 3.0);
    Vec a(3), b(3);
    p.act(w, wp, a);
    q.act(w, wq, b);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 3), 0);
    EXPECT_GT(a[0], 0.0);
    EXPECT_GT(a[2], 1.0);
  }
  fs::remove_all(d);
}

void expectLoadError(const fs::path& file, const std::string& needle) {
  try {
    Policy::load(file);
    ADD_FAILURE() << "loading " << file << " did not fail";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

TEST(PolicyFile, CorruptTruncatedOrMismatchedFilesGiveOneLineNamingFileAndProblem) {
  const fs::path d = freshDir("policy_corrupt");
  const Policy p = makePolicy(5);
  p.save(d / "good.policy");
  std::string text = readFile(d / "good.policy");
  {  // one flipped digit in the parameters
    std::string bad = text;
    const std::size_t at = bad.find("params ") + 40;
    bad[at] = bad[at] == '1' ? '2' : '1';
    writeFileAtomically(d / "flip.policy", bad);
    expectLoadError(d / "flip.policy", "checksum mismatch");
  }
  writeFileAtomically(d / "trunc.policy", text.substr(0, text.size() / 2));
  expectLoadError(d / "trunc.policy", "truncated");
  writeFileAtomically(d / "empty.policy", "");
  expectLoadError(d / "empty.policy", "not a exozero-policy file");
  {
    std::string v2 = text;
    v2.replace(0, v2.find('\n'), "exozero-policy 2");
    writeFileAtomically(d / "v2.policy", v2);
    expectLoadError(d / "v2.policy", "version 2 is not supported");
  }
  {  // valid checksum but the parameters do not fit the described architecture
    KeyValueFile f(kPolicyFileMagic, kPolicyFileVersion);
    p.writeTo(f);
    f.setInt("network.lstm_hidden", 9);
    f.write(d / "arch.policy");
    expectLoadError(d / "arch.policy", "network.num_params");
  }
  {
    KeyValueFile f(kPolicyFileMagic, kPolicyFileVersion);
    p.writeTo(f);
    f.set("network.activation", "swish");
    f.write(d / "act.policy");
    expectLoadError(d / "act.policy", "unknown activation 'swish'");
  }
  expectLoadError(d / "missing.policy", "missing.policy");
  fs::remove_all(d);
}

TEST(ObservationWindow, KeepsTheLastWFramesOldestFirstAndCountsTheEpisodesFrames) {
  ObservationWindow w(2, 4);
  auto frame = [](double k) { return Eigen::Vector2d(k, -k); };
  for (int k = 1; k <= 3; ++k) w.push(frame(k));
  EXPECT_EQ(w.validFrames(), 3);
  EXPECT_EQ(w.frames().col(0), Eigen::Vector2d::Zero());
  for (int c = 1; c < 4; ++c) EXPECT_EQ(w.frames().col(c), frame(c));
  for (int k = 4; k <= 7; ++k) w.push(frame(k));
  EXPECT_EQ(w.validFrames(), 4);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(w.frames().col(c), frame(4 + c));
  w.reset();
  EXPECT_EQ(w.validFrames(), 0);
  EXPECT_THROW(w.push(Eigen::Vector3d::Zero()), Error);
}

TEST(Policy, PaddingFramesAreZeroAfterNormalisationWhateverTheirRawValue) {
  // At an episode start only validFrames columns are real: the rest must not matter.
  const Policy p = makePolicy(8);
  Rng rng = makeRng(9);
  Mat w1 = randomMat(rng, 4, 6), w2 = w1;
  w2.leftCols(4) = randomMat(rng, 4, 4, 5.0);  // different padding
  Policy::Workspace ws;
  Vec a1(3), a2(3), a3(3);
  p.act(w1, ws, a1, 2);
  p.act(w2, ws, a2, 2);
  p.act(w2, ws, a3, 6);
  EXPECT_EQ(a1, a2);
  EXPECT_NE(a2, a3);
}

TEST(PolicyFile, PinMismatchNamesTheKeyAndBothValues) {
  const Policy p = makePolicy(6);
  EXPECT_NO_THROW(p.requirePins({{"alpha1", "2"}, {"policy_period", "0.01"}}, "aitsmc"));
  try {
    p.requirePins({{"alpha1", "3"}, {"policy_period", "0.01"}}, "aitsmc");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "policy settings differ from aitsmc: alpha1: policy 2 vs aitsmc 3");
  }
  EXPECT_THROW(p.requirePins({{"alpha1", "2"}}, "aitsmc"), Error);
}

}  // namespace
}  // namespace exo::learning
