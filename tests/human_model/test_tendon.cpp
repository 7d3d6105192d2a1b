// Compliant tendons (HumanParams::tendon = kCompliant; muscle_model.h): Thelen's (2003) tendon
// curve, the fibre-tendon equilibrium against an independent integration of the same muscle's
// fibre-length ODE, the rigid limit, static optimisation's plan against the forces the plant
// then makes, the posture grid held with compliant tendons, and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "human_model/arm_dynamics.h"
#include "human_model/muscle_model.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "tests/human_model/human_alone.h"

using namespace exo::human;
using exo::Vector5;
using exo::human::test::kDeg;

namespace {

// The subjects of the posture grid (test_posture.cpp): three presets and the sampled subject at
// the population's longest sensory delay.
std::vector<std::pair<std::string, HumanParams>> gridSubjects() {
  HumanParams slow = PopulationSampler(5).sample(2);
  slow.sensory_delay = PopulationParams{}.sensory_delay_max;
  return {{"male50", makeSubject("male50")}, {"female05", makeSubject("female05")},
          {"male95", makeSubject("male95")}, {"sample_5_2_delay60ms", slow}};
}

HumanParams compliant(HumanParams p) {
  p.tendon = TendonModel::kCompliant;
  return p;
}

// The inverse of forceVelocity (Thelen 2003 eq. 6 at fL = 1), written from the curve's formulas,
// not from muscle_model.cpp's code: the normalised fibre velocity at which the force-velocity
// factor is fv, fv in [0, Flen).
double inverseForceVelocity(double fv, const MuscleCurveParams& c) {
  if (fv <= 1.0) return (fv - 1.0) / (1.0 + fv / c.af);  // (1 + v) / (1 - v / Af) = fv
  const double k = (2.0 + 2.0 / c.af) / (c.flen - 1.0);
  return (1.0 - fv) / (k * (fv - c.flen));                // (1 + k Flen v) / (1 + k v) = fv
}

// Thelen's compliant-tendon muscle as an ODE in the fibre length l (the formulation of OpenSim's
// Thelen2003Muscle with the fibre length as state): the tendon's force fixes the fibre's
// force-velocity factor, whose inverse gives dl/dt. Integrated by classical RK4 at a fixed fine
// step from the rigid-tendon fibre length (tendon at slack) until the fibre stops, at constant
// musculotendon length and activation a > 0: its resting point is the isometric equilibrium.
struct OdeResult {
  double fiber_length, tendon_force, time;
};
OdeResult integrateFibreOde(const MuscleParams& m, const MuscleCurveParams& c, double f0, double L, double a) {
  const double l0 = m.optimal_fiber_length, lts = m.tendon_slack_length;
  const double w = l0 * std::sin(m.pennation_at_optimal);
  auto tendonForce = [&](double l) {  // [N]
    const double x = std::sqrt(l * l - w * w);
    return f0 * tendonForceLength((L - x - lts) / lts, c);
  };
  auto rate = [&](double l) {  // dl/dt [m/s]
    const double x = std::sqrt(l * l - w * w), cosA = x / l;
    const double lam = l / l0;
    // Force along the fibre equals the tendon's over cos(alpha): a fL fV + fPE = F_T / (F0 cos).
    double fv = (tendonForce(l) / (f0 * cosA) - passiveForceLength(lam, c)) / (a * activeForceLength(lam, c));
    fv = std::clamp(fv, 0.0, c.flen - 1e-9);
    return inverseForceVelocity(fv, c) * m.max_contraction_velocity * l0;
  };
  double l = std::sqrt(w * w + (L - lts) * (L - lts));
  const double h = 2e-5;
  double t = 0;
  for (int k = 0; k < 200000; ++k) {
    const double k1 = rate(l), k2 = rate(l + 0.5 * h * k1), k3 = rate(l + 0.5 * h * k2), k4 = rate(l + h * k3);
    l += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += h;
    if (std::abs(k1) < 1e-11 * m.max_contraction_velocity * l0 && t > 0.01) break;
  }
  return {l, tendonForce(l), t};
}

}  // namespace

// Thelen's tendon curve: the strain at F0 is fmax_tendon_strain (3.3 % for arm26), to within the
// curve's own 0.06 % (F_T(e0) = 0.99939 F0); the inverse inverts it; its slope is the stiffness
// the short-range stiffness already used (tendonStiffness, an independent formula in terms of the
// force), against central differences.
TEST(CompliantTendon, StrainAtMaxIsometricForceIsThelensFmaxTendonStrain) {
  const MuscleCurveParams c;
  EXPECT_NEAR(tendonStrainAtForce(1.0, c), 0.033, 0.033 * 5e-4);
  EXPECT_NEAR(tendonForceLength(0.033, c), 1.0, 1e-3);
  EXPECT_EQ(tendonForceLength(0.0, c), 0.0);
  EXPECT_EQ(tendonForceLength(-0.01, c), 0.0);
  const MuscleParams m = arm26Muscles()[0];
  const double f0 = m.max_isometric_force;
  for (double fn = 0.002; fn < 1.6; fn *= 1.3) {
    const double e = tendonStrainAtForce(fn, c);
    EXPECT_NEAR(tendonForceLength(e, c), fn, 1e-13) << fn;
    const double h = 1e-8;
    const double slope = f0 * (tendonForceLength(e + h, c) - tendonForceLength(e - h, c)) / (2 * h) /
                         m.tendon_slack_length;  // dF/dL [N/m]
    EXPECT_NEAR(slope, tendonStiffness(m, c, f0, fn * f0), 1e-6 * slope) << fn;
  }
  // A whole muscle (BIClong, no pennation) at full activation, isometric, whose musculotendon
  // length puts the fibre at l0 once the tendon carries F0: the tendon stretches by 3.3 % of lts.
  const double L = m.optimal_fiber_length + m.tendon_slack_length * (1 + tendonStrainAtForce(1.0, c));
  const MuscleKinematics k = calcCompliantMuscleKinematics(m, c, f0, L, 0.0, 1.0);
  EXPECT_NEAR(k.norm_fiber_length, 1.0, 1e-12);
  EXPECT_NEAR(k.tendon_strain, 0.033, 0.033 * 5e-4);
  EXPECT_NEAR(k.active_factor + k.passive_force, f0, 1e-9 * f0);
}

// Over a grid of postures (10 per subject, spread over the joint ranges), the grid's four
// subjects, activations 0.02-1 and every muscle: the equilibrium solver's fibre length and tendon
// force equal the resting point of Thelen's fibre-length ODE integrated by RK4 at 20 us (a
// different formulation, the force-velocity curve inverted, and a different method) to 1e-7 l0
// and 1e-6 F0. The passive muscle (a = 0, where the ODE is singular) is checked against
// bisection on the fibre length.
TEST(CompliantTendon, EquilibriumIsTheRestingPointOfTheFibreLengthOdeOverTheWholeDomain) {
  double worstL = 0, worstF = 0, slowest = 0;
  int cases = 0, maxIterations = 0;
  for (const auto& [label, subject] : gridSubjects()) {
    const HumanParams p = compliant(subject);
    ArmDynamics arm(p);
    for (const Vector5& q : test::workspaceGrid(p, 10)) {
      arm.setConfiguration(q, Vector5::Zero());
      const MuscleVector L = arm.calcMuscleLengths();
      for (int i = 0; i < kNumMuscles; ++i) {
        const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
        const double f0 = arm.model().max_force[i];
        for (double a : {0.02, 0.1, 0.4, 1.0}) {
          const MuscleKinematics k = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], 0.0, a);
          const OdeResult ode = integrateFibreOde(m, p.curves, f0, L[i], a);
          const double F = a * k.active_factor + k.passive_force;
          EXPECT_NEAR(k.fiber_length, ode.fiber_length, 1e-7 * m.optimal_fiber_length)
              << label << " muscle " << i << " a " << a << " q " << q.transpose();
          EXPECT_NEAR(F, ode.tendon_force, 1e-6 * f0) << label << " muscle " << i << " a " << a;
          worstL = std::max(worstL, std::abs(k.fiber_length - ode.fiber_length) / m.optimal_fiber_length);
          worstF = std::max(worstF, std::abs(F - ode.tendon_force) / f0);
          slowest = std::max(slowest, ode.time);
          maxIterations = std::max(maxIterations, k.iterations);
          ++cases;
        }
        // Passive: bisection on l for F0 fPE(l) cos(alpha) = F0 f_T(e) (the tendon at slack when
        // the fibre is shorter than l0 at the slack length).
        const MuscleKinematics k0 = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], 0.0, 0.0);
        const double w = m.optimal_fiber_length * std::sin(m.pennation_at_optimal);
        auto resid = [&](double l) {
          const double x = std::sqrt(l * l - w * w);
          return tendonForceLength((L[i] - x - m.tendon_slack_length) / m.tendon_slack_length, p.curves) -
                 passiveForceLength(l / m.optimal_fiber_length, p.curves) * x / l;
        };
        double lo = std::max(w * 1.000001, 0.5 * m.optimal_fiber_length);
        double hi = std::sqrt(w * w + (L[i] - m.tendon_slack_length) * (L[i] - m.tendon_slack_length));
        if (resid(hi) >= 0) {  // no passive force at the slack length: slack tendon, rigid fibre
          EXPECT_NEAR(k0.fiber_length, hi, 1e-15) << label << " muscle " << i;
          EXPECT_EQ(k0.passive_force, 0.0);
        } else {
          for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) (resid(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
          EXPECT_NEAR(k0.fiber_length, 0.5 * (lo + hi), 1e-12) << label << " muscle " << i;
        }
      }
    }
  }
  std::printf("%d equilibria against the ODE: fibre length within %.2e l0, tendon force within %.2e F0 "
              "(the ODE rested after at most %.3f s; Newton took at most %d steps)\n",
              cases, worstL, worstF, slowest, maxIterations);
}

// As the tendon's strain at F0 goes to zero the compliant muscle becomes the rigid one: at
// e0 = 1e-7 the tendon force equals the rigid tendon's to 1e-5 F0 over postures, subjects,
// activations and lengthening or shortening speeds (the fibre is shorter by ~lts e0 only).
TEST(CompliantTendon, TendsToTheRigidTendonAsTheTendonStiffens) {
  double worst = 0;
  for (const auto& [label, subject] : gridSubjects()) {
    HumanParams p = compliant(subject);
    p.curves.fmax_tendon_strain = 1e-7;
    ArmDynamics arm(p);
    for (const Vector5& q : test::workspaceGrid(p, 10)) {
      arm.setConfiguration(q, Vector5::Zero());
      const MuscleVector L = arm.calcMuscleLengths();
      for (int i = 0; i < kNumMuscles; ++i) {
        const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
        const double f0 = arm.model().max_force[i];
        for (double v : {-0.5, 0.0, 0.3})  // [l0/s]
          for (double a : {0.0, 0.05, 0.5, 1.0}) {
            const double vm = v * m.optimal_fiber_length;
            const MuscleKinematics r = calcMuscleKinematics(m, p.curves, f0, L[i], vm);
            const MuscleKinematics k = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], vm, a);
            const double d = std::abs(a * k.active_factor + k.passive_force - (a * r.active_factor + r.passive_force));
            EXPECT_LT(d, 1e-5 * f0) << label << " muscle " << i << " a " << a << " v " << v;
            worst = std::max(worst, d / f0);
          }
      }
    }
  }
  std::printf("rigid limit (e0 = 1e-7): tendon force within %.2e F0 of the rigid tendon's\n", worst);
}

// The compliant tendon makes a real difference where it should: at full activation the tendon
// carries ~F0 and the fibre is shorter than with the rigid tendon by the tendon's stretch.
TEST(CompliantTendon, TheFibreIsShorterByTheTendonsStretch) {
  const HumanParams p = compliant(makeSubject("male50"));
  ArmDynamics arm(p);
  arm.setConfiguration((Vector5() << 0.5, 0.3, 0.0, 1.57, 0.0).finished(), Vector5::Zero());
  const MuscleVector L = arm.calcMuscleLengths();
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
    const double f0 = arm.model().max_force[i];
    const MuscleKinematics r = calcMuscleKinematics(m, p.curves, f0, L[i], 0.0);
    const MuscleKinematics k = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], 0.0, 1.0);
    const double F = k.active_factor + k.passive_force;
    // Projections on the tendon line add up to the musculotendon length.
    EXPECT_NEAR(k.fiber_length * k.cos_pennation + m.tendon_slack_length * (1 + k.tendon_strain), L[i], 1e-14);
    EXPECT_NEAR(F, f0 * tendonForceLength(k.tendon_strain, p.curves), 1e-9 * f0);
    EXPECT_GT(k.tendon_strain, 0.005) << i;
    EXPECT_LT(k.fiber_length, r.fiber_length) << i;
  }
}

// The tendon force's slope in the activation (what static optimisation linearises with) against
// central differences of the equilibrium's force, over postures, subjects, activations and speeds.
TEST(CompliantTendon, ForceActivationSlopeIsTheEquilibriumsDerivative) {
  double worst = 0;
  for (const auto& [label, subject] : gridSubjects()) {
    const HumanParams p = compliant(subject);
    ArmDynamics arm(p);
    for (const Vector5& q : test::workspaceGrid(p, 10)) {
      arm.setConfiguration(q, Vector5::Zero());
      const MuscleVector L = arm.calcMuscleLengths();
      for (int i = 0; i < kNumMuscles; ++i) {
        const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
        const double f0 = arm.model().max_force[i];
        for (double v : {-0.5, 0.0, 0.3})
          for (double a : {0.01, 0.1, 0.5, 0.9}) {
            auto force = [&](double x) {
              const MuscleKinematics k = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], v * m.optimal_fiber_length, x);
              return x * k.active_factor + k.passive_force;
            };
            const double h = 1e-5;
            const double fd = (force(a + h) - force(a - h)) / (2 * h);
            const MuscleKinematics k = calcCompliantMuscleKinematics(m, p.curves, f0, L[i], v * m.optimal_fiber_length, a);
            EXPECT_NEAR(k.force_activation_slope, fd, 1e-6 * f0) << label << " muscle " << i << " a " << a << " v " << v;
            worst = std::max(worst, std::abs(k.force_activation_slope - fd) / f0);
          }
      }
    }
  }
  std::printf("dF/da against central differences within %.2e F0\n", worst);
}

// Static optimisation with compliant tendons: the activations the motor controller plans (the
// secant iterated to its fixed point) make, through the plant's own force law at the
// fibre-tendon equilibrium (HumanHandles::calcMuscleForces on the Simbody arm), exactly the torque
// asked for: the holding torque at every posture of the grid for the four subjects, at
// co-contraction 0 and 0.5, to 1e-8 N m.
TEST(CompliantTendon, StaticOptimisationPlansTheForceTheEquilibriumMakes) {
  double worst = 0, strain = 0, activation = 0;
  for (const auto& [label, subject] : gridSubjects()) {
    const HumanParams p = compliant(subject);
    HumanOnlySystem sys(p);
    ArmDynamics arm(p);
    for (double coco : {0.0, 0.5}) {
      MotorController mc(p, IntendedMotion(Vector5::Zero()).hold(1));
      for (const Vector5& q : test::workspaceGrid(p, 20)) {
        arm.setConfiguration(q, Vector5::Zero());
        const Vector5 holding = arm.calcInverseDynamics(Vector5::Zero());
        const StaticOptimizationResult so = mc.solveForTorque(q, Vector5::Zero(), holding, coco);
        // What the muscles, torque actuators and reserves must add to the passive joints.
        const Vector5 tau = holding - arm.calcPassiveJointTorques();
        SimTK::State s = sys.makeState();
        sys.handles().setJointAngles(s, q);
        sys.handles().setMuscleActivations(s, so.muscle_activation);
        sys.system().realize(s, SimTK::Stage::Velocity);
        const MuscleVector F = sys.handles().calcMuscleForces(s);
        const MomentArmMatrix r = sys.handles().calcMomentArms(s);
        Vector5 made = r.transpose() * F + so.reserve_torque;
        for (int a = 0; a < kNumTorqueActuators; ++a)
          made[kTorqueActuatorDofs[static_cast<std::size_t>(a)]] += so.torque_activation[a] * arm.model().max_torque[a];
        EXPECT_LT((made - tau).cwiseAbs().maxCoeff(), 1e-8) << label << " C " << coco << " q " << q.transpose();
        EXPECT_LT(so.reserve_torque.cwiseAbs().maxCoeff(), 1e-9) << label << " " << q.transpose();
        worst = std::max(worst, (made - tau).cwiseAbs().maxCoeff());
        // Holding a posture loads no tendon to F0 (its strain stays below e0).
        const MuscleVector L = sys.handles().calcMuscleLengths(s);
        for (int i = 0; i < kNumMuscles; ++i) {
          const MuscleKinematics k = calcCompliantMuscleKinematics(p.muscles[static_cast<std::size_t>(i)], p.curves,
                                                                   arm.model().max_force[i], L[i], 0.0, so.muscle_activation[i]);
          EXPECT_LT(k.tendon_strain, p.curves.fmax_tendon_strain) << label << " muscle " << i;
          strain = std::max(strain, k.tendon_strain);
          activation = std::max(activation, so.muscle_activation[i]);
        }
      }
    }
  }
  std::printf("compliant tendons: planned against made torque within %.2e N m; holding, the largest tendon strain "
              "%.2f %% (largest activation %.3f)\n", worst, 100 * strain, activation);
}

// The posture grid (test_posture.cpp) with compliant tendons: each of 50 postures over the joint
// ranges, started 0.5 deg off, held within 2 deg from 0.5 s to 3 s by each of the grid's four
// subjects (one test each), without the reserves.
class CompliantPostureGrid : public ::testing::TestWithParam<int> {};

TEST_P(CompliantPostureGrid, EveryGridPostureIsHeldWithinTwoDegrees) {
  const auto [label, subject] = gridSubjects()[static_cast<std::size_t>(GetParam())];
  const HumanParams p = compliant(subject);
  const auto grid = test::workspaceGrid(p, 50);
  double worst = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    test::HumanAloneOptions o;
    for (int j = 0; j < exo::kNumJoints; ++j) o.startOffset[j] = ((i + j) % 2 ? 0.5 : -0.5) * kDeg;
    const test::HumanAloneRun r = test::runHumanAlone(p, IntendedMotion(grid[i]).hold(o.duration), o);
    EXPECT_LT(r.maxDeviation, 2.0 * kDeg) << label << " posture " << i << ": " << grid[i].transpose();
    EXPECT_LT(r.maxReserve, 1e-6) << label << " posture " << i;
    worst = std::max(worst, r.maxDeviation);
  }
  std::printf("%s, compliant tendons: largest deviation after 0.5 s %.3f deg\n", label.c_str(), worst / kDeg);
}

INSTANTIATE_TEST_SUITE_P(Subjects, CompliantPostureGrid, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return gridSubjects()[static_cast<std::size_t>(i.param)].first;
                         });

// Deterministic: the same run twice is the same bit for bit (no warm start, no hidden state in
// the equilibrium), and differs from the rigid tendon's.
TEST(CompliantTendon, RunsAreDeterministicAndDifferFromTheRigidTendon) {
  const HumanParams p = compliant(makeSubject("female05"));
  const Vector5 q0 = (Vector5() << 0.4, 0.2, 0.1, 1.2, 0.0).finished();
  const Vector5 q1 = (Vector5() << 0.9, 0.3, 0.0, 0.7, 0.2).finished();
  test::HumanAloneOptions o;
  o.duration = 1.0;
  o.sampleTime = 0.6;
  const IntendedMotion motion = IntendedMotion(q0).reach(q1, 0.5).hold(0.5);
  const test::HumanAloneRun a = test::runHumanAlone(p, motion, o), b = test::runHumanAlone(p, motion, o);
  EXPECT_EQ(a.maxDeviation, b.maxDeviation);
  EXPECT_EQ(a.rmsDeviation, b.rmsDeviation);
  EXPECT_TRUE(a.handAtSample == b.handAtSample);
  const test::HumanAloneRun r = test::runHumanAlone(makeSubject("female05"), motion, o);
  EXPECT_NE(a.rmsDeviation, r.rmsDeviation);
  EXPECT_LT(a.maxDeviation, 3 * kDeg);
}

// Subject files: `tendon: compliant` round-trips, the rigid default is not written (files of
// subjects without it stay as they were), and another value is an error naming the key.
TEST(CompliantTendon, SubjectFilesCarryTheTendonModel) {
  const HumanParams p = compliant(makeSubject("male95"));
  const std::string yaml = toYaml(p);
  EXPECT_NE(yaml.find("tendon: compliant"), std::string::npos);
  const HumanParams back = subjectFromYaml(exo::YamlView::loadString(yaml, "subject.yaml"));
  EXPECT_EQ(back.tendon, TendonModel::kCompliant);
  EXPECT_TRUE(back == p);
  EXPECT_EQ(toYaml(makeSubject("male95")).find("tendon:"), std::string::npos);
  try {
    (void)subjectFromYaml(exo::YamlView::loadString("sex: male\nbody_mass: 70\nheight: 1.7\ntendon: elastic\n", "s.yaml"));
    ADD_FAILURE() << "tendon: elastic was accepted";
  } catch (const exo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected one of: rigid, compliant"), std::string::npos) << e.what();
  }
}
