#pragma once
// Helpers shared by the meshes tests.
#include <Eigen/Geometry>
#include <string>

#include "core/types.h"
#include "meshes/triangle_mesh.h"

namespace exo::meshes::test {

inline Matrix3 someRotation() {
  return (Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()) *
          Eigen::AngleAxisd(-1.9, Vector3(-2, 0.5, 1).normalized()))
      .toRotationMatrix();
}

/// Largest entry of |A - B| relative to the largest entry of |B|.
inline double relDiff(const Matrix3& A, const Matrix3& B) {
  return (A - B).cwiseAbs().maxCoeff() / B.cwiseAbs().maxCoeff();
}

/// Independent reference: integrals of 1, x and x x^T [per unit density] over the solid, by
/// signed tetrahedra from an arbitrary apex `o` (not the library's vertex centroid), each
/// tetrahedron's second moment taken from its own centroid and covariance:
/// int_T (x-o)(x-o)^T = V (sum_{i<=j} sym(v_i v_j^T)) / 10 for vertices v relative to o, with the
/// apex at 0. Returns volume, first moment about o, inertia tensor about o.
struct Integrals {
  double volume{0};
  Vector3 firstMoment{Vector3::Zero()};  // int (x - o) dV
  Matrix3 inertiaAboutO{Matrix3::Zero()};
};
inline Integrals integrateAbout(const TriangleMesh& m, const Vector3& o) {
  Integrals r;
  Matrix3 cov = Matrix3::Zero();
  for (const auto& t : m.triangles) {
    const Vector3 v[4] = {Vector3::Zero(), m.vertices[t[0]] - o, m.vertices[t[1]] - o,
                          m.vertices[t[2]] - o};
    const double vol = v[1].dot(v[2].cross(v[3])) / 6.0;
    r.volume += vol;
    r.firstMoment += vol * (v[1] + v[2] + v[3]) / 4.0;
    Matrix3 s = Matrix3::Zero();
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j) s += 0.5 * (v[i] * v[j].transpose() + v[j] * v[i].transpose());
    cov += vol * s / 10.0;
  }
  r.inertiaAboutO = cov.trace() * Matrix3::Identity() - cov;
  return r;
}

}  // namespace exo::meshes::test
