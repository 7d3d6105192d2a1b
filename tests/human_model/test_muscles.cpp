// Muscle curves, activation dynamics, moment arms and strength of the arm26-based muscles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <array>
#include <map>
#include <regex>
#include <sstream>

#include "human_model/human_builder.h"
#include "human_model/muscle_model.h"

using namespace exo::human;

namespace {

constexpr double kPi = 3.14159265358979323846;

exo::Vector5 posture(double q0, double q1, double q2, double q3, double q4) {
  exo::Vector5 q;
  q << q0, q1, q2, q3, q4;
  return q;
}

}  // namespace

// Thelen DG (2003) J Biomech Eng 125:70-77, with arm26's shape constants (KshapeActive 0.5,
// KshapePassive 4, FmaxMuscleStrain 0.6, Af 0.3, Flen 1.8).
TEST(MuscleCurves, ThelenCurvesHitTheirPublishedAnchorPoints) {
  const MuscleCurveParams c;
  // Active force-length: 1 at optimal length; Gaussian exp(-(l-1)^2/0.5), so 0.5 at
  // l = 1 +- sqrt(0.5 ln 2).
  EXPECT_DOUBLE_EQ(activeForceLength(1.0, c), 1.0);
  EXPECT_NEAR(activeForceLength(1.0 + std::sqrt(0.5 * std::log(2.0)), c), 0.5, 1e-12);
  EXPECT_NEAR(activeForceLength(1.0 - std::sqrt(0.5 * std::log(2.0)), c), 0.5, 1e-12);
  // Passive: zero up to optimal length, F0 at strain FmaxMuscleStrain = 0.6 (l = 1.6).
  EXPECT_EQ(passiveForceLength(1.0, c), 0.0);
  EXPECT_EQ(passiveForceLength(0.8, c), 0.0);
  EXPECT_NEAR(passiveForceLength(1.6, c), 1.0, 1e-12);
  EXPECT_GT(passiveForceLength(1.3, c), 0.0);
  EXPECT_LT(passiveForceLength(1.3, c), 0.2);
  // Force-velocity: 1 isometric, 0 at max shortening velocity, eccentric plateau Flen = 1.8.
  EXPECT_DOUBLE_EQ(forceVelocity(0.0, c), 1.0);
  EXPECT_NEAR(forceVelocity(-1.0, c), 0.0, 1e-15);
  EXPECT_NEAR(forceVelocity(1e6, c), 1.8, 1e-5);
  // Hill hyperbola (1 + v)/(1 - v/Af) at v = -0.5: 0.5 / (1 + 0.5/0.3) = 0.1875.
  EXPECT_NEAR(forceVelocity(-0.5, c), 0.1875, 1e-12);
  // Continuous through zero, and monotone increasing.
  EXPECT_NEAR(forceVelocity(1e-9, c), 1.0, 1e-7);
  EXPECT_NEAR(forceVelocity(-1e-9, c), 1.0, 1e-7);
  double prev = -1;
  for (double v = -1.0; v <= 2.0; v += 0.01) {
    const double f = forceVelocity(v, c);
    EXPECT_GT(f, prev) << v;
    prev = f;
  }
}

TEST(MuscleCurves, ActivationDynamicsFollowThelenTimeConstants) {
  // Thelen eq. 1-2: da/dt = (u - a) / tau, tau = tau_a (0.5 + 1.5 a) rising, tau_d / (0.5 + 1.5 a)
  // falling. arm26: tau_a = 10 ms, tau_d = 40 ms.
  EXPECT_NEAR(activationDerivative(1.0, 0.0, 0.01, 0.04), 1.0 / 0.005, 1e-9);
  EXPECT_NEAR(activationDerivative(1.0, 0.5, 0.01, 0.04), 0.5 / (0.01 * 1.25), 1e-9);
  EXPECT_NEAR(activationDerivative(0.0, 1.0, 0.01, 0.04), -1.0 / (0.04 / 2.0), 1e-9);
  EXPECT_NEAR(activationDerivative(0.3, 0.3, 0.01, 0.04), 0.0, 1e-15);
}

TEST(MuscleCurves, ActivationsAreStateVariablesThatSimbodyIntegrates) {
  // Step excitation 1 on BIClong, 0.2 on TRIlong, torque-actuator command 0.5: Simbody's
  // integrator must reproduce an independent RK4 solution of the same ODEs.
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  h.setJointAngles(s, posture(0, 0, 0, 1.2, 0));
  HumanControls c;
  c.muscle_excitation[0] = 1.0;
  c.muscle_excitation[3] = 0.2;
  c.torque_excitation[2] = 0.5;
  h.setControls(s, c);
  SimTK::RungeKuttaMersonIntegrator integ(sys.system());
  integ.setAccuracy(1e-8);
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(s);
  ts.stepTo(0.05);
  const MuscleVector a = h.getMuscleActivations(ts.getState());
  auto rk4 = [](double u, double tauA, double tauD, double T) {
    double x = 0;
    const int n = 5000;
    const double dt = T / n;
    for (int i = 0; i < n; ++i) {
      const double k1 = activationDerivative(u, x, tauA, tauD);
      const double k2 = activationDerivative(u, x + 0.5 * dt * k1, tauA, tauD);
      const double k3 = activationDerivative(u, x + 0.5 * dt * k2, tauA, tauD);
      const double k4 = activationDerivative(u, x + dt * k3, tauA, tauD);
      x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return x;
  };
  EXPECT_NEAR(a[0], rk4(1.0, 0.01, 0.04, 0.05), 1e-6);
  EXPECT_NEAR(a[3], rk4(0.2, 0.01, 0.04, 0.05), 1e-6);
  EXPECT_EQ(a[1], 0.0);
  EXPECT_NEAR(h.getTorqueActivations(ts.getState())[2], 0.5 * (1 - std::exp(-0.05 / 0.03)), 1e-6);
  EXPECT_GT(a[0], 0.9);  // nearly fully active after 5 activation time constants
}

TEST(MomentArms, VirtualWorkEqualsCentralDifferenceOfPathLength) {
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  const exo::Vector5 postures[] = {posture(0, 0, 0, 0.3, 0), posture(0.4, 0.3, -0.2, 1.0, 0.3),
                                   posture(1.2, 0.8, 0.5, 1.6, -0.4), posture(-0.5, -0.2, 0.9, 2.1, 0.9),
                                   posture(2.0, 1.2, -0.9, 0.7, 0.0)};
  const double step = 1e-5;
  int wrapped = 0;
  for (const exo::Vector5& q : postures) {
    h.setJointAngles(s, q);
    sys.system().realize(s, SimTK::Stage::Position);
    const MomentArmMatrix r = h.calcMomentArms(s);
    const BodyPoses X = h.getBodyPoses(s);
    for (int i = 0; i < kNumMuscles; ++i) wrapped += h.model().geometry.calcPath(i, X).wrapping;
    for (int j = 0; j < exo::kNumJoints; ++j) {
      exo::Vector5 qp = q, qm = q;
      qp[j] += step;
      qm[j] -= step;
      h.setJointAngles(s, qp);
      sys.system().realize(s, SimTK::Stage::Position);
      const MuscleVector Lp = h.calcMuscleLengths(s);
      h.setJointAngles(s, qm);
      sys.system().realize(s, SimTK::Stage::Position);
      const MuscleVector Lm = h.calcMuscleLengths(s);
      for (int i = 0; i < kNumMuscles; ++i)
        EXPECT_NEAR(r(i, j), -(Lp[i] - Lm[i]) / (2 * step), 1e-6)
            << kMuscleNames[static_cast<std::size_t>(i)] << " joint " << j;
    }
  }
  EXPECT_GT(wrapped, 5);  // the cylinder wrap is exercised, not only straight segments
}

TEST(MomentArms, LengtheningSpeedEqualsMinusMomentArmsTimesJointSpeeds) {
  const HumanParams p = makeSubject("female05");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  h.setJointAngles(s, posture(0.6, 0.4, 0.3, 1.3, 0.2));
  const exo::Vector5 qd = posture(0.7, -0.5, 0.9, -1.1, 2.0);
  h.setJointSpeeds(s, qd);
  sys.system().realize(s, SimTK::Stage::Velocity);
  const MuscleVector v = h.calcMuscleLengtheningSpeeds(s);
  const MuscleVector expected = -h.calcMomentArms(s) * qd;
  for (int i = 0; i < kNumMuscles; ++i) EXPECT_NEAR(v[i], expected[i], 1e-12);
}

// Elbow flexion moment arms over 20..120 deg against published curves. Reference: the
// polynomial fits of Pigeon, Yahia & Feldman (1996) J Biomech 29:1365-1370 (moment arm in cm,
// angle a in rad), for biceps (both heads), brachialis and triceps; and for triceps the in-vivo
// MRI values of Sugisaki et al. (2010) J Biomech 43:2844-2847: 2.39 +- 0.14 cm at 30 deg,
// 1.74 +- 0.13 cm at 110 deg. Tolerance vs the fits: 10 mm (cadaver-to-cadaver spread of the
// biceps moment arm is of that order, Murray et al. 1995 J Biomech 28:513-525); vs Sugisaki:
// mean +- 3 SD. A sign, frame or scaling error fails this.
TEST(MomentArms, ElbowMomentArmsLieWithinPublishedRanges) {
  auto bic = [](double a) {
    return 1.963 - 1.44 * a + 3.031 * a * a + 0.887 * std::pow(a, 3) - 1.418 * std::pow(a, 4) +
           0.285 * std::pow(a, 5);
  };
  auto bra = [](double a) {
    return 1.554 + 0.0813 * a - 1.689 * a * a + 3.523 * std::pow(a, 3) - 1.811 * std::pow(a, 4) +
           0.276 * std::pow(a, 5);
  };
  auto tri = [](double a) {
    return -2.365 - 1.015 * a + 1.92 * a * a - 1.035 * std::pow(a, 3) + 0.257 * std::pow(a, 4) -
           0.0262 * std::pow(a, 5);
  };
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  auto elbowArms = [&](double deg) {
    h.setJointAngles(s, posture(0, 0, 0, deg * kPi / 180, 0));
    sys.system().realize(s, SimTK::Stage::Position);
    return MuscleVector(h.calcMomentArms(s).col(3));
  };
  for (double deg = 20; deg <= 120; deg += 10) {
    const double a = deg * kPi / 180;
    const MuscleVector r = elbowArms(deg);
    const double ref[kNumMuscles] = {bic(a), bic(a), bra(a), tri(a), tri(a), tri(a)};
    for (int i = 0; i < kNumMuscles; ++i)
      EXPECT_NEAR(r[i], ref[i] / 100, 0.010)
          << kMuscleNames[static_cast<std::size_t>(i)] << " at " << deg << " deg";
  }
  for (int i = 3; i < 6; ++i) {
    EXPECT_NEAR(-elbowArms(30)[i], 0.0239, 3 * 0.0014) << kMuscleNames[static_cast<std::size_t>(i)];
    EXPECT_NEAR(-elbowArms(110)[i], 0.0174, 3 * 0.0013) << kMuscleNames[static_cast<std::size_t>(i)];
  }
}

namespace {

double maxIsometricElbowFlexionTorque(const HumanParams& p) {
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  h.setJointAngles(s, posture(0, 0, 0, kPi / 2, 0));
  sys.system().realize(s, SimTK::Stage::Velocity);
  const MomentArmMatrix r = h.calcMomentArms(s);
  const auto k = h.calcMuscleKinematics(s);
  double tau = 0;
  for (int i = 0; i < kNumMuscles; ++i) {
    const auto& ki = k[static_cast<std::size_t>(i)];
    tau += r(i, 3) * ki.passive_force + (r(i, 3) > 0 ? r(i, 3) * ki.active_factor : 0.0);
  }
  return tau;
}

}  // namespace

// Maximal elbow-flexion torque of adult men near 90 deg. Anchor: Lategan & Kruger (2003), Afr J
// Phys Health Educ Recreat Dance (special ed.):165-172, 199 young men, concentric isokinetic
// peak flexion torque 0.78 +- 0.12 N m per kg body mass, i.e. 57 +- 9 N m at 73 kg; isometric
// torque exceeds concentric isokinetic torque, and values of 60-80 N m are commonly reported
// for isometric flexion at 90 deg (e.g. Askew et al. 1987, Clin Orthop Relat Res 222:261-266).
// We accept 50-90 N m: arm26 lacks brachioradialis and the population spread is about +-20%.
TEST(MuscleStrength, MaxIsometricElbowFlexionOfMale50IsInThePublishedRangeAndScales) {
  const HumanParams p = makeSubject("male50");
  const double tau = maxIsometricElbowFlexionTorque(p);
  EXPECT_GT(tau, 50.0);
  EXPECT_LT(tau, 90.0);
  HumanParams weak = p;
  weak.strength_factor = 0.6;
  EXPECT_NEAR(maxIsometricElbowFlexionTorque(weak), 0.6 * tau, 1e-9 * tau);
}

// Cross-check of the parameter table against OpenSim's arm26.osim (CC BY 3.0), parsed here
// with plain text matching, independent of the library. A clone without the shared reference
// skips it; under CI (environment variable CI set, other than "0" or "false") a missing
// reference fails, so that CI cannot pass without the cross-check.
TEST(Arm26, MuscleParametersMatchTheReferenceModelFile) {
  const std::string path = std::string(EXOZERO_SHARED_REFERENCE_DIR) + "/arm26.osim";
  std::ifstream in(path);
  if (!in) {
    const char* ci = std::getenv("CI");
    if (ci && *ci && std::string(ci) != "0" && std::string(ci) != "false")
      FAIL() << "reference model not found at " << path << " (CI=" << ci << ": the cross-check must run)";
    GTEST_SKIP() << "reference model not found at " << path << "; cross-check skipped";
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto table = arm26Muscles();
  const MuscleCurveParams curves;
  const MuscleGeometry ref = MuscleGeometry::arm26Reference();
  for (int i = 0; i < kNumMuscles; ++i) {
    const std::string name = kMuscleNames[static_cast<std::size_t>(i)];
    const auto begin = text.find("<Thelen2003Muscle name=\"" + name + "\">");
    ASSERT_NE(begin, std::string::npos) << name;
    const auto end = text.find("</Thelen2003Muscle>", begin);
    const std::string block = text.substr(begin, end - begin);
    auto value = [&](const std::string& tag) {
      const std::regex re("<" + tag + ">\\s*([-+0-9.eE]+)\\s*</" + tag + ">");
      std::smatch m;
      EXPECT_TRUE(std::regex_search(block, m, re)) << name << " " << tag;
      return std::stod(m[1].str());
    };
    const MuscleParams& mp = table[static_cast<std::size_t>(i)];
    EXPECT_NEAR(mp.max_isometric_force, value("max_isometric_force"), 1e-6) << name;
    EXPECT_NEAR(mp.optimal_fiber_length, value("optimal_fiber_length"), 1e-9) << name;
    // BICshort's and TRIlong's slack lengths are recalibrated (human_params.cpp; checked by
    // Arm26.FibreLengthsStayWithinPhysiologicalRangeOverTheJointRanges below).
    if (name == "BICshort") EXPECT_NEAR(mp.tendon_slack_length, 0.2302, 1e-12);
    else if (name == "TRIlong") EXPECT_NEAR(mp.tendon_slack_length, 0.1946, 1e-12);
    else EXPECT_NEAR(mp.tendon_slack_length, value("tendon_slack_length"), 1e-9) << name;
    EXPECT_NEAR(mp.pennation_at_optimal, value("pennation_angle_at_optimal"), 1e-8) << name;
    EXPECT_NEAR(mp.max_contraction_velocity, value("max_contraction_velocity"), 1e-12) << name;
    EXPECT_NEAR(mp.activation_time_constant, value("activation_time_constant"), 1e-12) << name;
    EXPECT_NEAR(mp.deactivation_time_constant, value("deactivation_time_constant"), 1e-12) << name;
    EXPECT_NEAR(curves.kshape_active, value("KshapeActive"), 1e-12) << name;
    EXPECT_NEAR(curves.kshape_passive, value("KshapePassive"), 1e-12) << name;
    EXPECT_NEAR(curves.fmax_muscle_strain, value("FmaxMuscleStrain"), 1e-12) << name;
    EXPECT_NEAR(curves.fmax_tendon_strain, value("FmaxTendonStrain"), 1e-12) << name;
    EXPECT_NEAR(curves.af, value("Af"), 1e-12) << name;
    EXPECT_NEAR(curves.flen, value("Flen"), 1e-12) << name;
    // The same path points (body and location) as arm26's GeometryPath, in order.
    const std::regex pointRe(
        "<PathPoint name=\"[^\"]*\">[\\s\\S]*?<socket_parent_frame>/bodyset/([a-z_]+)</socket_parent_frame>"
        "[\\s\\S]*?<location>\\s*([-+0-9.eE]+) ([-+0-9.eE]+) ([-+0-9.eE]+)\\s*</location>");
    const auto& ours = arm26PathPoints(i);
    std::size_t n = 0;
    for (auto it = std::sregex_iterator(block.begin(), block.end(), pointRe); it != std::sregex_iterator();
         ++it, ++n) {
      ASSERT_LT(n, ours.size()) << name;
      const std::string body = (*it)[1].str();
      const int expectedBody = body == "base" ? kGround : body == "r_humerus" ? kUpperArm : kForearm;
      EXPECT_EQ(ours[n].body, expectedBody) << name << " point " << n;
      EXPECT_NEAR(ours[n].x, std::stod((*it)[2].str()), 1e-9) << name << " point " << n;
      EXPECT_NEAR(ours[n].y, std::stod((*it)[3].str()), 1e-9) << name << " point " << n;
      EXPECT_NEAR(ours[n].z, std::stod((*it)[4].str()), 1e-9) << name << " point " << n;
    }
    EXPECT_EQ(n, ours.size()) << name;
    EXPECT_EQ(ref.path(i).points.size(), n) << name;
  }
}

// The wrapped path is a geodesic: its length and moment arm stay continuous where the straight
// path first touches the elbow cylinder (brachialis and triceps both cross an onset inside the
// elbow range). Steps of 1e-4 rad: the moment arm may change by at most 1e-4 m per step.
TEST(MomentArms, WrappingOnsetKeepsLengthAndMomentArmContinuous) {
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  std::array<int, kNumMuscles> onsets{};
  MuscleVector prevL, prevR;
  bool prevWrap[kNumMuscles] = {};
  for (int k = 0; k <= 22600; ++k) {
    const double el = 1e-4 * k;
    h.setJointAngles(s, posture(0, 0, 0, el, 0));
    sys.system().realize(s, SimTK::Stage::Position);
    const MuscleVector L = h.calcMuscleLengths(s);
    const MuscleVector r = h.calcMomentArms(s).col(3);
    const BodyPoses X = h.getBodyPoses(s);
    for (int i = 0; i < kNumMuscles; ++i) {
      const bool w = h.model().geometry.calcPath(i, X).wrapping;
      if (k > 0) {
        EXPECT_LT(std::abs(L[i] - prevL[i]), 1e-4 * 0.06) << kMuscleNames[static_cast<std::size_t>(i)] << " " << el;
        EXPECT_LT(std::abs(r[i] - prevR[i]), 1e-4) << kMuscleNames[static_cast<std::size_t>(i)] << " " << el;
        if (w != prevWrap[i]) ++onsets[static_cast<std::size_t>(i)];
      }
      prevWrap[i] = w;
    }
    prevL = L;
    prevR = r;
  }
  EXPECT_GE(onsets[2], 1);  // brachialis
  EXPECT_GE(onsets[3], 1);  // triceps long head
}

// Over the whole joint ranges (a 7^4 grid of the shoulder and elbow ranges, pronation at 0), every
// muscle's normalised fibre length stays within 0.05-1.45 l0: long enough to pull, and passive
// forces of at most ~0.35 F0 at the extremes of the range, as with a real joint's end-of-range
// stiffness (before the recalibration, BICshort and TRIlong reached 1.69 and 1.78 l0).
TEST(Arm26, FibreLengthsStayWithinPhysiologicalRangeOverTheJointRanges) {
  for (const char* subject : {"male50", "female05", "male95"}) {
    const HumanParams p = makeSubject(subject);
    HumanOnlySystem sys(p);
    const HumanHandles& h = sys.handles();
    SimTK::State s = sys.makeState();
    MuscleVector lo = MuscleVector::Constant(1e9), hi = MuscleVector::Zero();
    const int n = 7;
    for (int a = 0; a < n * n * n * n; ++a) {
      exo::Vector5 q = exo::Vector5::Zero();
      for (int j = 0, r = a; j < 4; ++j, r /= n) {
        const JointParams& jp = p.joints[static_cast<std::size_t>(j)];
        q[j] = jp.lower + (jp.upper - jp.lower) * (r % n) / (n - 1.0);
      }
      h.setJointAngles(s, q);
      sys.system().realize(s, SimTK::Stage::Velocity);
      const auto k = h.calcMuscleKinematics(s);
      for (int i = 0; i < kNumMuscles; ++i) {
        lo[i] = std::min(lo[i], k[static_cast<std::size_t>(i)].norm_fiber_length);
        hi[i] = std::max(hi[i], k[static_cast<std::size_t>(i)].norm_fiber_length);
      }
    }
    for (int i = 0; i < kNumMuscles; ++i) {
      EXPECT_GT(lo[i], 0.05) << subject << " " << kMuscleNames[static_cast<std::size_t>(i)];
      EXPECT_LT(hi[i], 1.45) << subject << " " << kMuscleNames[static_cast<std::size_t>(i)];
    }
  }
}
