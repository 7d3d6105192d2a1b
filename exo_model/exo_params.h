#pragma once
/// Parameters of an exoskeleton of numJoints() <= kMaxExoJoints joints (the presets: 5): kinematic
/// preset, joint names, link inertias, joint ranges, actuators (docs/architecture.md ("Corrections to the reference paper", "The human arm")). Immutable plain data; validated once when a model is
/// built. Frames and signs: docs/conventions.md.
#include <array>
#include <string>
#include <vector>

#include "core/serial_chain.h"
#include "core/types.h"

namespace exo {

enum class KinematicPreset {
  kSeedDh,      ///< the reference paper's eqs. 3-7 with the eq. 3 fix (exo-alone replays only)
  kAnatomical,  ///< shoulder z,-x,y + elbow + pronation, axes through the wearer's joints
  kUrdf,        ///< a serial chain read from a URDF (ExoParams::geometry; exo_model/urdf_exo.h)
};

/// "seed-dh" or "anatomical"; throws exo::Error for anything else ("urdf" is not a preset name:
/// a URDF exo comes from its file).
KinematicPreset parseKinematicPreset(const std::string& name);
const char* toString(KinematicPreset preset);

/// Mass properties of one link, in the link's body frame.
struct LinkInertia {
  double mass{1.0};                          ///< [kg]
  Vector3 com{Vector3::Zero()};              ///< centre of mass in the link frame [m]
  Matrix3 inertiaCom{Matrix3::Identity() * 1e-3};  ///< inertia about the COM, link axes [kg m^2]
};

/// Motor + gear of one joint. All quantities are on the joint (output) side unless named rotor.
/// Defaults (a shoulder joint: 40 mm brushless motor + 80:1 harmonic drive) and their sources:
/// docs/sensors_actuators_cuffs.md ("Actuators").
struct ActuatorParams {
  double gearRatio{80.0};          ///< N [-]
  double rotorInertia{3.3e-6};     ///< rotor inertia on the motor side [kg m^2]
  double viscous{0.2};             ///< viscous friction [N·m·s/rad]
  double coulomb{1.0};             ///< Coulomb friction level [N·m] (harmonic-drive backdriving)
  /// tanh smoothing velocity of the Coulomb term [rad/s]. A numerical regularisation of the
  /// friction discontinuity: at 0.05 rad/s the harmonic-drive friction levels made RK-Merson at
  /// 1e-5 take 1.52 steps per 1 ms period (2 s bench world); at 0.1 it takes 1 (measured).
  double coulombVelocity{0.1};
  double bandwidthHz{80.0};        ///< first-order torque bandwidth [Hz]; <= 0: instantaneous
  double delay{0.001};             ///< compute/communication delay [s]
  double torqueLimit{40.0};        ///< |u| limit at the joint [N·m]

  /// Reflected rotor inertia J_r N^2 [kg m^2], added to the joint's diagonal of M.
  double reflectedInertia() const { return rotorInertia * gearRatio * gearRatio; }
};

struct JointRange {
  double lower{-3.0};  ///< [rad]
  double upper{3.0};   ///< [rad]
};

/// Lengths of the seed-dh chain (paper eqs. 3-7), in metres.
struct SeedDhLengths {
  double r{0.06035};     ///< eq. 3 offset, 60.35 mm
  double scap{0.100};    ///< eq. 4
  double link{0.300};    ///< eq. 5
  double unit{0.001};    ///< eq. 6 printed unit offset, read as 1 mm
  double fullarm{0.250}; ///< eq. 7
};

/// A frame fixed on an exo link: cuff mounts, the handle, the end effector, a URDF link's frame.
struct ExoFrameSpec {
  std::string name;
  int link{4};                        ///< 0..numJoints()-1
  Vector3 p_L{Vector3::Zero()};       ///< origin in the link frame [m]
  Matrix3 R_LF{Matrix3::Identity()};  ///< axes in the link frame (a cuff's axes: its strap axes)
};

/// How joint i of a URDF exo hangs link i from link i-1 (from the base for i = 0): the link frame
/// C_i is X_{P C}(q) = X_{P J} M(q), with M a rotation by q about `axis` (revolute) or a
/// translation by q along it (prismatic; q in metres), as URDF defines it.
struct ExoJointGeometry {
  ChainJointKind kind{ChainJointKind::kRevolute};
  Matrix3 R_PJ{Matrix3::Identity()};  ///< joint frame in the parent link frame (URDF <origin>)
  Vector3 p_PJ{Vector3::Zero()};      ///< [m]
  Vector3 axis{Vector3::UnitZ()};     ///< unit axis in J
};

/// A joint with no actuator: a spring, a damper and Coulomb friction about a rest value (an
/// alignment mechanism's passive joint, a cuff's slide). Its encoder is still read; the
/// controllers' command on it is dropped by the actuator model.
struct PassiveJointParams {
  bool passive{false};
  double stiffness{0.0};  ///< [N m/rad] or [N/m]
  double damping{0.0};    ///< [N m s/rad] or [N s/m]
  double friction{0.0};   ///< Coulomb level [N m] or [N], smoothed as the actuators' (tanh)
  double rest{0.0};       ///< [rad] or [m]
};

struct ExoParams {
  KinematicPreset preset{KinematicPreset::kAnatomical};
  SeedDhLengths seedDh;
  double upperArmLength{0.28};        ///< shoulder centre to elbow centre [m] (anatomical)
  double forearmLength{0.26};         ///< elbow centre to wrist centre [m] (anatomical)
  double upperArmCuffDistance{0.14};  ///< upper-arm cuff centre below the shoulder [m]
  double forearmCuffDistance{0.16};   ///< forearm cuff centre below the elbow [m]
  double handleOffset{0.07};          ///< palm (handle) beyond the wrist [m]
  /// kUrdf: one entry per joint (the presets build their joints from the lengths above). The
  /// file it was read from, for messages and summaries.
  std::vector<ExoJointGeometry> geometry;
  std::string source;

  /// Joint names, in joint order: the names of every output (CSV columns, summary keys) and of
  /// the per-joint YAML keys. The presets use kJointNames. Link i is the body joint i carries.
  std::vector<std::string> jointNames{kJointNames.begin(), kJointNames.end()};
  std::vector<LinkInertia> links = std::vector<LinkInertia>(kNumJoints);      ///< one per joint
  std::vector<ActuatorParams> actuators = std::vector<ActuatorParams>(kNumJoints);
  std::vector<JointRange> limits = std::vector<JointRange>(kNumJoints);
  /// Empty (every joint actuated) or one per joint.
  std::vector<PassiveJointParams> passive;

  double stopStiffness{200.0};    ///< joint-stop stiffness [N·m/rad]
  double stopDissipation{1.0};    ///< Hunt-Crossley dissipation of the stops [s/rad]
  Vector3 gravity{0.0, -9.80665, 0.0};  ///< [m/s^2] in ground

  /// Kinematic zero of each joint in encoder coordinates [rad]: link i sits where an exact model
  /// puts it at q_i + jointOffset_i. The plant keeps 0; a nominal model with an encoder-calibration
  /// error has it non-zero (NominalModelErrors::jointOffset). |offset| < 0.2 rad.
  ExoVector jointOffset{ExoVector::Zero(kNumJoints)};

  bool friction{true};            ///< viscous + smoothed Coulomb friction
  bool reflectedInertia{true};    ///< rotor inertia J_r N^2 on M's diagonal
  bool actuatorDynamics{true};    ///< torque bandwidth and delay (ExoActuatorModel)
  bool jointStops{true};

  /// Cuff mounts, handle and end effector. Anatomical: "upper_arm" (link 2), "forearm" (link 3),
  /// "handle" (link 4, at the palm), "end_effector" (= handle point). Seed-dh: "end_effector" at
  /// the origin of DH frame 5.
  std::vector<ExoFrameSpec> frames;

  int findFrame(const std::string& name) const;  ///< index into frames, or -1
  /// Number of joints (= links), 1..kMaxExoJoints.
  int numJoints() const { return static_cast<int>(jointNames.size()); }
  /// Index of the joint called `name`, or -1.
  int findJoint(const std::string& name) const;
  /// Whether joint i has no actuator (passive[i].passive).
  bool isPassive(int i) const { return !passive.empty() && passive[static_cast<std::size_t>(i)].passive; }
  /// The reflected rotor inertia on joint i's diagonal of M when the model includes it (0 for a
  /// passive joint) [kg m^2] or [kg].
  double armature(int i) const {
    return reflectedInertia && !isPassive(i) ? actuators[static_cast<std::size_t>(i)].reflectedInertia() : 0.0;
  }
  /// Whether joint i is prismatic (URDF exos only).
  bool isPrismatic(int i) const {
    return !geometry.empty() && geometry[static_cast<std::size_t>(i)].kind == ChainJointKind::kPrismatic;
  }
};

/// Default parameters of a preset. Link lengths of the anatomical preset may be adjusted to the
/// wearer; link inertias and frames follow the lengths.
ExoParams makeExoParams(KinematicPreset preset, double upperArmLength = 0.28,
                        double forearmLength = 0.26);

/// Recomputes the default link inertias and frames of `p` for its current lengths.
void applyDefaultGeometry(ExoParams& p);

/// The rotation of URDF's roll-pitch-yaw angles: R = Rz(yaw) Ry(pitch) Rx(roll) [rad].
Matrix3 rotationFromRpy(const Vector3& rpy);

/// Inertia about the COM of a solid cylinder of mass m, length len and radius rad whose axis is
/// `axis` (0 = x, 1 = y, 2 = z) of the link frame [kg m^2].
Matrix3 solidCylinderInertia(double mass, double length, double radius, int axis);

/// Throws exo::Error naming `key` when the link's mass, COM or inertia (symmetric, positive
/// definite, triangle inequality) is invalid.
void validate(const LinkInertia& link, const std::string& key);

/// Throws exo::Error naming the first bad field ("exo.links.elbow_flexion.mass must be > 0 ...").
void validate(const ExoParams& p);

}  // namespace exo
