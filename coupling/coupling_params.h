#pragma once
/// Plain parameter structs of the straps and sensors (no Simbody), so scenario files and
/// training configurations can carry them without pulling in the simulator headers.
#include <string>
#include <vector>

#include "core/observation.h"
#include "core/types.h"

namespace exo::coupling {

enum class StrapModel { kLinear, kExponential };

struct StrapParams {
  std::string name{"forearm"};        ///< cuff name
  std::string exoFrame{"forearm"};    ///< exo frame (ExoParams::frames) the cuff is mounted on
  std::string humanSegment{"forearm"};///< upper_arm | forearm | hand
  StrapModel model{StrapModel::kLinear};
  Vector3 stiffness{Vector3::Constant(3000.0)};  ///< k_i, cuff axes [N/m] (measured 2-4.5 kN/m)
  Vector3 damping{Vector3::Constant(30.0)};       ///< c_i [N s/m]
  double rotationalStiffness{5.0};    ///< k_r [N m/rad]
  double rotationalDamping{0.05};     ///< c_r [N m s/rad]
  double exponentialScale{0.01};      ///< x0 [m] of the exponential model
  double freePlay{0.0};               ///< dead zone per axis [m]
};

void validate(const StrapParams& p);

/// The three default cuffs: upper arm, forearm, hand handle.
std::vector<StrapParams> defaultStraps();

struct SensorParams {
  EncoderParams encoder;
  LoadCellParams loadCell;
};

}  // namespace exo::coupling
