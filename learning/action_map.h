#pragma once
/// Bounded action map, applied after sampling (docs/architecture.md "Learning"): the Gaussian head samples
/// u in R^A, the log-probability is taken on u, and the environment receives a = map(u), mapped
/// element-wise so bounds hold by construction (e.g. K1, K2 > 0 and K3 > 1):
///   identity:  a = u
///   sigmoid:   a = lo + (hi - lo) * sigmoid(u)       in (lo, hi)
///   softplus:  a = lo + log(1 + exp(u))              in (lo, inf)
/// u is clamped to [-kClamp, kClamp] first so the strict bounds survive rounding (sigmoid(-30)
/// = 9e-14 > 0); the derivative is zero outside the clamp.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace exo::learning {

enum class BoundKind : std::uint8_t { kIdentity, kSigmoid, kSoftplus };
const char* boundKindName(BoundKind k);
BoundKind parseBoundKind(const std::string& name);

struct ActionBound {
  BoundKind kind{BoundKind::kIdentity};
  double lo{0.0}, hi{1.0};  ///< hi is used by sigmoid only
};

class ActionMap {
 public:
  static constexpr double kClamp = 30.0;

  ActionMap() = default;
  /// Throws exo::Error when a sigmoid bound has hi <= lo or a bound is not finite.
  explicit ActionMap(std::vector<ActionBound> bounds);
  /// All-identity map of size n.
  static ActionMap identity(int n);

  int size() const { return static_cast<int>(m_bounds.size()); }
  const std::vector<ActionBound>& bounds() const { return m_bounds; }

  /// a = map(u), element-wise. a must have the size of u (no allocation).
  void apply(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> a) const;
  Eigen::VectorXd apply(const Eigen::VectorXd& u) const;
  /// da_i/du_i.
  Eigen::VectorXd derivative(const Eigen::VectorXd& u) const;

 private:
  std::vector<ActionBound> m_bounds;
};

}  // namespace exo::learning
