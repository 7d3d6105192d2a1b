#pragma once
/// Parameters of one simulated human subject (right arm): anthropometry, joints, muscles,
/// torque actuators, motor-control options. Plain data with working defaults; validate() once
/// when a model is built. Frames and joint order: docs/conventions.md.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace exo::human {

enum class Sex { kMale, kFemale };
const char* toString(Sex s);

inline constexpr int kNumMuscles = 6;
/// The six arm26 muscles, in this order everywhere (moment-arm rows, activations, YAML).
inline constexpr std::array<const char*, kNumMuscles> kMuscleNames = {
    "BIClong", "BICshort", "BRA", "TRIlong", "TRIlat", "TRImed"};
/// DOFs driven by lumped torque actuators: the shoulder (arm26 has no deltoid, pectoralis,
/// rotator cuff) and pronation (arm26 has no pronator/supinator). The elbow has muscles only.
inline constexpr int kNumTorqueActuators = 4;
inline constexpr std::array<int, kNumTorqueActuators> kTorqueActuatorDofs = {0, 1, 2, 4};

/// One rigid segment, in its own frame (parallel to G at the zero posture, origin at the
/// proximal joint centre, the segment along -y).
struct SegmentParams {
  double mass{1.0};            ///< [kg]
  double length{0.3};          ///< proximal to distal joint centre (hand: to MET3) [m]
  Vector3 com{0, -0.15, 0};    ///< centre of mass in the segment frame [m]
  Vector3 inertia{0.01, 0.002, 0.01};  ///< principal moments about the COM, segment axes x,y,z [kg m^2]
};

/// One Hill-type muscle-tendon unit (Thelen 2003 curves, rigid tendon). Path geometry is fixed
/// (arm26, scaled with the segment lengths); these are the per-subject numbers.
struct MuscleParams {
  double max_isometric_force{500};    ///< F0 before the subject's strength factor [N]
  double optimal_fiber_length{0.1};   ///< l0 [m]
  double tendon_slack_length{0.1};    ///< lts [m]
  double pennation_at_optimal{0.0};   ///< alpha0 [rad]
  double max_contraction_velocity{10};  ///< Vmax [l0/s]
  double activation_time_constant{0.01};    ///< [s]
  double deactivation_time_constant{0.04};  ///< [s]
};

/// Thelen (2003) curve shape constants, as arm26 uses them.
struct MuscleCurveParams {
  double kshape_active{0.5};      ///< gamma of the Gaussian active force-length curve
  double kshape_passive{4.0};     ///< k_PE of the exponential passive curve
  double fmax_muscle_strain{0.6}; ///< passive strain at which passive force = F0
  double af{0.3};                 ///< force-velocity shape factor
  double flen{1.8};               ///< eccentric plateau (normalised force)
  /// Tendon strain at F0 (Thelen 2003, arm26's FmaxTendonStrain). With the rigid tendon
  /// (HumanParams::tendon, the default) its stiffness enters only in series with the short-range
  /// stiffness; with the compliant tendon the force path's tendon stretches along this curve.
  double fmax_tendon_strain{0.033};
};

/// Passive behaviour and range of one joint (convention angle, docs/conventions.md).
struct JointParams {
  double lower{-1.0}, upper{1.0};  ///< range of motion [rad]
  double stiffness{1.0};           ///< passive stiffness about `rest` [N m/rad]
  double rest{0.0};                ///< passive rest angle [rad]
  double damping{0.3};             ///< passive viscous damping [N m s/rad]
  double limit_stiffness{100.0};   ///< stiffness beyond the range [N m/rad]
  double limit_damping{2.0};       ///< damping beyond the range (ramps in over 0.01 rad) [N m s/rad]
};

struct TorqueActuatorParams {
  double max_torque{30.0};      ///< |torque| at |activation| 1 before the strength factor [N m]
  double time_constant{0.03};   ///< first-order activation time constant [s]
};

/// The motor controller's delayed feedback (human_model/motor_control.h): the correction
/// M(p) (w^2 (q_d(t-d) - q_s) + 2 zeta w (qd_d(t-d) - qd_s)) on the sensed state q_s of one
/// sensory delay d ago against what was intended then, M(p) the internal model's mass matrix at
/// the estimated posture, so the loop has the same natural frequency w on every joint whatever
/// its inertia. w d must stay well below 1 rad for the delayed loop to be stable.
struct FeedbackParams {
  Vector5 natural_frequency{1.5, 1.5, 1.5, 1.5, 1.5};  ///< w / (2 pi) [Hz]
  double damping_ratio{1.0};                           ///< zeta [-]
};

/// Velocity-dependent stretch reflex (spasticity model): extra excitation of a muscle that is
/// being stretched faster than the threshold, seen after the reflex delay.
struct ReflexParams {
  bool enabled{false};
  /// Which muscles have the reflex (kMuscleNames order); all by default.
  std::array<bool, kNumMuscles> muscles{true, true, true, true, true, true};
  double gain{0.5};              ///< excitation per (l0/s) of stretch velocity above threshold
  double velocity_threshold{0.1};///< [l0/s]
  double delay{0.03};            ///< [s]
};

/// Short-range stiffness of active muscle (the cross-bridges' stiffness for small stretches;
/// Rack & Westbury 1974, Cui et al. 2008 J Biomech 41:1945, Hu, Murray & Perreault 2011
/// J Neurophysiol 105:1633): an active muscle resists a stretch dL from its reference length (the
/// motor plan's length at the intended posture) with stiffness gamma F_iso / l0, F_iso its
/// isometric active force, over an elastic range of a few per cent of l0, beyond which it
/// yields: F = gamma delta F_iso tanh(dL / (delta l0)). The lumped torque actuators (the
/// shoulder's and forearm's muscle groups) get the same law at joint level with a typical
/// moment-arm-to-fibre-length ratio rho: tau = -gamma delta |tau_act| tanh(rho dq / delta).
struct ShortRangeStiffnessParams {
  bool enabled{true};
  double gamma{23.4};            ///< normalised stiffness [F_iso / l0] (Cui et al. 2008)
  double elastic_range{0.01};    ///< delta: stretch where the stiffness yields [l0]
  /// rho = moment arm / optimal fibre length of the main muscles of each lumped group
  /// (kTorqueActuatorDofs order: shoulder flexion (anterior deltoid, clavicular pectoralis),
  /// abduction (middle deltoid, supraspinatus), rotation (rotator cuff), pronation (pronator
  /// teres, supinator)) [-]; human_model/README.md has the anatomy behind the defaults.
  std::array<double, kNumTorqueActuators> lumped_moment_arm_ratio{0.12, 0.2, 0.25, 0.2};
};

/// Tremor: band-limited torque noise (a second-order resonator driven by white noise).
struct TremorParams {
  bool enabled{false};
  double frequency{6.0};   ///< centre frequency [Hz]
  double bandwidth{2.0};   ///< -3 dB bandwidth [Hz]
  Vector5 amplitude{0.3, 0.3, 0.2, 0.3, 0.05};  ///< RMS torque per DOF [N m]
  std::uint64_t seed{1};   ///< noise stream of this subject's tremor
};

/// Co-contraction (human_model/README.md, "Co-contraction"): at level C in [0, 1] every muscle
/// keeps at least the activation C x kMaxCocontractionActivation and each lumped torque
/// actuator stands for an agonist/antagonist pair co-activated at that level, while static
/// optimisation still delivers the requested net joint torques. C = 0 is the minimum-effort
/// solution (no co-contraction); C = 1 a strong co-contraction: every muscle at >= 10 % of its
/// maximal activation, which roughly doubles the shoulder and elbow stiffness of a relaxed hold
/// (docs/models.md, "Co-contraction"). Higher floors make some postures oscillate: the plan at
/// the delayed estimate then cancels the co-activated muscles' force-length stiffness too late.
inline constexpr double kMaxCocontractionActivation = 0.1;

/// The muscles' tendon (human_model/muscle_model.h): rigid (at its slack length; the default)
/// or compliant (Thelen 2003's elastic tendon, the fibre solved in equilibrium with it).
enum class TendonModel { kRigid, kCompliant };
const char* toString(TendonModel t);

struct HumanParams {
  std::string name{"male50"};
  Sex sex{Sex::kMale};
  double body_mass{73.0};    ///< [kg]
  double height{1.741};      ///< [m]
  double strength_factor{1.0};  ///< scales every max isometric force and torque limit
  SegmentParams upper_arm, forearm, hand;
  std::array<JointParams, kNumJoints> joints;
  std::array<MuscleParams, kNumMuscles> muscles;
  MuscleCurveParams curves;
  std::array<TorqueActuatorParams, kNumTorqueActuators> torque_actuators;
  double reserve_max_torque{10.0};  ///< |reserve torque| at |command| 1, every DOF [N m]
  double sensory_delay{0.04};       ///< feedback delay of the motor controller [s]
  FeedbackParams feedback;
  ReflexParams reflex;
  TremorParams tremor;
  ShortRangeStiffnessParams short_range_stiffness;
  /// Co-contraction level C in [0, 1] (kMaxCocontractionActivation); 0 = none. A scenario's
  /// human.cocontraction (a number or a function of time) replaces it.
  double cocontraction{0.0};
  /// Signal-dependent motor noise: the SD of each muscle's (and torque actuator's) excitation
  /// noise is this coefficient times its mean excitation, band-limited (MotorController); 0 = off.
  double motor_noise{0.0};
  /// The muscles' tendon: rigid (the default, the model before compliant tendons existed) or
  /// compliant (subject key `tendon`, scenario key human.tendon).
  TendonModel tendon{TendonModel::kRigid};
};

/// Throws exo::Error naming the field and the expected range.
void validate(const HumanParams& p);

/// de Leva (1996) Table 4 fractions for the upper arm, forearm and hand of one sex.
struct DeLevaSegment {
  double mass_fraction;   ///< of body mass
  double com_fraction;    ///< of segment length, from the proximal end
  double r_sagittal, r_transverse, r_longitudinal;  ///< radii of gyration / segment length
  double length;          ///< mean segment length of de Leva's sample [m]
};
struct DeLevaTable {
  DeLevaSegment upper_arm, forearm, hand;
  double stature;   ///< mean stature of the sample [m]
  double mass;      ///< mean body mass of the sample [kg]
};
const DeLevaTable& deLevaTable(Sex sex);

/// Segment parameters of a sex/mass/height from de Leva (1996) Table 4: masses = fraction x
/// body mass, lengths = de Leva's mean length x height / de Leva's mean stature, COM on the
/// long axis, principal inertias m (r L)^2 with sagittal -> x (about the anteroposterior axis),
/// transverse -> z (about the mediolateral axis), longitudinal -> y.
SegmentParams deLevaSegment(const DeLevaSegment& s, double bodyMass, double lengthScale);

/// Subject with every field derived from sex, mass and height (arm26 muscles, default joints).
HumanParams makeSubjectFromAnthropometry(Sex sex, double bodyMass, double height,
                                         double strengthFactor = 1.0);
/// Presets: male50, female50, female05, male95 (values in human_model/README.md) and the
/// impaired male50s stroke_mild, stroke_moderate, weak_shoulder, elbow_contracture,
/// spastic_elbow (below).
HumanParams makeSubject(const std::string& preset);
/// The healthy presets (evaluations use these four).
std::array<const char*, 4> subjectPresetNames();
/// The impaired presets.
std::array<const char*, 5> impairedPresetNames();

/// Muscle groups of an impairment: the actuators of each DOF and direction-free.
enum class MuscleGroup {
  kShoulderFlexion,   ///< shoulder flexion torque actuator
  kShoulderAbduction, ///< abduction torque actuator
  kShoulderRotation,  ///< rotation torque actuator
  kElbowFlexors,      ///< BIClong, BICshort, BRA
  kElbowExtensors,    ///< TRIlong, TRIlat, TRImed
  kPronation,         ///< pronation/supination torque actuator
};
inline constexpr int kNumMuscleGroups = 6;
inline constexpr std::array<const char*, kNumMuscleGroups> kMuscleGroupNames = {
    "shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexors",
    "elbow_extensors", "pronation"};

/// An impairment of the upper limb as after a stroke (human_model/README.md, "Impaired
/// subjects"): weakness per muscle group, a reduced range of motion, spastic muscles.
struct Impairment {
  std::array<double, kNumMuscleGroups> strength{1, 1, 1, 1, 1, 1};  ///< fraction of healthy [-]
  /// Range of motion that remains, per joint [rad]: the joint range is intersected with it.
  std::array<std::array<double, 2>, kNumJoints> range{{{-10, 10}, {-10, 10}, {-10, 10}, {-10, 10}, {-10, 10}}};
  /// Muscles given the velocity-dependent stretch reflex (none: no spasticity), and the
  /// reflex's gain [excitation per l0/s] and threshold [l0/s].
  std::array<bool, kNumMuscles> spastic{};
  double reflex_gain{0.5}, reflex_threshold{0.2};
};
/// Applies an impairment to a subject (scales F0 and torque limits, narrows joint ranges,
/// enables the reflex on the spastic muscles); throws if a range would become empty.
void applyImpairment(HumanParams& p, const Impairment& impairment);

/// Default joint ranges and passive properties, convention order.
std::array<JointParams, kNumJoints> defaultJoints();
/// arm26 muscle parameters (Thelen2003Muscle entries of OpenSim's arm26.osim, CC BY 3.0).
std::array<MuscleParams, kNumMuscles> arm26Muscles();

}  // namespace exo::human
