#pragma once
/// What a real exoskeleton's controller can see (DESIGN.md section 1): encoder readings and
/// cuff load-cell wrenches, after the configured noise, bias, bandwidth, delay and quantisation.
/// coupling/ fills it from its sensor models; control/ reads it. It never carries the truth.
#include <string>
#include <vector>

#include "core/types.h"

namespace exo {

/// One cuff load cell reading: the wrench the human applies to the exo at the cuff, expressed
/// in the cuff frame C and taken about the cuff frame origin. Layout [torque(3) N·m; force(3) N]
/// (Simbody's SpatialVec order).
struct CuffMeasurement {
  std::string name;   ///< cuff name, e.g. "upper_arm", "forearm", "handle"
  int exoLink{-1};    ///< index (0..4) of the exo link the cuff is mounted on
  Vector6 w_C{Vector6::Zero()};
};

/// The controller's view of the world at one control instant.
struct Observation {
  double t{0};                    ///< time [s]
  Vector5 q{Vector5::Zero()};     ///< encoder joint angles [rad], exo joint order
  Vector5 qdot{Vector5::Zero()};  ///< joint velocities from filtered differencing [rad/s]
  std::vector<CuffMeasurement> cuffs;  ///< one entry per cuff, in scenario order
  /// Interaction torque tau_int = sum_c J_c(q)^T w_c [N·m], size 5, computed by the sensor layer
  /// from the measured wrenches and the *nominal* cuff Jacobians (DESIGN.md item 4).
  Vector5 tauInt{Vector5::Zero()};
};

/// Encoder model: quantisation step and velocity filter (DESIGN.md section 5).
struct EncoderParams {
  double resolution{2.0 * 3.14159265358979323846 / (1 << 17)};  ///< [rad] per count (17-bit)
  double velocityCutoffHz{200.0};  ///< first-order low-pass on the differenced velocity [Hz]
};

/// Six-axis load-cell model, per cuff.
struct LoadCellParams {
  double forceNoiseSd{0.0};    ///< white noise standard deviation on each force axis [N]
  double torqueNoiseSd{0.0};   ///< white noise standard deviation on each torque axis [N·m]
  Vector6 bias{Vector6::Zero()};  ///< constant bias, [torque; force] [N·m, N]
  double bandwidthHz{500.0};   ///< first-order low-pass cut-off [Hz]; <= 0 means none
  double delay{0.0};           ///< transport delay [s], rounded to whole control periods
};

}  // namespace exo
