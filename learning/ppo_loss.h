#pragma once
/// The PPO minibatch loss and its exact gradient (eq. 35 with the usual value and entropy terms):
///   L = L_pg + c_v L_v - c_e H
///   L_pg = mean_b max(-A_b r_b, -A_b clip(r_b, 1 - eps, 1 + eps)),  r_b = exp(logp_b - logp_old_b)
///   L_v  = 1/2 mean_b (V_b - R_b)^2, or with clipping
///          1/2 mean_b max((V_b - R_b)^2, (V_old_b + clip(V_b - V_old_b, -eps_v, eps_v) - R_b)^2)
///   H    = sum_a (log sigma_a + 1/2 log(2 pi e))   (the Gaussian entropy, state independent)
/// logp is the diagonal-Gaussian log-density of the pre-squash sample u (before the action map).
/// The eq. 37 Lyapunov term does not depend on the parameters; it enters the rewards (docs/architecture.md
/// item 5), not this loss.
#include <cstdint>

#include "learning/network.h"

namespace exo::learning {

struct PpoLossConfig {
  double clipEps{0.2};
  bool clipValueLoss{false};
  double valueClipEps{0.2};
  double valueCoef{0.5};
  double entropyCoef{0.0};
};

template <typename T>
struct PpoMinibatch {
  int batch{0};
  MatX<T> X;             ///< D x (W*B) windows
  MatX<T> u;             ///< A x B pre-squash actions taken
  VecX<T> logpOld;       ///< B
  VecX<T> advantages;    ///< B (already normalised if configured)
  VecX<T> returns;       ///< B
  VecX<T> valuesOld;     ///< B
};

struct PpoLossTerms {
  double total{0}, policy{0}, value{0}, entropy{0}, approxKl{0}, clipFraction{0};
};

/// Diagonal Gaussian log-density of u under N(mean, exp(logStd)^2), per column.
template <typename T>
void gaussianLogProb(const MatX<T>& mean, const Eigen::Map<const VecX<T>>& logStd,
                     const MatX<T>& u, VecX<T>& logp);

/// Scratch of ppoLossAndGradient (one per thread).
template <typename T>
struct PpoLossWorkspace {
  typename ActorCritic<T>::Workspace net;
  VecX<T> logp, dLogStd;
  MatX<T> dMean, dValue, z;
};

/// Forward + backward on one minibatch: returns the loss terms and ADDS dL/dtheta to grad.
template <typename T>
PpoLossTerms ppoLossAndGradient(const ActorCritic<T>& net, const PpoMinibatch<T>& mb,
                                const PpoLossConfig& cfg, PpoLossWorkspace<T>& ws,
                                VecX<T>& grad);

/// The same loss without gradients (for finite-difference checks).
template <typename T>
PpoLossTerms ppoLoss(const ActorCritic<T>& net, const PpoMinibatch<T>& mb,
                     const PpoLossConfig& cfg, PpoLossWorkspace<T>& ws);

}  // namespace exo::learning
