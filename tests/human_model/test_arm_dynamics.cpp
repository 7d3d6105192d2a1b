// The recursive Eigen arm (human_model/arm_dynamics.h) against the Simbody arm (HumanHandles on
// a HumanOnlySystem) at random states over the joint ranges, for presets, an impaired preset and
// sampled subjects: body poses and velocities, musculotendon lengths and lengthening speeds,
// moment arms, fibre kinematics, passive joint torques and the inverse dynamics, each to 1e-12
// relative to max(1, |Simbody's value|). The two share the force laws (arm_forces.h) but
// compute every kinematic quantity independently (Simbody's mobilizers vs the Eigen chain).
#include <gtest/gtest.h>

#include "core/rng.h"
#include "human_model/arm_dynamics.h"
#include "human_model/human_builder.h"
#include "human_model/population.h"

namespace exo::human {
namespace {

template <class A, class B>
double relError(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

Eigen::Matrix<double, 6, 1> toEigen(const SimTK::SpatialVec& v) {
  return (Eigen::Matrix<double, 6, 1>() << v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2]).finished();
}

Eigen::Matrix<double, 12, 1> toEigen(const SimTK::Transform& X) {
  Eigen::Matrix<double, 12, 1> v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v[3 * r + c] = X.R().asMat33()(r, c);
  for (int i = 0; i < 3; ++i) v[9 + i] = X.p()[i];
  return v;
}

double checkSubject(const HumanParams& p, std::uint64_t seed) {
  ArmDynamics arm(p);
  HumanOnlySystem sys(p);
  SimTK::State s = sys.makeState();
  const HumanHandles& h = sys.handles();
  Rng rng = makeRng(seed);
  double worst = 0;
  auto check = [&](double e, const char* what) {
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-12) << p.name << ": " << what;
  };
  for (int n = 0; n < 40; ++n) {
    Vector5 q, qd, qdd;
    for (int i = 0; i < kNumJoints; ++i) {
      const JointParams& j = p.joints[static_cast<std::size_t>(i)];
      q[i] = sampleUniform(rng, std::max(j.lower, -1.4), std::min(j.upper, 1.4));  // off the gimbal lock
      qd[i] = sampleUniform(rng, -4, 4);
      qdd[i] = sampleUniform(rng, -30, 30);
    }
    arm.setConfiguration(q, qd);
    h.setJointAngles(s, q);
    h.setJointSpeeds(s, qd);
    sys.system().realize(s, SimTK::Stage::Velocity);
    const ArmKinematics ks = h.getArmKinematics(s);
    for (int b = 1; b < kNumPathBodies; ++b) {
      check(relError(toEigen(arm.kinematics().X[static_cast<std::size_t>(b)]), toEigen(ks.X[static_cast<std::size_t>(b)])), "pose");
      check(relError(toEigen(arm.kinematics().V[static_cast<std::size_t>(b)]), toEigen(ks.V[static_cast<std::size_t>(b)])), "velocity");
    }
    const SimTK::SpatialVec vHand = sys.matter().getMobilizedBody(h.hand).getBodyVelocity(s);
    check(relError(arm.bodyVelocity(ArmDynamics::kHandBody), toEigen(vHand)), "hand velocity");
    check(relError(arm.calcMuscleLengths(), h.calcMuscleLengths(s)), "lengths");
    check(relError(arm.calcMuscleLengtheningSpeeds(), h.calcMuscleLengtheningSpeeds(s)), "speeds");
    MomentArmMatrix r, rs;
    std::array<MuscleKinematics, kNumMuscles> k, kk;
    arm.calcMomentArmsAndKinematics(r, k);
    h.calcMomentArmsAndKinematics(s, rs, kk);
    check(relError(r, rs), "moment arms");
    for (int i = 0; i < kNumMuscles; ++i) {
      const auto& a = k[static_cast<std::size_t>(i)];
      const auto& b = kk[static_cast<std::size_t>(i)];
      const Eigen::Vector4d ea(a.fiber_length, a.norm_fiber_velocity, a.active_factor, a.passive_force);
      const Eigen::Vector4d eb(b.fiber_length, b.norm_fiber_velocity, b.active_factor, b.passive_force);
      check(relError(ea, eb), "fibre kinematics");
    }
    check(relError(arm.calcPassiveJointTorques(), h.calcPassiveJointTorques(s)), "passive torques");
    check(relError(arm.calcInverseDynamics(qdd), h.calcInverseDynamics(s, qdd)), "inverse dynamics");
  }
  return worst;
}

TEST(ArmDynamics, AgreesWithTheSimbodyArmForPresets) {
  for (const char* name : {"male50", "female05", "male95", "stroke_moderate"})
    std::printf("%s: largest relative difference %.2e\n", name, checkSubject(makeSubject(name), 3));
}

TEST(ArmDynamics, AgreesWithTheSimbodyArmForSampledSubjects) {
  const PopulationSampler sampler(11);
  for (std::uint64_t i = 0; i < 4; ++i) checkSubject(sampler.sample(i), 20 + i);
}

}  // namespace
}  // namespace exo::human
