#pragma once
/// What a controller may know of the exo's dynamics: its own nominal model (docs/architecture.md "The libraries").
/// NominalModel implements it from Simbody; tests implement it analytically for tiny plants.
#include "core/types.h"

namespace exo {

class ExoDynamics {
 public:
  virtual ~ExoDynamics() = default;
  /// G(q) [N·m], convention M q'' + C q' + G + f = u + tau_int.
  virtual Vector5 calcGravity(const Vector5& q) const = 0;
  /// C(q, q') q' [N·m].
  virtual Vector5 calcCoriolis(const Vector5& q, const Vector5& qdot) const = 0;
  /// M(q) [kg m^2], symmetric positive definite.
  virtual Matrix5 calcMassMatrix(const Vector5& q) const = 0;
  /// The friction f(q') the model believes in [N·m].
  virtual Vector5 calcFriction(const Vector5& qdot) const = 0;

  /// C(q, v) w in the Christoffel form whose matrix makes M' - 2C skew (Slotine-Li): since
  /// c(v) = C(q, v) v is quadratic in v, C(q, v) w = (c(v + w) - c(v - w)) / 4 (polarisation).
  Vector5 calcCoriolisBilinear(const Vector5& q, const Vector5& v, const Vector5& w) const {
    return 0.25 * (calcCoriolis(q, v + w) - calcCoriolis(q, v - w));
  }
};

}  // namespace exo
