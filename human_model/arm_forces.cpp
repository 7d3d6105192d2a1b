#include "human_model/arm_forces.h"

#include <algorithm>
#include <cmath>

namespace exo::human {

using SimTK::SpatialVec;
using SimTK::Vec3;

HumanArmModel::HumanArmModel(const HumanParams& p)
    : params(p), geometry(MuscleGeometry::scaled(p.upper_arm.length, p.forearm.length)) {
  for (int i = 0; i < kNumMuscles; ++i)
    max_force[i] = p.muscles[static_cast<std::size_t>(i)].max_isometric_force * p.strength_factor;
  for (int k = 0; k < kNumTorqueActuators; ++k)
    max_torque[k] = p.torque_actuators[static_cast<std::size_t>(k)].max_torque * p.strength_factor;
}

double calcPassiveJointTorque(const JointParams& j, double q, double qd) {
  double tau = -j.stiffness * (q - j.rest) - j.damping * qd;
  constexpr double kRamp = 0.01;  // [rad] over which the limit damping ramps in
  if (q > j.upper) {
    const double pen = q - j.upper;
    tau -= j.limit_stiffness * pen + j.limit_damping * std::min(1.0, pen / kRamp) * qd;
  } else if (q < j.lower) {
    const double pen = j.lower - q;
    tau += j.limit_stiffness * pen - j.limit_damping * std::min(1.0, pen / kRamp) * qd;
  }
  return tau;
}

void addPathForces(const BodyPoses& X, const PathGeometry& path, double T,
                   std::array<SpatialVec, kNumPathBodies>& F) {
  for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
    const PathNode& a = path.nodes[i];
    const PathNode& b = path.nodes[i + 1];
    if (!a.straightToNext || a.body == b.body) continue;  // cancels within one rigid body
    const Vec3 d = b.p_G - a.p_G;
    const double len = d.norm();
    if (len <= 0) continue;
    const Vec3 f = (T / len) * d;  // pulls a towards b and b towards a
    const auto ia = static_cast<std::size_t>(a.body), ib = static_cast<std::size_t>(b.body);
    // At the body origin, in G (what Simbody's addInStationForce adds).
    if (a.body != kGround) F[ia] += SpatialVec((a.p_G - X[ia].p()) % f, f);
    if (b.body != kGround) F[ib] += SpatialVec((b.p_G - X[ib].p()) % -f, -f);
  }
}

void calcArmForces(const HumanArmModel& m, const ArmKinematics& k, const ActivationVector& act,
                   const HumanControls& c, PathGeometry& path, ArmForces& out) {
  const ShortRangeStiffnessParams& srs = m.params.short_range_stiffness;
  const bool withSrs = srs.enabled && c.has_reference;
  for (SpatialVec& f : out.body) f = SpatialVec(Vec3(0), Vec3(0));
  // Muscles: each path computed once.
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleParams& mp = m.params.muscles[static_cast<std::size_t>(i)];
    m.geometry.calcPath(i, k.X, path);
    const double a = std::clamp(act[i], 0.0, 1.0);
    // With the compliant tendon: the fibre in equilibrium with the tendon at this activation.
    const MuscleKinematics mk = human::calcMuscleKinematics(
        m.params.tendon, mp, m.params.curves, m.max_force[i], path.length,
        calcPathLengtheningSpeed(path, k.X, k.V), a);
    double tension = a * mk.active_factor + mk.passive_force;
    if (withSrs)
      tension += shortRangeForce(srs, a * mk.isometric_factor, mp.optimal_fiber_length,
                                 path.length - c.reference_length[i],
                                 tendonStiffness(mp, m.params.curves, m.max_force[i], tension));
    addPathForces(k.X, path, std::max(tension, 0.0), out.body);  // muscles only pull
  }
  // Joint torques: passive joints, torque actuators, reserves (convention order).
  Vector5& tau = out.joint;
  for (int j = 0; j < kNumJoints; ++j)
    tau[j] = calcPassiveJointTorque(m.params.joints[static_cast<std::size_t>(j)], k.q[j], k.qd[j]);
  for (int a = 0; a < kNumTorqueActuators; ++a) {
    const int j = kTorqueActuatorDofs[static_cast<std::size_t>(a)];
    const double ta = std::clamp(act[kNumMuscles + a], -1.0, 1.0) * m.max_torque[a];
    tau[j] += ta;
    // Both muscles of a co-activated pair resist a stretch: |tau_act| + 2 c max_torque in all.
    if (withSrs)
      tau[j] += shortRangeTorque(srs, a, std::abs(ta) + 2.0 * std::clamp(c.torque_cocontraction[a], 0.0, 1.0) * m.max_torque[a],
                                 k.q[j] - c.reference_angle[j]);
  }
  for (int j = 0; j < kNumJoints; ++j)
    tau[j] += std::clamp(c.reserve[j], -1.0, 1.0) * m.params.reserve_max_torque;
}

ActivationVector calcActivationRates(const HumanParams& p, const HumanControls& c, const ActivationVector& a) {
  ActivationVector da;
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleParams& mp = p.muscles[static_cast<std::size_t>(i)];
    da[i] = activationDerivative(std::clamp(c.muscle_excitation[i], 0.0, 1.0), a[i],
                                 mp.activation_time_constant, mp.deactivation_time_constant);
  }
  for (int k = 0; k < kNumTorqueActuators; ++k) {
    const double tc = p.torque_actuators[static_cast<std::size_t>(k)].time_constant;
    da[kNumMuscles + k] = (std::clamp(c.torque_excitation[k], -1.0, 1.0) - a[kNumMuscles + k]) / tc;
  }
  return da;
}

}  // namespace exo::human
