#include "meshes/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.h"

namespace exo::meshes {

void validate(const MassSpec& spec) {
  const char* name = spec.kind == MassSpec::Kind::kDensity ? "density" : "mass";
  EXO_THROW_UNLESS(std::isfinite(spec.value) && spec.value > 0, "{} must be > 0 {}, got {}", name,
                   spec.kind == MassSpec::Kind::kDensity ? "kg/m^3" : "kg", spec.value);
}

MassProperties calcMassProperties(const TriangleMesh& mesh, const MassSpec& spec,
                                  std::string_view what) {
  validate(spec);
  EXO_THROW_UNLESS(!mesh.triangles.empty(), "{}: mesh has no triangles", what);
  // Each triangle (a, b, c) and the reference point r span a tetrahedron of signed volume
  // det[a b c] / 6 (vertices relative to r). Summed over a closed surface these give the exact
  // integrals of 1, x and x x^T over the solid. Taking r at the vertex centroid keeps the
  // coordinates small, so no precision is lost to a large offset of the mesh from M's origin.
  const Vector3 r = calcVertexCentroid(mesh);
  const auto n = mesh.vertices.size();
  double sixVolume = 0.0;         // sum of det
  Vector3 firstMoment24 = Vector3::Zero();   // sum det (a+b+c)           = 24 * int x dV
  Matrix3 secondMoment120 = Matrix3::Zero(); // sum det (S S^T + sum vv^T) = 120 * int x x^T dV
  for (const auto& t : mesh.triangles) {
    EXO_DEMAND(t[0] < n && t[1] < n && t[2] < n, "{}: triangle index out of range", what);
    const Vector3 a = mesh.vertices[t[0]] - r, b = mesh.vertices[t[1]] - r,
                  c = mesh.vertices[t[2]] - r;
    const double det = a.dot(b.cross(c));
    const Vector3 s = a + b + c;
    sixVolume += det;
    firstMoment24 += det * s;
    secondMoment120 += det * (s * s.transpose() + a * a.transpose() + b * b.transpose() +
                              c * c.transpose());
  }
  const double volume = sixVolume / 6.0;
  const double diag = calcBoundingBoxDiagonal(mesh);
  // Below 1e-12 of the bounding cube the volume is round-off of a flat or self-cancelling mesh.
  EXO_THROW_UNLESS(volume > 1e-12 * diag * diag * diag,
                   "{}: enclosed volume is {:.6g} m^3 (must be > 0; {} means the faces point inward)",
                   what, volume, volume < 0 ? "negative" : "zero");

  const Vector3 p_rC = firstMoment24 / (24.0 * volume);
  // Covariance about the COM per unit density: int x x^T dV - V c c^T (c relative to r).
  const Matrix3 covariance = secondMoment120 / 120.0 - volume * p_rC * p_rC.transpose();
  const Matrix3 inertiaPerDensity = covariance.trace() * Matrix3::Identity() - covariance;

  const double density = spec.kind == MassSpec::Kind::kDensity ? spec.value : spec.value / volume;
  MassProperties props;
  props.volume = volume;
  props.mass = density * volume;
  props.com = r + p_rC;
  props.inertiaCom = density * inertiaPerDensity;
  props.inertiaCom = 0.5 * (props.inertiaCom + props.inertiaCom.transpose()).eval();
  return props;
}

Matrix3 calcInertiaAboutPoint(const MassProperties& props, const Vector3& p_MO) {
  const Vector3 d = props.com - p_MO;
  return props.inertiaCom +
         props.mass * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose());
}

Matrix3 calcInertiaInFrame(const MassProperties& props, const Matrix3& R_MF, const Vector3& p_MF) {
  return R_MF.transpose() * calcInertiaAboutPoint(props, p_MF) * R_MF;
}

MassProperties withMass(const MassProperties& props, double mass) {
  EXO_THROW_UNLESS(std::isfinite(mass) && mass > 0, "mass must be > 0 kg, got {}", mass);
  EXO_THROW_UNLESS(props.mass > 0, "cannot rescale a zero mass");
  MassProperties out = props;
  out.inertiaCom *= mass / props.mass;
  out.mass = mass;
  return out;
}

PrincipalInertia calcPrincipalInertia(const Matrix3& inertia) {
  Eigen::SelfAdjointEigenSolver<Matrix3> solver(0.5 * (inertia + inertia.transpose()));
  EXO_THROW_UNLESS(solver.info() == Eigen::Success, "inertia eigen-decomposition failed");
  PrincipalInertia p;
  p.moments = solver.eigenvalues();  // ascending
  p.axes = solver.eigenvectors();
  if (p.axes.determinant() < 0) p.axes.col(2) = -p.axes.col(2).eval();
  return p;
}

void validateInertia(double mass, const Matrix3& inertia, std::string_view what, double relTol) {
  EXO_THROW_UNLESS(std::isfinite(mass) && mass > 0, "{}: mass must be > 0 kg, got {}", what, mass);
  EXO_THROW_UNLESS(inertia.allFinite(), "{}: inertia has non-finite entries", what);
  const double trace = inertia.trace();
  const double tol = relTol * std::abs(trace);
  EXO_THROW_UNLESS((inertia - inertia.transpose()).cwiseAbs().maxCoeff() <= tol,
                   "{}: inertia is not symmetric", what);
  const Vector3 m = calcPrincipalInertia(inertia).moments;
  EXO_THROW_UNLESS(m(0) > tol, "{}: inertia is not positive definite (principal moments {} {} {} "
                   "kg m^2)", what, m(0), m(1), m(2));
  // Ascending order: only the largest moment can violate the triangle inequality.
  EXO_THROW_UNLESS(m(2) <= m(0) + m(1) + tol,
                   "{}: principal moments {} {} {} kg m^2 violate the triangle inequality "
                   "(largest > sum of the other two)", what, m(0), m(1), m(2));
}

void validate(const MassProperties& props, std::string_view what) {
  EXO_THROW_UNLESS(std::isfinite(props.volume) && props.volume > 0,
                   "{}: volume must be > 0 m^3, got {}", what, props.volume);
  validateInertia(props.mass, props.inertiaCom, what);
}

}  // namespace exo::meshes
