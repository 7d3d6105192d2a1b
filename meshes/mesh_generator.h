#pragma once
/// Parametric closed meshes for exo links and human segments. Every shape is centred on the
/// origin of its frame with its axis (if any) along +y; place it with transformed().
/// Triangles are outward-oriented; all sizes in metres.
#include "meshes/triangle_mesh.h"

namespace exo::meshes {

struct BoxParams {
  Vector3 size{0.1, 0.1, 0.1};  ///< full edge lengths along x, y, z [m]
};

/// A solid cylinder approximated by a regular prism (polygon inscribed in the circle).
struct CylinderParams {
  double radius{0.02};  ///< circumradius of the polygon [m]
  double length{0.28};  ///< along y [m]
  int segments{48};     ///< polygon sides, >= 3
};

/// A hollow tube (prism walls); wall >= radius gives a solid cylinder.
struct TubeParams {
  double radius{0.02};  ///< outer circumradius [m]
  double wall{0.002};   ///< wall thickness [m]
  double length{0.28};  ///< along y [m]
  int segments{48};
};

/// A cylinder with hemispherical ends; `length` is the overall length, tip to tip.
struct CapsuleParams {
  double radius{0.05};
  double length{0.28};
  int segments{32};  ///< around the axis, >= 3
  int capRings{8};   ///< latitude steps per hemisphere, >= 1
};

/// An ellipsoid from a UV sphere scaled by the semi-axes.
struct EllipsoidParams {
  Vector3 semiAxes{0.045, 0.095, 0.025};  ///< along x, y, z [m]
  int segments{32};                       ///< longitude steps, >= 3
  int rings{16};                          ///< latitude steps, >= 2
};

/// An arrow from the origin along +y (prism shaft, pyramid head), e.g. a scaled cuff force.
struct ArrowParams {
  double length{0.1};        ///< tail to tip [m]
  double shaftRadius{0.004};
  double headRadius{0.01};
  double headLength{0.025};  ///< <= length
  int segments{16};
};

TriangleMesh makeBox(const BoxParams& p);
TriangleMesh makeArrow(const ArrowParams& p);
TriangleMesh makeCylinder(const CylinderParams& p);
TriangleMesh makeTube(const TubeParams& p);
TriangleMesh makeCapsule(const CapsuleParams& p);
TriangleMesh makeEllipsoid(const EllipsoidParams& p);

/// Each throws exo::Error naming the bad field.
void validate(const BoxParams& p);
void validate(const CylinderParams& p);
void validate(const TubeParams& p);
void validate(const CapsuleParams& p);
void validate(const EllipsoidParams& p);
void validate(const ArrowParams& p);

}  // namespace exo::meshes
