#pragma once
/// Adam (Kingma & Ba 2015, with bias correction) over a flat parameter vector, global-norm
/// gradient clipping, and the linear learning-rate decay schedule.
#include <cstdint>

#include "learning/layers.h"

namespace exo::learning {

struct AdamConfig {
  double beta1{0.9}, beta2{0.999}, eps{1e-5};
};

template <typename T>
class Adam {
 public:
  Adam() = default;
  Adam(std::int64_t numParams, AdamConfig cfg);

  /// theta -= lr * mhat / (sqrt(vhat) + eps), with m, v the running moments of grad.
  void step(VecX<T>& theta, const VecX<T>& grad, double lr);

  const AdamConfig& config() const { return m_cfg; }
  std::int64_t stepCount() const { return m_t; }
  VecX<T>& m() { return m_m; }
  VecX<T>& v() { return m_v; }
  const VecX<T>& m() const { return m_m; }
  const VecX<T>& v() const { return m_v; }
  void setStepCount(std::int64_t t) { m_t = t; }

 private:
  AdamConfig m_cfg;
  VecX<T> m_m, m_v;
  std::int64_t m_t{0};
};

/// Scales grad so its Euclidean norm is at most maxNorm (no-op when maxNorm <= 0). Returns the
/// norm before clipping.
template <typename T>
double clipGradientNorm(VecX<T>& grad, double maxNorm);

/// lr0 * (1 - update / totalUpdates) when decay is on, else lr0 (update counts from 0).
double linearDecay(double lr0, bool decay, std::int64_t update, std::int64_t totalUpdates);

}  // namespace exo::learning
