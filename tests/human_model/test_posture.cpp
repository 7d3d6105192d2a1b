// The human arm alone holds its posture over the whole workspace, with a stiffness of the size
// people have: a grid of postures over the joint ranges for several subjects, the static loop's
// stability and stiffness at every one of them, the stiffness against an independent sum of its
// parts and against the deviation a hand force causes, and the published stiffness-torque slope.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>

#include "human_model/impedance.h"
#include "human_model/population.h"
#include "tests/human_model/human_alone.h"

using namespace exo::human;
using exo::human::test::kDeg;
using exo::Vector5;

namespace {

// Published ranges (human_model/README.md, "Impedance"), widened so that the test checks the
// order of magnitude at every posture, not one study's mean:
// - joint stiffness of shoulder and elbow in posture: ~10-16 N m/rad relaxed (Shadmehr &
//   Mussa-Ivaldi 1994), rising linearly with the joint torque to ~40-60 N m/rad (Gomi & Osu
//   1998; Tee et al. 2004), elbow 25 N m/rad during tracking (Viviani et al. 1976). Widened
//   exactly 2x, to 5-120 N m/rad, at male50's size, and scaled by the subject's arm inertia
//   relative to male50's, body mass x height^2: the motor controller's feedback stiffness is
//   M(p) w^2 (FeedbackParams). Measured over the grid: male50 7.3-89 N m/rad; female05 (scale
//   0.52) 3.8-46, window 2.6-63; male95 (1.54) 11.7-127, window 7.7-185;
// - hand endpoint stiffness: a few hundred N/m relaxed, ellipse axes ~100-800 N/m (Mussa-Ivaldi,
//   Hogan & Bizzi 1985), rising several-fold with voluntary force (Perreault et al. 2001).
constexpr double kJointStiffnessMin = 5.0, kJointStiffnessMax = 120.0;  // [N m/rad] at male50's size
constexpr double kEndpointStiffnessMin = 30.0, kEndpointStiffnessMax = 3000.0;  // [N/m]
// Perturbations of the size the experiments used (~1 deg, 5-8 mm at the hand): the short-range
// stiffness partly yields over them.
constexpr double kExperimentalStep = 0.02;  // [rad]

struct SubjectCase {
  std::string label;
  HumanParams params;
  int commandEvery{1};  ///< motor command refreshed every this many 1 ms periods, held between
};
void PrintTo(const SubjectCase& c, std::ostream* os) { *os << c.label; }  // gtest: the name, not bytes

std::vector<SubjectCase> subjects(bool withCommandRates = true) {
  std::vector<SubjectCase> out;
  for (const char* n : {"male50", "female05", "male95"}) out.push_back({n, makeSubject(n)});
  // A sampled subject at the population's longest sensory delay: the hardest loop to stabilise.
  HumanParams slow = PopulationSampler(5).sample(2);
  slow.sensory_delay = PopulationParams{}.sensory_delay_max;
  out.push_back({"sample_5_2_delay60ms", slow});
  // The same subjects with the motor command at 200 Hz (every 5 ms, held), the run plan's
  // command-rate lever (docs/performance.md).
  const std::size_t n = out.size();
  if (withCommandRates)
    for (std::size_t i = 0; i < n; ++i) out.push_back({out[i].label + "_200Hz", out[i].params, 5});
  return out;
}

class PostureGrid : public ::testing::TestWithParam<SubjectCase> {};

// Each of 50 postures spread over the joint ranges, started 0.5 deg off the intention (signs
// alternating by joint and posture), is held within 2 deg on every joint from 0.5 s to 3 s with
// no external force, without the reserves.
TEST_P(PostureGrid, EveryPostureIsHeldWithinTwoDegreesForThreeSeconds) {
  const HumanParams& p = GetParam().params;
  const auto grid = test::workspaceGrid(p, 50);
  int held = 0;
  double worst = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    test::HumanAloneOptions o;
    o.commandEvery = GetParam().commandEvery;
    for (int j = 0; j < exo::kNumJoints; ++j) o.startOffset[j] = ((i + j) % 2 ? 0.5 : -0.5) * kDeg;
    const test::HumanAloneRun r = test::runHumanAlone(p, IntendedMotion(grid[i]).hold(o.duration), o);
    EXPECT_LT(r.maxDeviation, 2.0 * kDeg) << "posture " << i << ": " << grid[i].transpose();
    EXPECT_LT(r.maxReserve, 1e-6) << "posture " << i;
    held += r.maxDeviation < 2.0 * kDeg;
    worst = std::max(worst, r.maxDeviation);
  }
  std::printf("%s: %d of %zu grid postures held within 2 deg, largest deviation after 0.5 s %.3f deg\n",
              GetParam().label.c_str(), held, grid.size(), worst / kDeg);
}

// The static loop (the plant's net torque under the controls the motor controller settles on)
// is stable at every grid posture, and its stiffness is of human size: no posture held by a
// rigid arm, none by a limp one.
class PostureStatics : public ::testing::TestWithParam<SubjectCase> {};  // no command rate enters

TEST_P(PostureStatics, StaticLoopIsStableWithHumanStiffnessAtEveryPosture) {
  const HumanParams& p = GetParam().params;
  const HumanParams ref = makeSubject("male50");
  const double size = p.body_mass * p.height * p.height / (ref.body_mass * ref.height * ref.height);
  for (const Vector5& q : test::workspaceGrid(p, 50)) {
    const StaticImpedance z = calcStaticImpedance(p, q);
    EXPECT_GT(z.loop_eigenvalues[0].real(), 0.0) << q.transpose();
    for (int j : {0, 1, 3}) {  // shoulder flexion, abduction, elbow
      EXPECT_GT(z.joint_stiffness(j, j), kJointStiffnessMin * size) << j << " at " << q.transpose();
      EXPECT_LT(z.joint_stiffness(j, j), kJointStiffnessMax * size) << j << " at " << q.transpose();
    }
    // Endpoint stiffness where it is finite: towards a straight elbow the arm becomes singular
    // and its stiffness along the arm grows without bound (as a person's does); the published
    // ellipses are for elbow angles in mid-range (about 40-115 deg).
    if (q[3] > 0.7 && q[3] < 2.0) {
      const StaticImpedance zx = calcStaticImpedance(p, q, kExperimentalStep);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (zx.endpoint_stiffness + zx.endpoint_stiffness.transpose()));
      EXPECT_GT(es.eigenvalues().minCoeff(), kEndpointStiffnessMin) << q.transpose();
      EXPECT_LT(es.eigenvalues().maxCoeff(), kEndpointStiffnessMax) << q.transpose();
    }
    EXPECT_LT(z.reserve_torque.cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Subjects, PostureGrid, ::testing::ValuesIn(subjects()),
                         [](const auto& info) { return info.param.label; });
INSTANTIATE_TEST_SUITE_P(Subjects, PostureStatics, ::testing::ValuesIn(subjects(false)),
                         [](const auto& info) { return info.param.label; });

// Near the ends of the ranges (the 16 corners of the central 90% of the shoulder and elbow
// ranges), where passive muscle forces and the joint-limit springs are largest.
TEST(PostureEdges, CornerPosturesAreHeldWithinTwoDegrees) {
  for (const char* n : {"male50", "female05"}) {
    const HumanParams p = makeSubject(n);
    for (const Vector5& q : test::edgePostures(p)) {
      test::HumanAloneOptions o;
      o.startOffset.setConstant(0.5 * kDeg);
      const test::HumanAloneRun r = test::runHumanAlone(p, IntendedMotion(q).hold(o.duration), o);
      EXPECT_LT(r.maxDeviation, 2.0 * kDeg) << n << " at " << q.transpose();
    }
  }
}

// The static stiffness is the sum of its parts, computed independently here: the delayed
// feedback's w^2 M(q) (the planner compensates gravity and the muscles' geometry at the
// estimated posture), the passive joint stiffness, and the short-range stiffness of the active
// muscles (gamma a F_iso / l0 along each path, r r^T at the joints) and of the lumped torque
// actuators (gamma rho |tau|). Finite differences of 1e-4 rad: agreement to 1e-4 relative.
TEST(ArmImpedance, StaticStiffnessIsFeedbackPlusPassivePlusShortRangeStiffness) {
  const HumanParams p = makeSubject("male50");
  const double w = 2 * 3.14159265358979323846 * p.feedback.natural_frequency[0];
  const ShortRangeStiffnessParams& srs = p.short_range_stiffness;
  for (const Vector5& q : test::workspaceGrid(p, 6)) {
    const StaticImpedance z = calcStaticImpedance(p, q);
    // The activations that hold q, and the muscles' geometry there, from the internal model.
    MotorController mc(p, IntendedMotion(q).hold(1));
    const StaticOptimizationResult hold = mc.holdingSolution(q);
    HumanOnlySystem arm(p);
    const HumanHandles& h = arm.handles();
    SimTK::State s = arm.makeState();
    h.setJointAngles(s, q);
    arm.system().realize(s, SimTK::Stage::Velocity);
    const MomentArmMatrix r = h.calcMomentArms(s);
    const auto kin = h.calcMuscleKinematics(s);
    Matrix5 expected = w * w * z.mass_matrix;
    for (int j = 0; j < exo::kNumJoints; ++j) expected(j, j) += p.joints[static_cast<std::size_t>(j)].stiffness;
    for (int i = 0; i < kNumMuscles; ++i) {
      // Fibre (gamma F_iso / l0) in series with the tendon at the holding force (Thelen's toe
      // region: dF/de = (k_toe / e_toe)(F/F0 + F_toe / (e^k_toe - 1)) F0, over lts).
      const MuscleKinematics& ki = kin[static_cast<std::size_t>(i)];
      const MuscleParams& mp = p.muscles[static_cast<std::size_t>(i)];
      const double f0 = h.model().max_force[i];
      const double force = hold.muscle_activation[i] * ki.active_factor + ki.passive_force;
      const double eToe = 0.609 * p.curves.fmax_tendon_strain;
      ASSERT_LT(force / f0, 0.33);  // in the toe region at these postures
      const double kt = f0 * (3.0 / eToe) * (force / f0 + 0.33 / (std::exp(3.0) - 1)) / mp.tendon_slack_length;
      const double kf = srs.gamma * hold.muscle_activation[i] * ki.isometric_factor / mp.optimal_fiber_length;
      const double k = kf * kt / (kf + kt);
      expected += k * r.row(i).transpose() * r.row(i);
    }
    for (int a = 0; a < kNumTorqueActuators; ++a) {
      const int j = kTorqueActuatorDofs[static_cast<std::size_t>(a)];
      expected(j, j) += srs.gamma * srs.lumped_moment_arm_ratio[static_cast<std::size_t>(a)] * std::abs(hold.torque_activation[a]) *
                        h.model().max_torque[a];
    }
    EXPECT_LT((z.joint_stiffness - expected).cwiseAbs().maxCoeff(), 1e-4 * expected.cwiseAbs().maxCoeff())
        << q.transpose() << "\nmeasured\n" << z.joint_stiffness << "\nexpected\n" << expected;
  }
}

// A small constant force (0.3 N) on the hand moves a holding arm by the static compliance:
// the mean deviation over the last 0.5 s of a 2.5 s hold equals K^-1 J^T F within 10 % (the
// short-range stiffness is slightly nonlinear over the deflection and the loop still settles).
TEST(ArmImpedance, HandForceDeviationMatchesTheStaticStiffness) {
  const HumanParams p = makeSubject("male50");
  const Vector5 postures[] = {(Vector5() << 0.5, 0.3, 0.0, 1.57, 0.0).finished(),
                              (Vector5() << 0.9, 0.7, -0.1, 1.47, 0.1).finished(),
                              (Vector5() << 0.2, 0.1, 0.3, 0.8, 0.0).finished()};
  for (const Vector5& q : postures) {
    const StaticImpedance z = calcStaticImpedance(p, q);
    for (int d = 0; d < 3; ++d) {
      test::HumanAloneOptions o;
      o.duration = 2.5;
      o.handForce = exo::Vector3::Zero();
      o.handForce[d] = 0.3;  // [N]: small enough for the short-range stiffness to stay linear
      const test::HumanAloneRun r = test::runHumanAlone(p, IntendedMotion(q).hold(o.duration), o);
      const Vector5 expected = z.joint_stiffness.fullPivLu().solve(z.hand_jacobian.transpose() * o.handForce);
      EXPECT_LT((r.meanOffset - expected).norm(), 0.10 * expected.norm())
          << "force axis " << d << " at " << q.transpose() << "\nrun " << r.meanOffset.transpose()
          << "\nstatic " << expected.transpose();
    }
  }
}

// Elbow stiffness rises linearly with the elbow's background torque, as measured in people
// (Gomi & Osu 1998; Bennett 1993): holding objects of 0-3 kg at 90 deg elbow flexion, the slope
// dK/d|tau| lies within 3-12 rad^-1 (Tee et al. 2004 fitted 3.2-6.2 rad^-1 to such data, widened
// 2x) and the stiffness with the forearm's own weight within 10-60 N m/rad (25 N m/rad during
// tracking, Viviani et al. 1976). Perturbations of the experiments' size.
TEST(ArmImpedance, ElbowStiffnessRisesWithBackgroundTorqueAsInPeople) {
  const Vector5 q = (Vector5() << 0.3, 0.2, 0.0, 1.5708, 0.0).finished();
  std::vector<double> tau, k;
  for (double load : {0.0, 1.0, 2.0, 3.0}) {
    HumanParams p = makeSubject("male50");
    // An object held at the wrist: the subject knows its own load (it is in the internal model).
    const double m0 = p.hand.mass;
    p.hand.mass += load;
    p.hand.com *= m0 / p.hand.mass;  // the object's centre at the wrist (the hand frame origin)
    const StaticImpedance z = calcStaticImpedance(p, q, kExperimentalStep);
    tau.push_back(std::abs(z.holding_torque[3]));
    k.push_back(z.joint_stiffness(3, 3));
  }
  // Least-squares line.
  const double n = static_cast<double>(tau.size());
  double st = 0, sk = 0, stt = 0, stk = 0;
  for (std::size_t i = 0; i < tau.size(); ++i) st += tau[i], sk += k[i], stt += tau[i] * tau[i], stk += tau[i] * k[i];
  const double slope = (n * stk - st * sk) / (n * stt - st * st), intercept = (sk - slope * st) / n;
  std::printf("elbow stiffness = %.2f + %.2f |tau| N m/rad (tau %.2f..%.2f N m)\n", intercept, slope, tau.front(), tau.back());
  EXPECT_GT(slope, 3.0);
  EXPECT_LT(slope, 12.0);
  EXPECT_GT(k.front(), 10.0);
  EXPECT_LT(k.front(), 60.0);
  for (std::size_t i = 0; i < tau.size(); ++i) EXPECT_NEAR(k[i], intercept + slope * tau[i], 0.1 * k[i]) << "linear";
}

}  // namespace
