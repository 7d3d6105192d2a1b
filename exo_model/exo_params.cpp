#include "exo_model/exo_params.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

#include "core/error.h"

namespace exo {

KinematicPreset parseKinematicPreset(const std::string& name) {
  if (name == "seed-dh") return KinematicPreset::kSeedDh;
  if (name == "anatomical") return KinematicPreset::kAnatomical;
  EXO_THROW("unknown exo preset '{}': expected seed-dh or anatomical", name);
}

const char* toString(KinematicPreset preset) {
  switch (preset) {
    case KinematicPreset::kSeedDh: return "seed-dh";
    case KinematicPreset::kUrdf: return "urdf";
    default: return "anatomical";
  }
}

int ExoParams::findFrame(const std::string& name) const {
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == name) return static_cast<int>(i);
  return -1;
}

int ExoParams::findJoint(const std::string& name) const {
  for (std::size_t i = 0; i < jointNames.size(); ++i)
    if (jointNames[i] == name) return static_cast<int>(i);
  return -1;
}

Matrix3 rotationFromRpy(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vector3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vector3::UnitX()))
      .toRotationMatrix();
}

Matrix3 solidCylinderInertia(double mass, double length, double radius, int axis) {
  const double axial = 0.5 * mass * radius * radius;
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  Matrix3 I = Matrix3::Identity() * transverse;
  I(axis, axis) = axial;
  return I;
}

namespace {

LinkInertia cylinderLink(double mass, const Vector3& com, double length, double radius, int axis) {
  return LinkInertia{mass, com, solidCylinderInertia(mass, length, radius, axis)};
}

// Inertial parameters. No single device publishes all of them; these are plausible values for a
// powered 5-DOF upper-limb exoskeleton of the ArmeoPower / Harmony / ANYexo class, whose arm
// modules weigh about 5-9 kg: a motor + harmonic-drive housing at each shoulder joint, tube links
// along the upper arm and forearm, a ring bearing for pronation. Each link is a solid cylinder of
// the stated mass and size (solidCylinderInertia), placed beside the human segment as the
// structure of a real exo is (lateral, +z). Total 6.2 kg.
void setAnatomicalGeometry(ExoParams& p) {
  const double Lu = p.upperArmLength, Lf = p.forearmLength;
  p.links[0] = cylinderLink(1.5, Vector3(0.0, 0.04, 0.10), 0.10, 0.045, 2);   // flexion housing
  p.links[1] = cylinderLink(1.2, Vector3(-0.08, 0.04, 0.06), 0.08, 0.040, 0);  // abduction housing
  p.links[2] = cylinderLink(2.0, Vector3(0.0, -0.54 * Lu, 0.06), Lu, 0.030, 1);  // upper-arm tube
  p.links[3] = cylinderLink(1.0, Vector3(0.0, -0.45 * Lf, 0.05), 0.8 * Lf, 0.025, 1);  // forearm
  p.links[4] = cylinderLink(0.5, Vector3(0.0, -0.80 * Lf, 0.0), 0.08, 0.050, 1);  // ring + handle
  p.frames = {
      {"upper_arm", 2, Vector3(0.0, -p.upperArmCuffDistance, 0.0)},
      {"forearm", 3, Vector3(0.0, -p.forearmCuffDistance, 0.0)},
      {"handle", 4, Vector3(0.0, -(Lf + p.handleOffset), 0.0)},
      {"end_effector", 4, Vector3(0.0, -(Lf + p.handleOffset), 0.0)},
  };
}

// Seed-dh: each link is a cylinder along its DH translation, COM at the middle of it (in the
// link's own frame, i.e. DH frame k+1, the previous origin sits at -R(0)^T p(0)).
void setSeedDhGeometry(ExoParams& p) {
  const SeedDhLengths& d = p.seedDh;
  p.links[0] = cylinderLink(1.5, Vector3(0.0, 0.0, -0.5 * d.r), d.r, 0.04, 2);
  p.links[1] = cylinderLink(1.2, Vector3(-0.5 * d.scap, 0.0, 0.0), d.scap, 0.04, 0);
  p.links[2] = cylinderLink(2.0, Vector3(0.0, 0.0, 0.5 * d.link), d.link, 0.03, 2);
  p.links[3] = cylinderLink(0.3, Vector3(0.0, 0.0, 0.0), 0.05, 0.03, 2);
  p.links[4] = cylinderLink(1.0, Vector3(0.0, 0.0, 0.5 * d.fullarm), d.fullarm, 0.025, 2);
  p.frames = {{"end_effector", 4, Vector3::Zero()}};
}

}  // namespace

void applyDefaultGeometry(ExoParams& p) {
  EXO_DEMAND(p.preset != KinematicPreset::kUrdf, "a URDF exo's geometry is its file's");
  if (p.preset == KinematicPreset::kAnatomical)
    setAnatomicalGeometry(p);
  else
    setSeedDhGeometry(p);
}

ExoParams makeExoParams(KinematicPreset preset, double upperArmLength, double forearmLength) {
  ExoParams p;
  p.preset = preset;
  p.upperArmLength = upperArmLength;
  p.forearmLength = forearmLength;
  applyDefaultGeometry(p);

  // Shoulder: a 40 mm brushless motor (rotor 3.3e-6 kg m^2) with an 80:1 harmonic drive gives a
  // reflected inertia of 0.021 kg m^2, comparable to the arm's own inertia: the reason
  // transparency is hard. Output-side friction of a harmonic drive is of the order of its
  // backdriving torque (1.5-4 N m at 100:1 for compact sizes); smaller gears at the elbow and
  // pronation. Sources and what is assumed: docs/sensors_actuators_cuffs.md.
  ActuatorParams shoulder;  // defaults above
  ActuatorParams elbow;
  elbow.rotorInertia = 2.0e-6;
  elbow.viscous = 0.1;
  elbow.coulomb = 0.6;
  elbow.torqueLimit = 25.0;
  ActuatorParams pronation;
  pronation.gearRatio = 50.0;
  pronation.rotorInertia = 1.0e-6;
  pronation.viscous = 0.03;
  pronation.coulomb = 0.25;
  pronation.torqueLimit = 6.0;
  p.actuators = {shoulder, shoulder, shoulder, elbow, pronation};

  if (preset == KinematicPreset::kAnatomical) {
    // Ranges of motion inside the human's (abduction stays below the z,-x,y gimbal lock at 90 deg).
    p.limits = {JointRange{-0.70, 2.60}, JointRange{-0.35, 1.40}, JointRange{-1.20, 1.20},
                JointRange{0.00, 2.50}, JointRange{-1.40, 1.40}};
  } else {
    // The paper gives no ranges; wide enough for its scenarios.
    for (auto& r : p.limits) r = JointRange{-2.8, 2.8};
  }
  return p;
}

void validate(const LinkInertia& L, const std::string& key) {
  EXO_THROW_UNLESS(std::isfinite(L.mass) && L.mass > 0, "{}.mass must be > 0 kg, got {}", key,
                   L.mass);
  EXO_THROW_UNLESS(L.com.allFinite(), "{}.com must be finite", key);
  const Matrix3& I = L.inertiaCom;
  EXO_THROW_UNLESS(I.allFinite() && (I - I.transpose()).cwiseAbs().maxCoeff() <= 1e-12,
                   "{}.inertia must be a finite symmetric matrix", key);
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Matrix3>(I).eigenvalues();
  EXO_THROW_UNLESS(ev.minCoeff() > 0,
                   "{}.inertia must be positive definite, smallest principal moment {} kg m^2", key,
                   ev.minCoeff());
  const double tol = 1e-12 * ev.maxCoeff();
  EXO_THROW_UNLESS(ev[0] + ev[1] + tol >= ev[2],  // ascending: the largest is the binding one
                   "{}.inertia violates the triangle inequality (principal moments {}, {}, {} "
                   "kg m^2)",
                   key, ev[0], ev[1], ev[2]);
}

void validate(const ExoParams& p) {
  auto positive = [](double v, const std::string& key, const char* unit) {
    EXO_THROW_UNLESS(std::isfinite(v) && v > 0, "exo.{} must be > 0 {}, got {}", key, unit, v);
  };
  auto nonNegative = [](double v, const std::string& key, const char* unit) {
    EXO_THROW_UNLESS(std::isfinite(v) && v >= 0, "exo.{} must be >= 0 {}, got {}", key, unit, v);
  };
  positive(p.upperArmLength, "upper_arm_length", "m");
  positive(p.forearmLength, "forearm_length", "m");
  EXO_THROW_UNLESS(p.upperArmLength < 0.6 && p.forearmLength < 0.6,
                   "exo link lengths must be < 0.6 m, got upper_arm_length {} forearm_length {}",
                   p.upperArmLength, p.forearmLength);
  positive(p.seedDh.r, "seed_dh.r", "m");
  positive(p.seedDh.scap, "seed_dh.scap", "m");
  positive(p.seedDh.link, "seed_dh.link", "m");
  nonNegative(p.seedDh.unit, "seed_dh.unit", "m");
  positive(p.seedDh.fullarm, "seed_dh.fullarm", "m");
  const int n = p.numJoints();
  EXO_THROW_UNLESS(n >= 1 && n <= kMaxExoJoints, "an exo has 1 to {} joints, got {}", kMaxExoJoints, n);
  EXO_THROW_UNLESS(p.links.size() == p.jointNames.size() && p.actuators.size() == p.jointNames.size() &&
                       p.limits.size() == p.jointNames.size() && p.jointOffset.size() == n,
                   "the exo's links, actuators, limits and joint offsets must have one entry per joint ({})", n);
  for (int i = 0; i < n; ++i) {
    const std::string& j = p.jointNames[static_cast<std::size_t>(i)];
    EXO_THROW_UNLESS(!j.empty() && p.findJoint(j) == i, "exo joint names must be unique and not empty, got '{}'", j);
    validate(p.links[static_cast<std::size_t>(i)], "exo.links." + j);
    const ActuatorParams& a = p.actuators[static_cast<std::size_t>(i)];
    positive(a.gearRatio, "actuators." + j + ".gear_ratio", "");
    nonNegative(a.rotorInertia, "actuators." + j + ".rotor_inertia", "kg m^2");
    nonNegative(a.viscous, "actuators." + j + ".viscous", "N m s/rad");
    nonNegative(a.coulomb, "actuators." + j + ".coulomb", "N m");
    positive(a.coulombVelocity, "actuators." + j + ".coulomb_velocity", "rad/s");
    nonNegative(a.bandwidthHz, "actuators." + j + ".bandwidth_hz", "Hz");
    nonNegative(a.delay, "actuators." + j + ".delay", "s");
    positive(a.torqueLimit, "actuators." + j + ".torque_limit", "N m");
    const JointRange& r = p.limits[static_cast<std::size_t>(i)];
    EXO_THROW_UNLESS(std::isfinite(r.lower) && std::isfinite(r.upper) && r.lower < r.upper,
                     "exo.limits.{} must be [lower, upper] with lower < upper, got [{}, {}] rad", j,
                     r.lower, r.upper);
  }
  if (p.preset == KinematicPreset::kUrdf) {
    EXO_THROW_UNLESS(p.geometry.size() == p.jointNames.size(), "a URDF exo needs one joint geometry per joint ({})", n);
    for (std::size_t i = 0; i < p.geometry.size(); ++i) {
      const ExoJointGeometry& g = p.geometry[i];
      EXO_THROW_UNLESS(g.p_PJ.allFinite() && g.R_PJ.allFinite() &&
                           (g.R_PJ * g.R_PJ.transpose() - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
                           std::abs(g.axis.norm() - 1.0) < 1e-9,
                       "exo joint {}: its frame must be a rigid transform and its axis a unit vector", p.jointNames[i]);
    }
  } else {
    EXO_THROW_UNLESS(p.geometry.empty(), "a preset exo takes no joint geometry");
  }
  EXO_THROW_UNLESS(p.passive.empty() || p.passive.size() == p.jointNames.size(),
                   "the exo's passive-joint list must be empty or have one entry per joint ({})", n);
  for (std::size_t i = 0; i < p.passive.size(); ++i) {
    const PassiveJointParams& q = p.passive[i];
    const std::string key = "joints." + p.jointNames[i] + ".passive";
    nonNegative(q.stiffness, key + ".stiffness", "");
    nonNegative(q.damping, key + ".damping", "");
    nonNegative(q.friction, key + ".friction", "");
    EXO_THROW_UNLESS(std::isfinite(q.rest), "exo.{}.rest must be finite", key);
  }
  nonNegative(p.stopStiffness, "joint_stops.stiffness", "N m/rad");
  nonNegative(p.stopDissipation, "joint_stops.dissipation", "s/rad");
  EXO_THROW_UNLESS(p.gravity.allFinite(), "exo.gravity must be finite");
  EXO_THROW_UNLESS(p.jointOffset.allFinite() && p.jointOffset.cwiseAbs().maxCoeff() < 0.2,
                   "exo joint offsets must be finite and below 0.2 rad");
  for (const auto& f : p.frames) {
    EXO_THROW_UNLESS(f.link >= 0 && f.link < n, "exo frame '{}' link must be 0..{}, got {}", f.name, n - 1,
                     f.link);
    EXO_THROW_UNLESS(f.p_L.allFinite() && f.R_LF.allFinite() &&
                         (f.R_LF * f.R_LF.transpose() - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-9,
                     "exo frame '{}' must have a finite position and a rotation", f.name);
  }
  EXO_THROW_UNLESS(p.findFrame("end_effector") >= 0, "exo frames must include 'end_effector'");
}

}  // namespace exo
