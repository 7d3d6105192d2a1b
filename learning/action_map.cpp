#include "learning/action_map.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::learning {

const char* boundKindName(BoundKind k) {
  switch (k) {
    case BoundKind::kIdentity: return "identity";
    case BoundKind::kSigmoid: return "sigmoid";
    case BoundKind::kSoftplus: return "softplus";
  }
  return "?";
}

BoundKind parseBoundKind(const std::string& name) {
  for (BoundKind k : {BoundKind::kIdentity, BoundKind::kSigmoid, BoundKind::kSoftplus})
    if (name == boundKindName(k)) return k;
  EXO_THROW("unknown action bound '{}' (expected identity, sigmoid or softplus)", name);
}

ActionMap::ActionMap(std::vector<ActionBound> bounds) : m_bounds(std::move(bounds)) {
  for (std::size_t i = 0; i < m_bounds.size(); ++i) {
    const ActionBound& b = m_bounds[i];
    EXO_THROW_UNLESS(std::isfinite(b.lo) && std::isfinite(b.hi),
                     "action bound {} must be finite, got [{}, {}]", i, b.lo, b.hi);
    EXO_THROW_UNLESS(b.kind != BoundKind::kSigmoid || b.hi > b.lo,
                     "action bound {} (sigmoid) needs hi > lo, got [{}, {}]", i, b.lo, b.hi);
  }
}

ActionMap ActionMap::identity(int n) {
  return ActionMap(std::vector<ActionBound>(static_cast<std::size_t>(n)));
}

void ActionMap::apply(const Eigen::Ref<const Eigen::VectorXd>& u,
                      Eigen::Ref<Eigen::VectorXd> a) const {
  EXO_DEMAND(u.size() == size() && a.size() == size(), "action map of size {} given {} -> {}",
             size(), u.size(), a.size());
  for (int i = 0; i < size(); ++i) {
    const ActionBound& b = m_bounds[static_cast<std::size_t>(i)];
    const double x = std::clamp(u[i], -kClamp, kClamp);
    switch (b.kind) {
      case BoundKind::kIdentity: a[i] = u[i]; break;
      case BoundKind::kSigmoid: a[i] = b.lo + (b.hi - b.lo) / (1.0 + std::exp(-x)); break;
      case BoundKind::kSoftplus: a[i] = b.lo + std::log1p(std::exp(x)); break;
    }
  }
}

Eigen::VectorXd ActionMap::apply(const Eigen::VectorXd& u) const {
  Eigen::VectorXd a(u.size());
  apply(u, a);
  return a;
}

Eigen::VectorXd ActionMap::derivative(const Eigen::VectorXd& u) const {
  EXO_DEMAND(u.size() == size(), "action map of size {} given {}", size(), u.size());
  Eigen::VectorXd d(u.size());
  for (int i = 0; i < size(); ++i) {
    const ActionBound& b = m_bounds[static_cast<std::size_t>(i)];
    const bool inside = std::abs(u[i]) < kClamp;
    const double s = 1.0 / (1.0 + std::exp(-std::clamp(u[i], -kClamp, kClamp)));
    switch (b.kind) {
      case BoundKind::kIdentity: d[i] = 1.0; break;
      case BoundKind::kSigmoid: d[i] = inside ? (b.hi - b.lo) * s * (1.0 - s) : 0.0; break;
      case BoundKind::kSoftplus: d[i] = inside ? s : 0.0; break;
    }
  }
  return d;
}

}  // namespace exo::learning
