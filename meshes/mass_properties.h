#pragma once
/// Exact mass properties of closed triangle meshes (signed tetrahedra / divergence theorem),
/// and the checks an inertia must pass before a Simbody body takes it.
#include <string_view>

#include "core/types.h"
#include "meshes/triangle_mesh.h"

namespace exo::meshes {

/// How the mass of a uniform solid is set: a density [kg/m^3] or a total mass [kg].
struct MassSpec {
  enum class Kind { kDensity, kMass };
  Kind kind{Kind::kDensity};
  double value{1000.0};  ///< density [kg/m^3] or mass [kg], > 0

  static MassSpec density(double rho) { return {Kind::kDensity, rho}; }
  static MassSpec mass(double m) { return {Kind::kMass, m}; }
};

/// Throws exo::Error unless the value is finite and > 0.
void validate(const MassSpec& spec);

/// Mass properties of a uniform solid, all in the mesh frame M.
struct MassProperties {
  double volume{0.0};                  ///< [m^3], > 0
  double mass{0.0};                    ///< [kg]
  Vector3 com{Vector3::Zero()};        ///< p_MC: centre of mass C in M [m]
  Matrix3 inertiaCom{Matrix3::Zero()}; ///< I_C: inertia about C, expressed in M [kg m^2]
};

/// Principal moments [kg m^2] in ascending order and the principal axes as the columns of a
/// right-handed rotation R_MP (axes expressed in M).
struct PrincipalInertia {
  Vector3 moments{Vector3::Zero()};
  Matrix3 axes{Matrix3::Identity()};
};

/// Volume, COM and inertia of the solid bounded by a closed, consistently outward-oriented
/// triangle mesh, for a density or a target mass. The integrals are taken in double about the
/// vertex centroid, so a mesh far from the origin of M loses no precision. Throws exo::Error if
/// the enclosed volume is zero or negative (inside-out mesh); the mesh is not otherwise checked
/// (see mesh_validation.h). `what` names the mesh in messages (e.g. its file).
MassProperties calcMassProperties(const TriangleMesh& mesh, const MassSpec& spec,
                                  std::string_view what = "mesh");

/// Inertia about point O (p_MO in M), expressed in M [kg m^2] (parallel-axis theorem).
Matrix3 calcInertiaAboutPoint(const MassProperties& props, const Vector3& p_MO);

/// Inertia about the origin of frame F, expressed in F, for the pose X_MF = (R_MF, p_MF) of F in M.
Matrix3 calcInertiaInFrame(const MassProperties& props, const Matrix3& R_MF, const Vector3& p_MF);

/// Same properties with the mass (and the inertia with it) scaled to `mass` [kg].
MassProperties withMass(const MassProperties& props, double mass);

/// Eigen-decomposition of a symmetric inertia matrix.
PrincipalInertia calcPrincipalInertia(const Matrix3& inertia);

/// Throws exo::Error naming `what` unless the mass is > 0, the inertia is symmetric, positive
/// definite and its principal moments satisfy the triangle inequality (each <= sum of the other
/// two), within a relative tolerance `relTol` of the trace. Exo and human models call this on
/// inertias taken from meshes.
void validateInertia(double mass, const Matrix3& inertia, std::string_view what,
                     double relTol = 1e-9);

/// validateInertia on props.mass and props.inertiaCom.
void validate(const MassProperties& props, std::string_view what);

}  // namespace exo::meshes
