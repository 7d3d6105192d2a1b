#include "learning/ppo_loss.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::learning {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // 1/2 log(2 pi)

template <typename T>
PpoLossTerms evaluate(const ActorCritic<T>& net, const PpoMinibatch<T>& mb,
                      const PpoLossConfig& cfg, PpoLossWorkspace<T>& ws, VecX<T>* grad) {
  const int B = mb.batch, A = net.spec().actionDim;
  EXO_DEMAND(B > 0 && mb.u.rows() == A && mb.u.cols() == B && mb.logpOld.size() == B &&
                 mb.advantages.size() == B && mb.returns.size() == B && mb.valuesOld.size() == B,
             "inconsistent minibatch of size {}", B);
  net.forward(mb.X, B, ws.net, true);
  const MatX<T>& mean = ws.net.mean();
  const auto value = ws.net.value().row(0);
  const Eigen::Map<const VecX<T>> logStd = net.logStd();
  // z = (u - mean) / sigma
  ws.z.resize(A, B);
  ws.z.array() = (mb.u - mean).array().colwise() * (-logStd.array()).exp();
  ws.logp.resize(B);
  ws.logp.noalias() = (T(-0.5) * ws.z.array().square().colwise().sum()).matrix().transpose();
  ws.logp.array() -= static_cast<T>(logStd.sum() + A * kHalfLog2Pi);

  PpoLossTerms out;
  const double eps = cfg.clipEps, invB = 1.0 / B;
  if (grad) {
    ws.dMean.resize(A, B);
    ws.dValue.resize(1, B);
    ws.dLogStd.setZero(A);
  }
  double pgSum = 0, vSum = 0, klSum = 0;
  int clipped = 0;
  for (int b = 0; b < B; ++b) {
    const double logRatio = static_cast<double>(ws.logp[b]) - static_cast<double>(mb.logpOld[b]);
    const double r = std::exp(logRatio), adv = mb.advantages[b];
    const double pg1 = -adv * r, pg2 = -adv * std::clamp(r, 1.0 - eps, 1.0 + eps);
    pgSum += std::max(pg1, pg2);
    klSum += (r - 1.0) - logRatio;  // the low-variance k3 estimator of KL(old || new)
    if (std::abs(r - 1.0) > eps) ++clipped;
    const double v = value[b], ret = mb.returns[b];
    double dv = v - ret;
    if (cfg.clipValueLoss) {
      const double vOld = mb.valuesOld[b];
      const double vc = vOld + std::clamp(v - vOld, -cfg.valueClipEps, cfg.valueClipEps);
      const double l1 = (v - ret) * (v - ret), l2 = (vc - ret) * (vc - ret);
      if (l1 >= l2) {
        vSum += l1;
      } else {
        vSum += l2;
        dv = std::abs(v - vOld) < cfg.valueClipEps ? vc - ret : 0.0;
      }
    } else {
      vSum += dv * dv;
    }
    if (grad) {
      // dL_pg/dlogp: the unclipped branch is active unless clipping made it strictly larger.
      const T cpg = static_cast<T>(pg1 >= pg2 ? -adv * r * invB : 0.0);
      ws.dMean.col(b).array() = cpg * ws.z.col(b).array() * (-logStd.array()).exp();
      ws.dLogStd.array() += cpg * (ws.z.col(b).array().square() - T(1));
      ws.dValue(0, b) = static_cast<T>(cfg.valueCoef * dv * invB);
    }
  }
  out.policy = pgSum * invB;
  out.value = 0.5 * vSum * invB;
  out.entropy = static_cast<double>(logStd.sum()) + A * (kHalfLog2Pi + 0.5);
  out.approxKl = klSum * invB;
  out.clipFraction = clipped * invB;
  out.total = out.policy + cfg.valueCoef * out.value - cfg.entropyCoef * out.entropy;
  if (grad) {
    ws.dLogStd.array() -= static_cast<T>(cfg.entropyCoef);
    net.backward(mb.X, ws.net, ws.dMean, ws.dLogStd, ws.dValue, *grad);
  }
  return out;
}
}  // namespace

template <typename T>
void gaussianLogProb(const MatX<T>& mean, const Eigen::Map<const VecX<T>>& logStd,
                     const MatX<T>& u, VecX<T>& logp) {
  const int A = static_cast<int>(mean.rows());
  logp.resize(mean.cols());
  for (Eigen::Index b = 0; b < mean.cols(); ++b) {
    T s = 0;
    for (int a = 0; a < A; ++a) {
      const T z = (u(a, b) - mean(a, b)) * std::exp(-logStd[a]);
      s += T(-0.5) * z * z - logStd[a];
    }
    logp[b] = s - static_cast<T>(A * kHalfLog2Pi);
  }
}

template <typename T>
PpoLossTerms ppoLossAndGradient(const ActorCritic<T>& net, const PpoMinibatch<T>& mb,
                                const PpoLossConfig& cfg, PpoLossWorkspace<T>& ws,
                                VecX<T>& grad) {
  return evaluate(net, mb, cfg, ws, &grad);
}

template <typename T>
PpoLossTerms ppoLoss(const ActorCritic<T>& net, const PpoMinibatch<T>& mb,
                     const PpoLossConfig& cfg, PpoLossWorkspace<T>& ws) {
  return evaluate<T>(net, mb, cfg, ws, nullptr);
}

#define EXO_INSTANTIATE(T)                                                                   \
  template void gaussianLogProb<T>(const MatX<T>&, const Eigen::Map<const VecX<T>>&,         \
                                   const MatX<T>&, VecX<T>&);                                \
  template PpoLossTerms ppoLossAndGradient<T>(const ActorCritic<T>&, const PpoMinibatch<T>&, \
                                              const PpoLossConfig&, PpoLossWorkspace<T>&,    \
                                              VecX<T>&);                                     \
  template PpoLossTerms ppoLoss<T>(const ActorCritic<T>&, const PpoMinibatch<T>&,            \
                                   const PpoLossConfig&, PpoLossWorkspace<T>&);
EXO_INSTANTIATE(float)
EXO_INSTANTIATE(double)
#undef EXO_INSTANTIATE

}  // namespace exo::learning
