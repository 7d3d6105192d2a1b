// Every backward pass against central finite differences (docs/architecture.md "Conventions": "every backward pass vs
// finite differences"), in double, relative error < 1e-6 per entry (absolute 1e-9 for entries
// below 1e-3; see grad_check.h). Losses are L = sum(R .* Y) with a fixed random R, so dL/dY = R.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "learning/action_map.h"
#include "learning/layers.h"
#include "learning/network.h"
#include "learning/ppo_loss.h"
#include "tests/learning/grad_check.h"

namespace exo::learning {
namespace {

using testing::checkGradient;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Mat randomMat(Rng& rng, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  Mat m(r, c);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = scale * sampleNormal(rng);
  return m;
}

TEST(LstmLayer, BackwardMatchesFiniteDifferencesForParamsAndInputs) {
  Rng rng = makeRng(11);
  const int D = 3, H = 4, W = 5, B = 3;
  LstmLayer<double> layer{D, H};
  Vec p(layer.numParams());
  layer.initialize(p.data(), 7);
  p += 0.3 * randomMat(rng, p.size(), 1);  // away from the (zero) initial biases
  Mat X = randomMat(rng, D, W * B);
  const Mat R = randomMat(rng, H, W * B);
  LstmLayer<double>::Cache cache;
  auto loss = [&] {
    layer.forward(p.data(), X, W, B, cache);
    return (cache.h.array() * R.array()).sum();
  };
  loss();
  Vec g = Vec::Zero(p.size());
  Mat dX;
  layer.backward(p.data(), X, cache, R, g.data(), &dX);
  checkGradient(p, g, loss, 1e-6, 1e-5, "lstm params");
  Eigen::Map<Vec> x(X.data(), X.size());
  Vec xv = x;
  Vec dXv = Eigen::Map<Vec>(dX.data(), dX.size());
  checkGradient(xv, dXv, [&] { x = xv; return loss(); }, 1e-6, 1e-5, "lstm inputs");
}

TEST(LstmLayer, ForwardMatchesEquations38To42WrittenOutForOneSample) {
  // Independent scalar implementation of eqs. 38-42 for one window.
  Rng rng = makeRng(5);
  const int D = 2, H = 3, W = 4;
  LstmLayer<double> layer{D, H};
  Vec p = randomMat(rng, layer.numParams(), 1, 0.5);
  const Mat X = randomMat(rng, D, W);
  LstmLayer<double>::Cache cache;
  layer.forward(p.data(), X, W, 1, cache);
  const Eigen::Map<const Mat> Wx(p.data(), 4 * H, D), Wh(p.data() + 4 * H * D, 4 * H, H);
  const Eigen::Map<const Vec> b(p.data() + 4 * H * (D + H), 4 * H);
  auto sig = [](double v) { return 1.0 / (1.0 + std::exp(-v)); };
  Vec h = Vec::Zero(H), c = Vec::Zero(H);
  for (int t = 0; t < W; ++t) {
    Vec hn(H), cn(H);
    for (int j = 0; j < H; ++j) {
      auto pre = [&](int gate) {
        const int r = gate * H + j;
        return Wx.row(r).dot(X.col(t)) + Wh.row(r).dot(h) + b[r];
      };
      const double i = sig(pre(0)), f = sig(pre(1)), o = sig(pre(2)), g = std::tanh(pre(3));
      cn[j] = f * c[j] + i * g;
      hn[j] = o * std::tanh(cn[j]);
    }
    h = hn;
    c = cn;
    for (int j = 0; j < H; ++j) EXPECT_NEAR(cache.h(j, t), h[j], 1e-14);
  }
}

TEST(AttentionLayer, BackwardMatchesFiniteDifferencesAndWeightsSumToOne) {
  Rng rng = makeRng(12);
  const int H = 4, W = 5, B = 3;
  AttentionLayer<double> layer{H};
  Vec p = randomMat(rng, layer.numParams(), 1);
  Mat Hs = randomMat(rng, H, W * B);
  const Mat R = randomMat(rng, H, B);
  AttentionLayer<double>::Cache cache;
  auto loss = [&] {
    layer.forward(p.data(), Hs, W, B, cache);
    return (cache.context.array() * R.array()).sum();
  };
  loss();
  for (int b = 0; b < B; ++b) EXPECT_NEAR(cache.alpha.row(b).sum(), 1.0, 1e-15);
  // context = sum_j alpha_j h_j, written out (eq. 44)
  for (int b = 0; b < B; ++b) {
    Vec e(W), ctx = Vec::Zero(H);
    for (int t = 0; t < W; ++t) e[t] = p.head(H).dot(Hs.col(t * B + b)) + p[H];
    const Vec a = (e.array() - e.maxCoeff()).exp() / (e.array() - e.maxCoeff()).exp().sum();
    for (int t = 0; t < W; ++t) ctx += a[t] * Hs.col(t * B + b);
    EXPECT_LT((ctx - cache.context.col(b)).cwiseAbs().maxCoeff(), 1e-14);
  }
  Vec g = Vec::Zero(p.size());
  Mat dHs;
  layer.backward(p.data(), Hs, W, B, cache, R, g.data(), dHs);
  EXPECT_LT(std::abs(g[H]), 1e-12);
  checkGradient(p, g, loss, 1e-6, 1e-5, "attention params");
  Eigen::Map<Vec> x(Hs.data(), Hs.size());
  Vec xv = x;
  Vec dv = Eigen::Map<Vec>(dHs.data(), dHs.size());
  checkGradient(xv, dv, [&] { x = xv; return loss(); }, 1e-6, 1e-5, "attention inputs");
}

class DenseGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(DenseGradient, BackwardMatchesFiniteDifferences) {
  Rng rng = makeRng(13);
  DenseLayer<double> layer;
  layer.inputDim = 4;
  layer.outputDim = 3;
  layer.activation = GetParam();
  Vec p = randomMat(rng, layer.numParams(), 1);
  Mat X = randomMat(rng, 4, 6);
  const Mat R = randomMat(rng, 3, 6);
  DenseLayer<double>::Cache cache;
  auto loss = [&] {
    layer.forward(p.data(), X, cache);
    return (cache.y.array() * R.array()).sum();
  };
  loss();
  // ReLU has a kink at 0: the random pre-activations must be away from it for the FD check.
  if (GetParam() == Activation::kRelu) {
    Mat z = Eigen::Map<const Mat>(p.data(), 3, 4) * X;
    z.colwise() += p.tail(3);
    ASSERT_GT(z.cwiseAbs().minCoeff(), 1e-3);
  }
  Vec g = Vec::Zero(p.size());
  Mat dX;
  layer.backward(p.data(), X, cache, R, g.data(), &dX);
  checkGradient(p, g, loss, 1e-6, 1e-5, "dense params");
  Eigen::Map<Vec> x(X.data(), X.size());
  Vec xv = x;
  Vec dv = Eigen::Map<Vec>(dX.data(), dX.size());
  checkGradient(xv, dv, [&] { x = xv; return loss(); }, 1e-6, 1e-5, "dense inputs");
}

INSTANTIATE_TEST_SUITE_P(Activations, DenseGradient,
                         ::testing::Values(Activation::kIdentity, Activation::kTanh,
                                           Activation::kRelu),
                         [](const auto& info) { return std::string(activationName(info.param)); });

TEST(ActionMap, DerivativeMatchesFiniteDifferencesAndBoundsHold) {
  const ActionMap map({{BoundKind::kSoftplus, 0.0, 0.0},
                       {BoundKind::kSoftplus, 0.0, 0.0},
                       {BoundKind::kSoftplus, 1.0, 0.0},
                       {BoundKind::kSigmoid, -2.0, 3.0},
                       {BoundKind::kIdentity, 0.0, 0.0}});
  Rng rng = makeRng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Vec u = randomMat(rng, 5, 1, 3.0);
    const Vec d = map.derivative(u);
    for (int i = 0; i < 5; ++i) {
      const double h = 1e-5;
      Vec up = u, um = u;
      up[i] += h;
      um[i] -= h;
      const double numeric = (map.apply(up)[i] - map.apply(um)[i]) / (2 * h);
      EXPECT_LT(testing::gradRelError(d[i], numeric), 1e-6) << "dim " << i << " u " << u[i];
    }
  }
  // K1, K2 > 0 and K3 > 1 even for extreme samples; sigmoid inside (lo, hi).
  for (double x : {-1e6, -745.0, -40.0, 0.0, 40.0, 1e6}) {
    const Vec a = map.apply(Vec::Constant(5, x));
    EXPECT_GT(a[0], 0.0) << x;
    EXPECT_GT(a[1], 0.0) << x;
    EXPECT_GT(a[2], 1.0) << x;
    EXPECT_GT(a[3], -2.0) << x;
    EXPECT_LT(a[3], 3.0) << x;
    EXPECT_TRUE(a.allFinite());
  }
}

NetworkSpec smallSpec(TrunkKind trunk, bool shared) {
  NetworkSpec s;
  s.inputDim = 3;
  s.window = 4;
  s.actionDim = 2;
  s.trunk = trunk;
  s.lstmHidden = 5;
  s.dense = {6};
  s.activation = Activation::kTanh;
  s.sharedTrunk = shared;
  s.initLogStd = -0.3;
  return s;
}

PpoMinibatch<double> randomMinibatch(const ActorCritic<double>& net, Rng& rng, int B,
                                     const PpoLossConfig& cfg) {
  const NetworkSpec& s = net.spec();
  PpoMinibatch<double> mb;
  mb.batch = B;
  mb.X = randomMat(rng, s.inputDim, s.window * B);
  typename ActorCritic<double>::Workspace ws;
  net.forward(mb.X, B, ws, true);
  mb.u = ws.mean() + randomMat(rng, s.actionDim, B, 0.7);
  VecX<double> logp;
  gaussianLogProb<double>(ws.mean(), net.logStd(), mb.u, logp);
  mb.logpOld.resize(B);
  mb.valuesOld.resize(B);
  mb.advantages = randomMat(rng, B, 1);
  mb.returns = randomMat(rng, B, 1);
  for (int b = 0; b < B; ++b) {
    // ratios spread over [0.6, 1.5] but at least 0.03 from the kinks at 1 +- eps
    double r;
    do r = sampleUniform(rng, 0.6, 1.5);
    while (std::abs(r - (1 - cfg.clipEps)) < 0.03 || std::abs(r - (1 + cfg.clipEps)) < 0.03);
    mb.logpOld[b] = logp[b] - std::log(r);
    double dv;
    do dv = sampleUniform(rng, -0.6, 0.6);
    while (std::abs(std::abs(dv) - cfg.valueClipEps) < 0.03);
    mb.valuesOld[b] = ws.value()(0, b) - dv;
  }
  return mb;
}

struct LossCase {
  TrunkKind trunk;
  bool shared, clipValue;
};

class PpoLossGradient : public ::testing::TestWithParam<LossCase> {};

TEST_P(PpoLossGradient, WholeLossGradientMatchesFiniteDifferencesForEveryParameter) {
  const LossCase c = GetParam();
  ActorCritic<double> net(smallSpec(c.trunk, c.shared), 21);
  Rng rng = makeRng(22);
  net.params() += 0.2 * randomMat(rng, net.numParams(), 1);
  PpoLossConfig cfg;
  cfg.clipEps = 0.2;
  cfg.clipValueLoss = c.clipValue;
  cfg.valueClipEps = 0.3;
  cfg.valueCoef = 0.7;
  cfg.entropyCoef = 0.05;
  const PpoMinibatch<double> mb = randomMinibatch(net, rng, 7, cfg);
  PpoLossWorkspace<double> ws;
  Vec g = Vec::Zero(net.numParams());
  const PpoLossTerms terms = ppoLossAndGradient(net, mb, cfg, ws, g);
  EXPECT_GT(terms.clipFraction, 0.0);  // the clipped branch is exercised
  EXPECT_LT(terms.clipFraction, 1.0);
  Vec& theta = net.params();
  checkGradient(theta, g, [&] { return ppoLoss(net, mb, cfg, ws).total; }, 1e-6, 1e-5,
                "ppo loss");
}

INSTANTIATE_TEST_SUITE_P(
    Architectures, PpoLossGradient,
    ::testing::Values(LossCase{TrunkKind::kLstmAttention, false, false},
                      LossCase{TrunkKind::kLstmAttention, true, true},
                      LossCase{TrunkKind::kLastFrameMlp, false, true}),
    [](const auto& info) {
      const LossCase& c = info.param;
      return std::string(trunkKindName(c.trunk)) + (c.shared ? "_shared" : "_separate") +
             (c.clipValue ? "_clipped_value" : "_plain_value");
    });

TEST(PpoLoss, TermsMatchAnIndependentScalarComputation) {
  ActorCritic<double> net(smallSpec(TrunkKind::kLstmAttention, false), 3);
  Rng rng = makeRng(4);
  PpoLossConfig cfg;
  cfg.clipValueLoss = true;
  cfg.entropyCoef = 0.01;
  const PpoMinibatch<double> mb = randomMinibatch(net, rng, 9, cfg);
  PpoLossWorkspace<double> ws;
  const PpoLossTerms t = ppoLoss(net, mb, cfg, ws);
  typename ActorCritic<double>::Workspace nw;
  net.forward(mb.X, 9, nw, true);
  const Vec ls = net.logStd();
  double pg = 0, vl = 0, kl = 0;
  int clipped = 0;
  VecX<double> logpLib;
  gaussianLogProb<double>(nw.mean(), net.logStd(), mb.u, logpLib);
  ASSERT_EQ(logpLib.size(), 9);
  for (int b = 0; b < 9; ++b) {
    double logp = 0;
    for (int a = 0; a < 2; ++a) {
      const double sd = std::exp(ls[a]);
      const double z = (mb.u(a, b) - nw.mean()(a, b)) / sd;
      logp += -0.5 * z * z - std::log(sd * std::sqrt(2 * M_PI));
    }
    EXPECT_NEAR(logpLib[b], logp, 1e-12) << b;  // the rollouts' log-probability
    const double r = std::exp(logp - mb.logpOld[b]);
    kl += (r - 1) - std::log(r);  // the k3 estimator of KL(old || new)
    clipped += std::abs(r - 1) > cfg.clipEps;
    pg += -std::min(r * mb.advantages[b],
                    std::clamp(r, 0.8, 1.2) * mb.advantages[b]);
    const double v = nw.value()(0, b);
    const double vc = mb.valuesOld[b] + std::clamp(v - mb.valuesOld[b], -0.2, 0.2);
    vl += std::max(std::pow(v - mb.returns[b], 2), std::pow(vc - mb.returns[b], 2));
  }
  const double ent = ls.sum() + 2 * 0.5 * std::log(2 * M_PI * M_E);
  EXPECT_NEAR(t.policy, pg / 9, 1e-12);
  EXPECT_NEAR(t.value, 0.5 * vl / 9, 1e-12);
  EXPECT_NEAR(t.entropy, ent, 1e-12);
  EXPECT_NEAR(t.approxKl, kl / 9, 1e-12);
  EXPECT_GT(kl / 9, 1e-3);
  EXPECT_DOUBLE_EQ(t.clipFraction, clipped / 9.0);
  EXPECT_GT(clipped, 0);
  EXPECT_LT(clipped, 9);
  EXPECT_NEAR(t.total, pg / 9 + 0.5 * 0.5 * vl / 9 - 0.01 * ent, 1e-12);
}

TEST(Network, FloatAndDoubleAgreeToFloatPrecision) {
  const NetworkSpec s = smallSpec(TrunkKind::kLstmAttention, false);
  ActorCritic<double> nd(s, 9);
  ActorCritic<float> nf(s, 9);
  nf.params() = nd.params().cast<float>();
  Rng rng = makeRng(1);
  const Mat X = randomMat(rng, 3, 4 * 5);
  ActorCritic<double>::Workspace wd;
  ActorCritic<float>::Workspace wf;
  nd.forward(X, 5, wd);
  nf.forward(X.cast<float>(), 5, wf);
  EXPECT_LT((wd.mean() - wf.mean().cast<double>()).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((wd.value() - wf.value().cast<double>()).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Network, FloatPpoGradientAgreesWithDoubleToFloatPrecision) {
  // The fp32 path (benchmarks) runs the same templated code; its gradient must match fp64's.
  ActorCritic<double> nd(smallSpec(TrunkKind::kLstmAttention, false), 31);
  ActorCritic<float> nf(smallSpec(TrunkKind::kLstmAttention, false), 31);
  nf.params() = nd.params().cast<float>();
  Rng rng = makeRng(32);
  PpoLossConfig cfg;
  const PpoMinibatch<double> md = randomMinibatch(nd, rng, 16, cfg);
  PpoMinibatch<float> mf;
  mf.batch = md.batch;
  mf.X = md.X.cast<float>();
  mf.u = md.u.cast<float>();
  mf.logpOld = md.logpOld.cast<float>();
  mf.advantages = md.advantages.cast<float>();
  mf.returns = md.returns.cast<float>();
  mf.valuesOld = md.valuesOld.cast<float>();
  PpoLossWorkspace<double> wd;
  PpoLossWorkspace<float> wf;
  Vec gd = Vec::Zero(nd.numParams());
  VecX<float> gf = VecX<float>::Zero(nf.numParams());
  const double ld = ppoLossAndGradient(nd, md, cfg, wd, gd).total;
  const double lf = ppoLossAndGradient(nf, mf, cfg, wf, gf).total;
  EXPECT_NEAR(lf, ld, 1e-5 * std::max(1.0, std::abs(ld)));
  // Norm-wise relative error of the whole gradient (fp32 rounding, ~1e-7 per operation).
  EXPECT_LT((gf.cast<double>() - gd).norm() / gd.norm(), 1e-4);
}

}  // namespace
}  // namespace exo::learning
