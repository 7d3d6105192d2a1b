#pragma once
/// The sliding-mode building blocks, element-wise on 5-vectors.
#include <algorithm>
#include <cmath>

#include "core/types.h"

namespace exo::control {

/// sign(s) or, with a boundary layer phi > 0, the saturation sat(s / phi) (continuous inside
/// |s| < phi, so a 1 kHz sampled law does not chatter: docs/architecture.md "Facts about the dependencies").
inline double switching(double s, double phi) {
  if (phi > 0) return std::clamp(s / phi, -1.0, 1.0);
  return (s > 0) - (s < 0);
}

/// |x|^gamma sign(x).
inline double signedPower(double x, double gamma) {
  return std::copysign(std::pow(std::abs(x), gamma), x);
}

/// The exponential reaching law with the corrections of docs/architecture.md correction 3:
///   u_sw = (K1 + s0 (K3^(|s|/s0) - 1)) sign(s) + K2 |s|^0.5 sign(s)   [N·m]
/// s0 [N·m] makes the exponent dimensionless; for |s| << s0 the K3 term is ~ |s| ln K3.
/// sign() is the boundary-layer switching function above for the K1 term; the K2 and K3 terms
/// are continuous already.
inline double reachingLaw(double s, double k1, double k2, double k3, double s0, double phi) {
  const double a = std::abs(s);
  const double sg = (s > 0) - (s < 0);
  return k1 * switching(s, phi) + s0 * (std::pow(k3, a / s0) - 1.0) * sg + k2 * std::sqrt(a) * sg;
}

}  // namespace exo::control
