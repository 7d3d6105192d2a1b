#include "human_model/human_params.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "human_model/muscle_geometry.h"

namespace exo::human {

const char* toString(Sex s) { return s == Sex::kMale ? "male" : "female"; }
const char* toString(TendonModel t) { return t == TendonModel::kRigid ? "rigid" : "compliant"; }

const DeLevaTable& deLevaTable(Sex sex) {
  // de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
  // J Biomech 29(9):1223-1230, Table 4. Upper arm: shoulder JC -> elbow JC; forearm: elbow JC
  // -> wrist JC; hand: wrist JC -> third metacarpale (MET3). Percent values / 100; mean lengths
  // and the sample's mean stature and mass.
  static const DeLevaTable kMale{{0.0271, 0.5772, 0.285, 0.269, 0.158, 0.2817},
                                 {0.0162, 0.4574, 0.276, 0.265, 0.121, 0.2689},
                                 {0.0061, 0.7900, 0.628, 0.513, 0.401, 0.0862},
                                 1.741, 73.0};
  static const DeLevaTable kFemale{{0.0255, 0.5754, 0.278, 0.260, 0.148, 0.2751},
                                   {0.0138, 0.4559, 0.261, 0.257, 0.094, 0.2643},
                                   {0.0056, 0.7474, 0.531, 0.454, 0.335, 0.0780},
                                   1.735, 61.99};
  return sex == Sex::kMale ? kMale : kFemale;
}

SegmentParams deLevaSegment(const DeLevaSegment& s, double bodyMass, double lengthScale) {
  SegmentParams out;
  out.mass = s.mass_fraction * bodyMass;
  out.length = s.length * lengthScale;
  out.com = Vector3(0, -s.com_fraction * out.length, 0);
  const double L = out.length;
  out.inertia = Vector3(out.mass * std::pow(s.r_sagittal * L, 2),
                        out.mass * std::pow(s.r_longitudinal * L, 2),
                        out.mass * std::pow(s.r_transverse * L, 2));
  return out;
}

std::array<JointParams, kNumJoints> defaultJoints() {
  std::array<JointParams, kNumJoints> j;
  // Ranges inside typical active ranges of motion; abduction's upper limit 1.40 rad keeps the
  // shoulder Euler sequence away from its singularity at 90 deg (docs/conventions.md).
  j[0] = {-0.87, 2.97, 1.0, 0.0, 0.5, 100.0, 2.0};   // shoulder flexion -50..170 deg
  j[1] = {-0.35, 1.40, 1.0, 0.0, 0.5, 100.0, 2.0};   // abduction -20..80 deg
  j[2] = {-1.20, 1.40, 0.5, 0.0, 0.3, 100.0, 2.0};   // internal rotation -69..80 deg
  j[3] = {0.0, 2.2689280300000001, 0.5, 0.0, 0.3, 100.0, 2.0};  // elbow 0..130 deg (arm26)
  j[4] = {-1.40, 1.40, 0.2, 0.0, 0.05, 20.0, 0.5};   // pronation -80..80 deg
  return j;
}

std::array<MuscleParams, kNumMuscles> arm26Muscles() {
  // OpenSim arm26.osim (The OpenSim Development Team, adapted from Holzbaur et al. 2005),
  // CC BY 3.0: max_isometric_force, optimal_fiber_length, tendon_slack_length,
  // pennation_angle_at_optimal, max_contraction_velocity, activation/deactivation time
  // constants of the six Thelen2003Muscle entries.
  //
  // Two tendon slack lengths are recalibrated. Our shoulder paths are arm26's via points without
  // its humeral-head and glenoid wrap surfaces, in 3D (arm26 is planar): with arm26's slack
  // lengths the two shoulder-crossing heads BICshort and TRIlong reached 1.69 and 1.78 l0 inside
  // the joint ranges, and TRIlong carried 0.4 F0 of passive force (6 N m at the elbow, 10 N m at
  // the shoulder) in the neutral working posture, where a relaxed arm has almost none. Their
  // slack lengths are set so that the longest normalised fibre length over the joint ranges is
  // 1.4 l0 (passive force 0.25 F0 there, a few N m at the elbow, as at the end of a real
  // joint's range), computed for male50 and mapped back to arm26's scale
  // (tests/human_model/test_muscles.cpp checks the operating ranges).
  std::array<MuscleParams, kNumMuscles> m;
  m[0] = {624.3, 0.1157, 0.2723, 0.0, 10, 0.01, 0.04};          // BIClong
  // BICshort and TRIlong: arm26's tendon slack lengths 0.1923 and 0.143 m raised to 0.2302 and
  // 0.1946 m (see below).
  m[1] = {435.56, 0.1321, 0.2302, 0.0, 10, 0.01, 0.04};         // BICshort
  m[2] = {987.26, 0.0858, 0.0535, 0.0, 10, 0.01, 0.04};         // BRA
  m[3] = {798.52, 0.134, 0.1946, 0.20943951, 10, 0.01, 0.04};   // TRIlong
  m[4] = {624.3, 0.1138, 0.098, 0.15707963, 10, 0.01, 0.04};    // TRIlat
  m[5] = {624.3, 0.1138, 0.0908, 0.15707963, 10, 0.01, 0.04};   // TRImed
  return m;
}

HumanParams makeSubjectFromAnthropometry(Sex sex, double bodyMass, double height,
                                         double strengthFactor) {
  EXO_THROW_UNLESS(bodyMass > 0 && std::isfinite(bodyMass),
                   "subject body_mass must be > 0 kg, got {}", bodyMass);
  EXO_THROW_UNLESS(height > 0 && std::isfinite(height), "subject height must be > 0 m, got {}",
                   height);
  const DeLevaTable& t = deLevaTable(sex);
  HumanParams p;
  p.name = "custom";
  p.sex = sex;
  p.body_mass = bodyMass;
  p.height = height;
  p.strength_factor = strengthFactor;
  const double s = height / t.stature;
  p.upper_arm = deLevaSegment(t.upper_arm, bodyMass, s);
  p.forearm = deLevaSegment(t.forearm, bodyMass, s);
  p.hand = deLevaSegment(t.hand, bodyMass, s);
  p.joints = defaultJoints();
  p.muscles = arm26Muscles();
  // Scale optimal fibre and tendon slack lengths by the ratio of musculotendon lengths (subject
  // geometry / arm26 geometry) at the zero posture, as OpenSim's scale tool does.
  const MuscleGeometry ref = MuscleGeometry::arm26Reference();
  const MuscleGeometry sub = MuscleGeometry::scaled(p.upper_arm.length, p.forearm.length);
  for (int i = 0; i < kNumMuscles; ++i) {
    const double k = sub.lengthAtZeroPosture(i) / ref.lengthAtZeroPosture(i);
    p.muscles[static_cast<std::size_t>(i)].optimal_fiber_length *= k;
    p.muscles[static_cast<std::size_t>(i)].tendon_slack_length *= k;
  }
  p.torque_actuators[0] = {60.0, 0.03};  // shoulder flexion (deltoid/pectoralis lumped)
  p.torque_actuators[1] = {50.0, 0.03};  // abduction
  p.torque_actuators[2] = {35.0, 0.03};  // rotation
  p.torque_actuators[3] = {8.0, 0.03};   // pronation
  return p;
}

std::array<const char*, 4> subjectPresetNames() {
  return {"male50", "female50", "female05", "male95"};
}

std::array<const char*, 5> impairedPresetNames() {
  return {"stroke_mild", "stroke_moderate", "weak_shoulder", "elbow_contracture", "spastic_elbow"};
}

void applyImpairment(HumanParams& p, const Impairment& im) {
  for (int g = 0; g < kNumMuscleGroups; ++g)
    EXO_THROW_UNLESS(im.strength[static_cast<std::size_t>(g)] > 0 && im.strength[static_cast<std::size_t>(g)] <= 1,
                     "impairment strength of {} must be in (0, 1], got {}",
                     kMuscleGroupNames[static_cast<std::size_t>(g)], im.strength[static_cast<std::size_t>(g)]);
  auto group = [&](MuscleGroup g) { return im.strength[static_cast<std::size_t>(g)]; };
  p.torque_actuators[0].max_torque *= group(MuscleGroup::kShoulderFlexion);
  p.torque_actuators[1].max_torque *= group(MuscleGroup::kShoulderAbduction);
  p.torque_actuators[2].max_torque *= group(MuscleGroup::kShoulderRotation);
  p.torque_actuators[3].max_torque *= group(MuscleGroup::kPronation);
  for (int i = 0; i < kNumMuscles; ++i)
    p.muscles[static_cast<std::size_t>(i)].max_isometric_force *=
        group(i < 3 ? MuscleGroup::kElbowFlexors : MuscleGroup::kElbowExtensors);
  for (int j = 0; j < kNumJoints; ++j) {
    JointParams& jp = p.joints[static_cast<std::size_t>(j)];
    const auto& r = im.range[static_cast<std::size_t>(j)];
    jp.lower = std::max(jp.lower, r[0]);
    jp.upper = std::min(jp.upper, r[1]);
    EXO_THROW_UNLESS(jp.lower < jp.upper, "impairment range of {} leaves no motion ([{}, {}] rad)",
                     kJointNames[static_cast<std::size_t>(j)], jp.lower, jp.upper);
  }
  if (std::any_of(im.spastic.begin(), im.spastic.end(), [](bool b) { return b; })) {
    p.reflex.enabled = true;
    p.reflex.muscles = im.spastic;
    p.reflex.gain = im.reflex_gain;
    p.reflex.velocity_threshold = im.reflex_threshold;
  }
}

namespace {

// Impaired presets: male50 after a stroke (human_model/README.md, "Impaired subjects", has the
// sources). Weakness: paretic/non-paretic strength ratios of 0.5-0.8 (Mercier & Bourbonnais 2004:
// elbow extension 0.73, grip 0.52; Bohannon & Smith 1987: shoulder abductors and internal
// rotators least affected); reduced range: lateral (external) rotation and elbow extension first
// (Andrews & Bohannon 1989; Kwah et al. 2012); spasticity in the elbow flexors.
Impairment strokeImpairment(double severity) {
  Impairment im;
  const double s = severity;  // 0.5 mild, 1 moderate
  im.strength = {1 - 0.5 * s, 1 - 0.4 * s, 1 - 0.4 * s, 1 - 0.45 * s, 1 - 0.55 * s, 1 - 0.6 * s};
  im.range[0] = {-10, 2.97 - 0.9 * s};  // flexion above ~120 deg lost (moderate)
  im.range[1] = {-10, 1.40 - 0.4 * s};  // abduction
  im.range[2] = {-1.20 + 0.7 * s, 10};  // external rotation
  im.range[3] = {0.26 * s, 10};         // elbow flexion contracture (15 deg, moderate)
  im.range[4] = {-1.40 + 0.6 * s, 10};  // supination
  if (s >= 1) im.spastic = {true, true, true, false, false, false};
  return im;
}

}  // namespace

HumanParams makeSubject(const std::string& preset) {
  const auto impaired = impairedPresetNames();
  if (std::find(impaired.begin(), impaired.end(), preset) != impaired.end()) {
    HumanParams p = makeSubject("male50");
    Impairment im;
    if (preset == "stroke_mild") im = strokeImpairment(0.5);
    else if (preset == "stroke_moderate") im = strokeImpairment(1.0);
    else if (preset == "weak_shoulder") im.strength = {0.5, 0.5, 0.6, 1, 1, 1};
    else if (preset == "elbow_contracture") im.range[3] = {0.35, 2.0};  // 20 deg flexion contracture
    else im.spastic = {true, true, true, false, false, false};          // spastic_elbow
    applyImpairment(p, im);
    p.name = preset;
    return p;
  }
  HumanParams p;
  // Strength factors are assumptions (arm26's forces are for an adult male), not fitted.
  if (preset == "male50") {
    p = makeSubjectFromAnthropometry(Sex::kMale, 73.0, 1.741, 1.0);  // de Leva's male sample
  } else if (preset == "female50") {
    p = makeSubjectFromAnthropometry(Sex::kFemale, 61.99, 1.735, 0.65);  // de Leva's female sample
  } else if (preset == "female05") {
    p = makeSubjectFromAnthropometry(Sex::kFemale, 49.6, 1.528, 0.55);  // ~5th pct US female
  } else if (preset == "male95") {
    p = makeSubjectFromAnthropometry(Sex::kMale, 97.9, 1.866, 1.15);  // ~95th pct US male
  } else if (preset == "ideal") {
    // male50 with neither co-contraction nor motor noise, whatever the defaults become: the
    // idealised person of studies that need one.
    p = makeSubjectFromAnthropometry(Sex::kMale, 73.0, 1.741, 1.0);
    p.cocontraction = 0.0;
    p.motor_noise = 0.0;
  } else {
    EXO_THROW("unknown subject preset '{}'; expected one of: male50, female50, female05, male95, ideal, "
              "stroke_mild, stroke_moderate, weak_shoulder, elbow_contracture, spastic_elbow, "
              "sample:SEED:INDEX or a .yaml file",
              preset);
  }
  p.name = preset;
  return p;
}

namespace {

void validateSegment(const SegmentParams& s, const char* name) {
  EXO_THROW_UNLESS(s.mass > 0 && s.mass < 50, "{}.mass must be in (0, 50) kg, got {}", name,
                   s.mass);
  EXO_THROW_UNLESS(s.length > 0.02 && s.length < 1.0, "{}.length must be in (0.02, 1) m, got {}",
                   name, s.length);
  for (int k = 0; k < 3; ++k) {
    EXO_THROW_UNLESS(std::isfinite(s.com[k]) && std::abs(s.com[k]) < 1.0,
                     "{}.com must be finite and within 1 m of the joint, got [{}, {}, {}]", name,
                     s.com[0], s.com[1], s.com[2]);
    EXO_THROW_UNLESS(s.inertia[k] > 0 && s.inertia[k] < 10,
                     "{}.inertia must be in (0, 10) kg m^2, got [{}, {}, {}]", name,
                     s.inertia[0], s.inertia[1], s.inertia[2]);
  }
  const Vector3& I = s.inertia;
  EXO_THROW_UNLESS(I[0] + I[1] >= I[2] && I[1] + I[2] >= I[0] && I[0] + I[2] >= I[1],
                   "{}.inertia [{}, {}, {}] violates the triangle inequality", name, I[0], I[1],
                   I[2]);
}

}  // namespace

void validate(const HumanParams& p) {
  EXO_THROW_UNLESS(p.body_mass >= 20 && p.body_mass <= 250,
                   "subject body_mass must be in [20, 250] kg, got {}", p.body_mass);
  EXO_THROW_UNLESS(p.height >= 1.0 && p.height <= 2.5,
                   "subject height must be in [1.0, 2.5] m, got {}", p.height);
  EXO_THROW_UNLESS(p.strength_factor > 0.05 && p.strength_factor <= 3.0,
                   "subject strength_factor must be in (0.05, 3], got {}", p.strength_factor);
  validateSegment(p.upper_arm, "upper_arm");
  validateSegment(p.forearm, "forearm");
  validateSegment(p.hand, "hand");
  for (int j = 0; j < kNumJoints; ++j) {
    const JointParams& jp = p.joints[static_cast<std::size_t>(j)];
    const char* n = kJointNames[static_cast<std::size_t>(j)];
    EXO_THROW_UNLESS(jp.lower < jp.upper, "joints.{}: lower ({}) must be < upper ({}) rad", n,
                     jp.lower, jp.upper);
    EXO_THROW_UNLESS(jp.stiffness >= 0 && jp.damping >= 0 && jp.limit_stiffness >= 0 &&
                         jp.limit_damping >= 0,
                     "joints.{}: stiffness, damping and limit terms must be >= 0", n);
  }
  EXO_THROW_UNLESS(p.joints[1].upper <= 1.45 && p.joints[1].lower >= -1.45,
                   "joints.shoulder_abduction range must stay within +-1.45 rad (the shoulder "
                   "Euler singularity is at +-pi/2), got [{}, {}]",
                   p.joints[1].lower, p.joints[1].upper);
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
    const char* n = kMuscleNames[static_cast<std::size_t>(i)];
    EXO_THROW_UNLESS(m.max_isometric_force > 0 && m.max_isometric_force < 1e4,
                     "muscles.{}.max_isometric_force must be in (0, 1e4) N, got {}", n,
                     m.max_isometric_force);
    EXO_THROW_UNLESS(m.optimal_fiber_length > 0.01 && m.optimal_fiber_length < 0.5,
                     "muscles.{}.optimal_fiber_length must be in (0.01, 0.5) m, got {}", n,
                     m.optimal_fiber_length);
    EXO_THROW_UNLESS(m.tendon_slack_length >= 0 && m.tendon_slack_length < 0.6,
                     "muscles.{}.tendon_slack_length must be in [0, 0.6) m, got {}", n,
                     m.tendon_slack_length);
    EXO_THROW_UNLESS(m.pennation_at_optimal >= 0 && m.pennation_at_optimal < 1.0,
                     "muscles.{}.pennation_at_optimal must be in [0, 1) rad, got {}", n,
                     m.pennation_at_optimal);
    EXO_THROW_UNLESS(m.max_contraction_velocity > 0,
                     "muscles.{}.max_contraction_velocity must be > 0 l0/s, got {}", n,
                     m.max_contraction_velocity);
    EXO_THROW_UNLESS(m.activation_time_constant > 0 && m.deactivation_time_constant > 0,
                     "muscles.{}: activation and deactivation time constants must be > 0 s", n);
  }
  const MuscleCurveParams& c = p.curves;
  EXO_THROW_UNLESS(c.kshape_active > 0 && c.kshape_passive > 0 && c.fmax_muscle_strain > 0 &&
                       c.af > 0 && c.flen > 1 && c.fmax_tendon_strain > 0,
                   "muscle curves: kshape_active, kshape_passive, fmax_muscle_strain, af must be "
                   "> 0, flen > 1 and fmax_tendon_strain > 0");
  for (int k = 0; k < kNumTorqueActuators; ++k) {
    const auto& t = p.torque_actuators[static_cast<std::size_t>(k)];
    EXO_THROW_UNLESS(t.max_torque > 0 && t.time_constant > 0,
                     "torque_actuators.{}: max_torque and time_constant must be > 0",
                     kJointNames[static_cast<std::size_t>(kTorqueActuatorDofs[static_cast<std::size_t>(k)])]);
  }
  EXO_THROW_UNLESS(p.reserve_max_torque > 0, "reserve_max_torque must be > 0 N m, got {}",
                   p.reserve_max_torque);
  EXO_THROW_UNLESS(p.sensory_delay >= 0 && p.sensory_delay <= 0.5,
                   "sensory_delay must be in [0, 0.5] s, got {}", p.sensory_delay);
  EXO_THROW_UNLESS((p.feedback.natural_frequency.array() >= 0).all() &&
                       (p.feedback.natural_frequency.array() <= 20).all() &&
                       p.feedback.damping_ratio >= 0 && p.feedback.damping_ratio <= 10,
                   "feedback: natural_frequency must be in [0, 20] Hz and damping_ratio in [0, 10]");
  EXO_THROW_UNLESS(p.short_range_stiffness.gamma >= 0 && p.short_range_stiffness.gamma <= 100 &&
                       p.short_range_stiffness.elastic_range > 0 &&
                       p.short_range_stiffness.elastic_range <= 0.2 &&
                       std::all_of(p.short_range_stiffness.lumped_moment_arm_ratio.begin(),
                                   p.short_range_stiffness.lumped_moment_arm_ratio.end(),
                                   [](double r) { return r >= 0 && r <= 2; }),
                   "short_range_stiffness: gamma must be in [0, 100], elastic_range in (0, 0.2] l0 "
                   "and lumped_moment_arm_ratio in [0, 2]");
  EXO_THROW_UNLESS(p.reflex.delay >= 0 && p.reflex.delay <= 0.5 && p.reflex.gain >= 0 &&
                       p.reflex.velocity_threshold >= 0,
                   "reflex: delay must be in [0, 0.5] s, gain and velocity_threshold >= 0");
  EXO_THROW_UNLESS(p.tremor.frequency > 0 && p.tremor.bandwidth > 0 &&
                       (p.tremor.amplitude.array() >= 0).all(),
                   "tremor: frequency and bandwidth must be > 0 Hz, amplitudes >= 0 N m");
  EXO_THROW_UNLESS(p.cocontraction >= 0 && p.cocontraction <= 1,
                   "cocontraction must be in [0, 1], got {}", p.cocontraction);
  EXO_THROW_UNLESS(p.motor_noise >= 0 && p.motor_noise <= 1,
                   "motor_noise must be in [0, 1] (SD per unit mean excitation), got {}", p.motor_noise);
}

}  // namespace exo::human
