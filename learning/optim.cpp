#include "learning/optim.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::learning {

template <typename T>
Adam<T>::Adam(std::int64_t n, AdamConfig cfg) : m_cfg(cfg) {
  EXO_THROW_UNLESS(cfg.beta1 >= 0 && cfg.beta1 < 1 && cfg.beta2 >= 0 && cfg.beta2 < 1,
                   "adam betas must be in [0, 1), got {} and {}", cfg.beta1, cfg.beta2);
  EXO_THROW_UNLESS(cfg.eps > 0, "adam eps must be > 0, got {}", cfg.eps);
  m_m.setZero(n);
  m_v.setZero(n);
}

template <typename T>
void Adam<T>::step(VecX<T>& theta, const VecX<T>& grad, double lr) {
  EXO_DEMAND(theta.size() == m_m.size() && grad.size() == m_m.size(),
             "adam sized {} given {} params and {} gradients", m_m.size(), theta.size(),
             grad.size());
  ++m_t;
  const T b1 = static_cast<T>(m_cfg.beta1), b2 = static_cast<T>(m_cfg.beta2);
  m_m = b1 * m_m + (T(1) - b1) * grad;
  m_v = b2 * m_v + (T(1) - b2) * grad.cwiseAbs2();
  const double c1 = 1.0 - std::pow(m_cfg.beta1, static_cast<double>(m_t));
  const double c2 = 1.0 - std::pow(m_cfg.beta2, static_cast<double>(m_t));
  const T stepSize = static_cast<T>(lr / c1);
  const T eps = static_cast<T>(m_cfg.eps);
  const T invSqrtC2 = static_cast<T>(1.0 / std::sqrt(c2));
  theta.array() -= stepSize * m_m.array() / (m_v.array().sqrt() * invSqrtC2 + eps);
}

template <typename T>
double clipGradientNorm(VecX<T>& grad, double maxNorm) {
  const double norm = std::sqrt(static_cast<double>(grad.squaredNorm()));
  if (maxNorm > 0 && norm > maxNorm) grad *= static_cast<T>(maxNorm / norm);
  return norm;
}

double linearDecay(double lr0, bool decay, std::int64_t update, std::int64_t totalUpdates) {
  if (!decay || totalUpdates <= 0) return lr0;
  return lr0 * std::max(0.0, 1.0 - static_cast<double>(update) / static_cast<double>(totalUpdates));
}

template class Adam<float>;
template class Adam<double>;
template double clipGradientNorm<float>(VecX<float>&, double);
template double clipGradientNorm<double>(VecX<double>&, double);

}  // namespace exo::learning
