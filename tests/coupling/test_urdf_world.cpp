// URDF exos in the world (issue 26): the recursive engine against the Simbody system built from
// the same file (state derivatives at random states, trajectories step for step), for the three
// shipped exos including prismatic and passive joints; the solved initial posture against
// geometry (the exported anatomical exo aligned with the human must come back at the human's
// angles with no residual) and against first-order optimality (the 4-DOF exo); passive joints.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "control/registry.h"
#include "core/error.h"
#include "exo_model/urdf_exo.h"
#include "exo_model/urdf_export.h"
#include "human_model/motor_control.h"
#include "world_test_util.h"

namespace exo::coupling {
namespace {

namespace fs = std::filesystem;
using Y = RecursivePlant::Y;

fs::path exoFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "exos" / name; }

/// A cuff mounted on a URDF frame and placed on the human by distance, as the scenario loader
/// does it (scenarios/format/scenario.cpp mountCuffs).
void mountCuff(WorldParams& p, const char* name, const char* frame, const char* segment, double distance) {
  const int f = p.exo.findFrame(frame);
  ASSERT_GE(f, 0) << frame;
  ExoFrameSpec mount = p.exo.frames[static_cast<std::size_t>(f)];
  mount.name = name;
  p.exo.frames.push_back(mount);
  StrapParams s = defaultStraps()[std::string(segment) == "hand" ? 2 : std::string(segment) == "forearm" ? 1 : 0];
  s.name = s.exoFrame = name;
  s.humanSegment = segment;
  s.segmentDistance = distance;
  p.straps.push_back(s);
}

/// The shipped exos with their cuffs: 0 the 4-DOF (offset shoulder axes), 1 the self-aligning
/// (a passive prismatic and a passive revolute joint), 2 the exported anatomical exo.
WorldParams shippedExoWorld(int which, Dynamics dynamics) {
  WorldParams p;
  p.human = human::makeSubject("male50");
  UrdfExoSpec spec;
  spec.file = exoFile(which == 0 ? "shoulder_elbow_4dof.urdf" : which == 1 ? "anatomical_self_aligning.urdf" : "anatomical.urdf");
  if (which == 1) {
    spec.joints["forearm_cuff_slide"].passive = PassiveJointParams{true, 40.0, 5.0, 0.5, 0.0};
    spec.joints["forearm_cuff_roll"].passive = PassiveJointParams{true, 0.1, 0.05, 0.05, 0.0};
  }
  p.exo = makeUrdfExoParams(spec);
  p.straps.clear();
  const bool own = which != 2;
  mountCuff(p, "upper_arm", own ? "upper_arm_cuff" : "upper_arm", "upper_arm", 0.14);
  mountCuff(p, "forearm", own ? "forearm_cuff" : "forearm", "forearm", 0.16);
  p.exoShoulderOffset = Vector3(0.01, 0.005, -0.005);
  p.strapPosture = test::neutralPosture();
  p.integrator = {IntegratorKind::kMidpoint, 1e-3, dynamics};
  test::idealSensors(p);
  return p;
}

TEST(UrdfWorld, DerivativeEqualsSimbodysForEveryShippedExo) {
  // Random states over the ranges (and into the stops), speeds and torques; the passive joints'
  // springs, dampers and friction, the sliders' forces along their axes and the armature only on
  // driven joints are all in both engines.
  for (int which = 0; which < 3; ++which) {
    World w(shippedExoWorld(which, Dynamics::kRecursive));
    ASSERT_EQ(w.dynamics(), Dynamics::kRecursive);
    Rng rng = makeRng(70 + static_cast<std::uint64_t>(which));
    const int n = w.numExoJoints();
    double worst = 0;
    for (int sample = 0; sample < 30; ++sample) {
      ExoVector qe(n), ue(n), u(n);
      for (int i = 0; i < n; ++i) {
        const JointRange& r = w.params().exo.limits[static_cast<std::size_t>(i)];
        qe[i] = sampleUniform(rng, r.lower, r.upper) + (sample % 5 == 4 && i == sample % n ? 0.02 : 0.0);
        ue[i] = sampleUniform(rng, -1.5, 1.5) * (w.params().exo.isPrismatic(i) ? 0.05 : 1.0);
        u[i] = sampleUniform(rng, -8, 8);
      }
      Vector5 qh = test::randomPosture(rng), uh;
      for (int j = 0; j < 5; ++j) uh[j] = sampleUniform(rng, -1, 1);
      w.reset(qe, ue, qh, uh);
      RecursivePlant plant = *w.plant();
      plant.setExoTorque(u);
      Y ydot;
      plant.calcDerivative(plant.y(), ydot);
      const Y ref = test::simbodyDerivative(w, u);
      const double e = (ydot - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-10) << "exo " << which << " sample " << sample;
    }
    std::printf("exo %d (%d joints): largest relative difference of dy/dt %.2e\n", which, n, worst);
  }
}

std::vector<TruthSnapshot> runShipped(int which, Dynamics dynamics, int periods) {
  WorldParams p = shippedExoWorld(which, dynamics);
  World w(p);
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  const Vector5 q0 = test::neutralPosture();
  human::MotorController human(p.human, human::IntendedMotion(q0).reach(q0 + Vector5::Constant(0.15), 0.8));
  const ExoPostureFit fit = w.fitExoPosture(q0);
  w.reset(fit.q, fit.qdot, q0, Vector5::Zero(), human.holdingSolution(q0).muscle_activation);
  return test::stepClosedLoop(w, ctrl->controller(), human, periods, [](double) {});
}

TEST(UrdfWorld, TrajectoryMatchesTheSimbodyEngineStepForStep) {
  // itsmc and a reach, 1 s, on both engines with the same scheme: the difference is round-off.
  for (int which = 0; which < 3; ++which) {
    const auto a = runShipped(which, Dynamics::kRecursive, 1000), b = runShipped(which, Dynamics::kSimbody, 1000);
    ASSERT_EQ(a.size(), b.size());
    double dq = 0, dtau = 0, moved = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      dq = std::max({dq, (a[k].exoQ - b[k].exoQ).cwiseAbs().maxCoeff(), (a[k].humanQ - b[k].humanQ).cwiseAbs().maxCoeff()});
      dtau = std::max(dtau, (a[k].tauInt - b[k].tauInt).cwiseAbs().maxCoeff());
      moved = std::max(moved, (a[k].exoQ - a.front().exoQ).cwiseAbs().maxCoeff());
    }
    std::printf("exo %d: max |dq| %.2e, |d tau_int| %.2e N m, largest joint motion %.3f\n", which, dq, dtau, moved);
    EXPECT_LT(dq, 1e-9);
    EXPECT_LT(dtau, 1e-7);
    EXPECT_GT(moved, 0.05);  // the exo followed the reach
  }
}

Matrix3 toEigenRotation(const SimTK::Rotation& R) {
  Matrix3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R.asMat33()(r, c);
  return m;
}

/// The straps' spring energy at an exo posture, from the Simbody frames (the test's own sum).
double strapEnergy(const World& w, const ExoVector& qe, const Vector5& qh) {
  SimTK::State s = w.state();
  w.exo().setQ(s, qe);
  w.human().setJointAngles(s, qh);
  w.system().realize(s, SimTK::Stage::Position);
  double E = 0;
  for (const Strap& st : w.straps()) {
    const SimTK::Transform X_GC = st.exoBody().getBodyTransform(s) * st.exoFrame();
    const SimTK::Transform X_GH = st.humanBody().getBodyTransform(s) * st.humanFrame();
    const SimTK::Vec3 x = ~X_GC.R() * (X_GC.p() - X_GH.p());
    const Eigen::AngleAxisd aa(toEigenRotation(~X_GC.R() * X_GH.R()));  // the same angle, cuff axes
    const Vector3 th = -aa.angle() * aa.axis();
    for (int i = 0; i < 3; ++i)
      E += 0.5 * st.params().stiffness[i] * x[i] * x[i] + 0.5 * st.params().rotationalStiffness[i] * th[i] * th[i];
  }
  return E;
}

TEST(UrdfWorld, TheExportedAnatomicalExoIsSolvedAtTheHumansAnglesOverRandomPostures) {
  // The anatomical exo exported at the subject's lengths, its base at the human shoulder and
  // its cuffs at the same distances as their frames: the two chains are the same, so the only
  // posture without strap energy is the human's.
  const fs::path dir = fs::temp_directory_path() / "exozero_test_urdf_world";
  fs::create_directories(dir);
  const human::HumanParams subject = human::makeSubject("female50");
  ExoParams preset = makeExoParams(KinematicPreset::kAnatomical, subject.upper_arm.length, subject.forearm.length);
  // Joints renamed: the solver's second start (the human's angles on joints of the human's names)
  // would begin at the answer; from zero alone it has to find it.
  preset.jointNames = {"j0", "j1", "j2", "j3", "j4"};
  writeExoUrdf(dir / "aligned.urdf", preset);
  WorldParams p;
  p.human = subject;
  p.exo = makeUrdfExoParams({dir / "aligned.urdf", {}, {}, {}});
  p.straps.clear();
  mountCuff(p, "upper_arm", "upper_arm", "upper_arm", preset.upperArmCuffDistance);
  mountCuff(p, "forearm", "forearm", "forearm", preset.forearmCuffDistance);
  mountCuff(p, "handle", "handle", "hand", preset.handleOffset);
  World w(p);
  Rng rng = makeRng(11);
  double worst = 0, worstForce = 0;
  for (int sample = 0; sample < 25; ++sample) {
    Vector5 qh;
    for (int i = 0; i < 5; ++i) {  // the exo's ranges, away from their ends (a solution inside)
      const JointRange& r = preset.limits[static_cast<std::size_t>(i)];
      qh[i] = sampleUniform(rng, r.lower + 0.05, r.upper - 0.05);
    }
    const ExoPostureFit fit = w.fitExoPosture(qh);
    EXPECT_FALSE(fit.shared);
    worst = std::max(worst, (fit.q - qh).cwiseAbs().maxCoeff());
    for (double f : fit.force) worstForce = std::max(worstForce, f);
    EXPECT_LT((fit.q - qh).cwiseAbs().maxCoeff(), 1e-6) << "sample " << sample;
  }
  std::printf("largest |q_exo - q_human| %.2e rad, largest residual strap force %.2e N\n", worst, worstForce);
  EXPECT_LT(worstForce, 1e-3);
}

TEST(UrdfWorld, TheSolvedPostureIsAMinimumOfTheStrapEnergyInsideTheRanges) {
  // The 4-DOF exo cannot follow the human exactly (offset axes, no pronation): no posture is free
  // of strap energy. The solution must be a minimum: no joint moved by +-h (inside its range)
  // lowers the energy the test sums itself; its residual is what summary.json reports.
  WorldParams p = shippedExoWorld(0, Dynamics::kRecursive);
  World w(p);
  Rng rng = makeRng(12);
  for (int sample = 0; sample < 20; ++sample) {
    const Vector5 qh = test::randomPosture(rng);
    const ExoPostureFit fit = w.fitExoPosture(qh);
    const double E = strapEnergy(w, fit.q, qh);
    EXPECT_NEAR(E, fit.energy, 1e-9 * (1 + E));
    EXPECT_GT(E, 0.0);
    for (int i = 0; i < w.numExoJoints(); ++i)
      for (double h : {1e-4, -1e-4}) {
        ExoVector q = fit.q;
        q[i] += h;
        const JointRange& r = p.exo.limits[static_cast<std::size_t>(i)];
        if (q[i] < r.lower || q[i] > r.upper) continue;
        EXPECT_GE(strapEnergy(w, q, qh), E - 1e-9 * (1 + E)) << "sample " << sample << " joint " << i << " h " << h;
      }
  }
}

TEST(UrdfWorld, PassiveJointsGetNoDriveTorqueAndTheirOwnSpringDamperAndFriction) {
  WorldParams p = shippedExoWorld(1, Dynamics::kRecursive);
  World w(p);
  const int n = w.numExoJoints();
  Rng rng = makeRng(13);
  w.reset(w.fitExoPosture(test::neutralPosture()).q, ExoVector::Zero(n), test::neutralPosture(), Vector5::Zero());
  for (int k = 0; k < 50; ++k) {
    ExoVector u(n);
    for (int i = 0; i < n; ++i) u[i] = sampleUniform(rng, -10, 10);
    w.setExoCommand(u);
    ASSERT_EQ(w.step(), StepStatus::kOk);
    for (int i = 0; i < n; ++i) {
      if (p.exo.isPassive(i)) {
        EXPECT_EQ(w.appliedExoTorque()[i], 0.0) << "joint " << i;
      } else if (k > 10) {
        EXPECT_NE(w.appliedExoTorque()[i], 0.0);
      }
    }
  }
  // The joint element's law against the formula, at random q, q'.
  for (int sample = 0; sample < 50; ++sample) {
    ExoVector q(n), qd(n);
    for (int i = 0; i < n; ++i) q[i] = sampleUniform(rng, -0.02, 0.02), qd[i] = sampleUniform(rng, -1, 1);
    const ExoVector f = calcExoJointForces(p.exo, q, qd);
    for (int i = 0; i < n; ++i) {
      if (!p.exo.isPassive(i)) continue;
      const PassiveJointParams& pj = p.exo.passive[static_cast<std::size_t>(i)];
      const double v0 = p.exo.actuators[static_cast<std::size_t>(i)].coulombVelocity;
      EXPECT_NEAR(f[i], -pj.stiffness * (q[i] - pj.rest) - pj.damping * qd[i] - pj.friction * std::tanh(qd[i] / v0), 1e-12);
      EXPECT_EQ(p.exo.armature(i), 0.0);
    }
  }
}

}  // namespace
}  // namespace exo::coupling
