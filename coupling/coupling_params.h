#pragma once
/// Plain parameter structs of the straps and sensors (no Simbody), so scenario files and
/// training configurations can carry them without pulling in the simulator headers.
#include <optional>
#include <string>
#include <vector>

#include "core/observation.h"
#include "core/types.h"

namespace exo::coupling {

enum class StrapModel { kLinear, kExponential };

/// One cuff: strap + soft tissue as a 6-axis element, and the contact patch its comfort metrics
/// use. The defaults (upper-arm and forearm cuffs) follow the measurements of Schiebl et al.,
/// Sensors 2025 (doi:10.3390/s25154605, median linear stiffness per axis of an upper-arm cuff on
/// 21 subjects); every value and its source: docs/sensors_actuators_cuffs.md. Cuff axes are the
/// exo link's: x antero-posterior, y along the segment, z latero-medial (arm hanging).
struct StrapParams {
  std::string name{"forearm"};        ///< cuff name
  std::string exoFrame{"forearm"};    ///< exo frame (ExoParams::frames) the cuff is mounted on
  std::string humanSegment{"forearm"};///< upper_arm | forearm | hand
  /// The human side: the cuff centre this far along the segment from its proximal joint centre,
  /// axes the segment's (docs/conventions.md) [m]. Unset: strapped on where the exo cuff is at the
  /// strap-on posture, which the exo then shares with the human (the anatomical exo).
  std::optional<double> segmentDistance;
  /// The scenario's mount (`exo_link` and `pose`, resolved into an exo frame named after the cuff
  /// by the scenario loader): a frame of the exo, and the cuff's pose in it (URDF xyz, rpy).
  std::string exoLink;
  Vector3 mountXyz{Vector3::Zero()}, mountRpy{Vector3::Zero()};
  StrapModel model{StrapModel::kLinear};
  Vector3 stiffness{3700.0, 2250.0, 3150.0};  ///< k_i, cuff axes [N/m] (Schiebl 2025: 2.1-4.5 kN/m)
  Vector3 damping{26.0, 16.0, 22.0};          ///< c_i = 7 ms x k_i [N s/m] (docs: energy loss per cycle)
  /// k_r per cuff axis [N m/rad] (Schiebl 2025: 0.185 / 0.035 / 0.21 N m/deg about the transverse,
  /// longitudinal and latero-medial axes); exactly conservative (see strap.h).
  Vector3 rotationalStiffness{10.6, 2.0, 12.0};
  double rotationalDamping{0.05};     ///< c_r [N m s/rad]
  double exponentialScale{0.01};      ///< x0 [m] of the exponential model
  double freePlay{0.0};               ///< dead zone per axis [m]
  /// Contact patch (comfort metrics only): cuff width along the segment and the limb's diameter
  /// under it [m]. Pressure = transverse force / (width x diameter) (projected area); shear =
  /// sqrt(axial force^2 + (axial torque / radius)^2) / (width x pi x diameter) (wrapped area).
  double contactWidth{0.07};
  double contactDiameter{0.075};
};

void validate(const StrapParams& p);

/// The three default cuffs: upper arm, forearm, hand handle.
std::vector<StrapParams> defaultStraps();

struct SensorParams {
  EncoderParams encoder;
  LoadCellParams loadCell;
};

/// The realistic defaults (EncoderParams{}, LoadCellParams{}): noise, bias, drift, bandwidth and
/// bus delay on. The scenario preset `realistic`.
SensorParams realisticSensors();
/// The scenario preset `ideal` for studies: exact encoder angles (velocity: the raw difference of
/// them), load cells without noise, bias, drift, filter or delay.
SensorParams idealSensors();

/// Comfort thresholds the cuff pressure and shear are compared with [Pa]; sources:
/// docs/sensors_actuators_cuffs.md.
struct ComfortThresholds {
  double pressureDiscomfort{4300.0};  ///< capillary closing pressure, 32 mmHg (Landis 1930)
  double pressurePain{17300.0};       ///< pain threshold, 20 cm^2 surface, women (Kozinc et al. 2021)
  double shearDiscomfort{2150.0};     ///< half the pressure value (plausible assumption, see docs)
  double shearPain{8650.0};           ///< half the pressure value (plausible assumption, see docs)
};

}  // namespace exo::coupling
