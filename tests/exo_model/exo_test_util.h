#pragma once
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/rng.h"
#include "exo_model/exo_builder.h"

namespace exo::test {

/// Random joint angles inside the preset's ranges (margin 0.05 rad).
inline Vector5 randomQ(const ExoParams& p, Rng& rng) {
  Vector5 q;
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& r = p.limits[static_cast<std::size_t>(i)];
    q[i] = sampleUniform(rng, r.lower + 0.05, r.upper - 0.05);
  }
  return q;
}

inline Vector5 randomVector(Rng& rng, double scale) {
  Vector5 v;
  for (int i = 0; i < kNumJoints; ++i) v[i] = scale * sampleUniform(rng, -1.0, 1.0);
  return v;
}

/// Central differences (h = 1e-6) of a point that `pointAt(state)` reads off the exo at q:
/// truncation O(h^2) ~ 1e-12, rounding ~ 1e-16 / h = 1e-10.
template <class PointAt>
Matrix35 centralDifferenceJacobian(const ExoSystem& sys, SimTK::State& s, const Vector5& q,
                                   PointAt&& pointAt) {
  const double h = 1e-6;
  Matrix35 J;
  for (int i = 0; i < kNumJoints; ++i) {
    Vector5 qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    sys.exo().setQ(s, qp);
    sys.system().realize(s, SimTK::Stage::Position);
    const Vector3 a = pointAt(s);
    sys.exo().setQ(s, qm);
    sys.system().realize(s, SimTK::Stage::Position);
    J.col(i) = (a - pointAt(s)) / (2 * h);
  }
  return J;
}

inline Matrix3 toMatrix3(const SimTK::Rotation& R) {
  Matrix3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R.asMat33()(r, c);
  return m;
}

}  // namespace exo::test
