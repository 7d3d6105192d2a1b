// The world as a whole: energy, integrator agreement, and the human in the loop.
#include <gtest/gtest.h>

#include "control/registry.h"
#include "human_model/motor_control.h"
#include "world_test_util.h"

namespace exo::coupling {
namespace {

using test::alignedWorld;

/// Gravity and undamped cuff springs on; every dissipative or non-conservative element off.
/// `cuffs`: 0 linear, 1 exponential, 2 linear with 2 mm of free play.
WorldParams conservativeWorld(int cuffs = 0) {
  WorldParams p = alignedWorld(test::neutralPosture());
  p.exo.friction = false;
  p.exo.jointStops = false;
  p.exo.actuatorDynamics = false;
  for (auto& j : p.human.joints) j.stiffness = j.damping = j.limit_stiffness = j.limit_damping = 0.0;
  for (auto& m : p.human.muscles) m.max_isometric_force = 1e-9;  // muscles (passive too) off
  for (auto& s : p.straps) s.damping.setZero(), s.rotationalDamping = 0.0;
  p.integrator.accuracy = 1e-9;
  for (auto& st : p.straps) {
    st.model = cuffs == 1 ? StrapModel::kExponential : StrapModel::kLinear;
    if (cuffs == 2) st.freePlay = 0.002;
  }
  return p;
}

TEST(World, TotalEnergyIsConservedWithDampingAndControlOff) {
  // Both cuff models (the exponential one with its potential k x0^2 (e^(d/x0) - 1 - d/x0), the
  // linear one with free play too): the straps' potential is what their forces derive from.
  for (int variant = 0; variant < 3; ++variant) {
    const WorldParams p = conservativeWorld(variant);
    World w(p);
    Vector5 qh = test::neutralPosture(), vh;
    qh[3] += 0.05;  // the human starts displaced: the cuffs are loaded
    vh << 0.3, -0.2, 0.4, -0.5, 0.6;
    w.reset(test::neutralPosture(), Vector5::Zero(), qh, vh);
    const double e0 = w.calcEnergy();
    double peakKe = 0, drift = 0;
    for (int k = 0; k < 2000; ++k) {
      ASSERT_EQ(w.step(), StepStatus::kOk) << w.statusMessage();
      peakKe = std::max(peakKe, w.calcKineticEnergy());
      drift = std::max(drift, std::abs(w.calcEnergy() - e0));
    }
    std::printf("straps variant %d: energy drift %.3e J, peak kinetic energy %.4f J\n", variant, drift, peakKe);
    EXPECT_GT(peakKe, 0.01) << variant;
    EXPECT_LT(drift, 2e-7 * peakKe) << variant;  // measured drift <= 1.4e-7 J for peaks of ~10 J
  }
}

TEST(World, AnUndeflectedStrapStoresNoEnergyWhateverItsModel) {
  // The aligned world at rest: every cuff model's potential is zero at zero deflection, so the
  // total energy is the same (gravity alone) for linear, exponential and free-play cuffs.
  std::array<double, 3> e{};
  for (int variant = 0; variant < 3; ++variant) {
    const WorldParams p = conservativeWorld(variant);
    World w(p);
    w.reset(test::neutralPosture(), Vector5::Zero());
    e[static_cast<std::size_t>(variant)] = w.calcEnergy();
  }
  EXPECT_NEAR(e[1], e[0], 1e-12);
  EXPECT_NEAR(e[2], e[0], 1e-12);
}

/// 2 s of the default world, human holding the neutral posture under the paper's scenario-1
/// disturbance on the hand with its steps moved from 2 s and 1 s to 1 s and 0.5 s (stepping at
/// 2 s, the x component would never act in a 2 s run), exo under itsmc; returns exo and human q
/// at the end.
std::pair<Vector5, Vector5> runCoSim(IntegratorKind kind, double accuracy, double T = 2.0) {
  WorldParams p = alignedWorld(test::neutralPosture());
  p.integrator.kind = kind;
  p.integrator.accuracy = accuracy;
  p.loads.push_back(resolveLoadSite(p.exo, "human_hand", Vector3(0, -0.08, 0)));
  World w(p);
  const int hand = 0;
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  human::MotorController human(p.human, human::IntendedMotion(test::neutralPosture()).hold(T));
  w.reset(test::neutralPosture(), Vector5::Zero());
  const int steps = static_cast<int>(std::lround(T / p.controlPeriod));
  for (int k = 0; k < steps; ++k) {
    const double t = w.time();
    const Observation obs = w.observe();
    w.setExoCommand(ctrl->controller().update(obs));
    w.setHumanControls(human.update({t, w.humanQ(), w.humanQDot(), w.human().getMuscleActivations(w.state()),
                                     w.human().getTorqueActivations(w.state())}));
    w.setExternalForce(hand, Vector3(std::sin(t) * (t >= 1), 0.1 * std::cos(t) * (t >= 0.5), 0.2 * std::sin(t)));
    const StepStatus st = w.step();
    if (st != StepStatus::kOk) {
      ADD_FAILURE() << toString(kind) << ": " << w.statusMessage();
      break;
    }
  }
  return {w.exoQ(), w.humanQ()};
}

// The bounds are about 10x each scheme's measured error. Within a 1 ms period the step is
// capped by the period, so the Simbody schemes' errors hardly move with the accuracy (rk-merson
// 7e-10 rad at 1e-5, 1.3e-9 at 9e-3): what the bounds tell apart is the method and its order.
TEST(World, EveryIntegratorAgreesWithATightReferenceSundialsAndSimbodyAlike) {
  const auto ref = runCoSim(IntegratorKind::kRungeKuttaMerson, 1e-9);
  struct Case {
    IntegratorKind kind;
    double accuracy, tolerance;  // tolerance on max |q - q_ref| [rad] after 2 s
  };
  for (const Case c : {Case{IntegratorKind::kRungeKuttaMerson, 1e-5, 1e-8},     // measured 7.3e-10
                       Case{IntegratorKind::kRungeKutta3, 1e-5, 1.5e-6},        // 1.2e-7
                       Case{IntegratorKind::kRungeKuttaFeldberg, 1e-5, 3e-8},   // 2.9e-9
                       Case{IntegratorKind::kVerlet, 1e-5, 2.5e-5},             // 2.2e-6
                       Case{IntegratorKind::kSemiExplicitEuler2, 1e-5, 6e-5},   // 5.6e-6
                       // SUNDIALS in the same process as Simbody (docs/architecture.md "Facts about the dependencies").
                       Case{IntegratorKind::kCvodeBdf, 1e-6, 3e-6},             // 2.7e-7
                       Case{IntegratorKind::kCvodeAdams, 1e-6, 1e-6},           // 7.6e-8
                       Case{IntegratorKind::kArkodeErk, 1e-6, 3e-9},            // 2.9e-10
                       // Fixed step, one per period, order 2.
                       Case{IntegratorKind::kHeun, 1e-3, 6e-6},                 // 6.0e-7
                       Case{IntegratorKind::kMidpoint, 1e-3, 6e-6},             // 6.0e-7
                       Case{IntegratorKind::kArkodeHeun, 1e-3, 6e-6}}) {        // 5.7e-7
    const auto r = runCoSim(c.kind, c.accuracy);
    const double err = std::max((r.first - ref.first).cwiseAbs().maxCoeff(),
                                (r.second - ref.second).cwiseAbs().maxCoeff());
    std::printf("%-22s accuracy %.0e: max |q - q_ref| = %.2e rad\n", toString(c.kind), c.accuracy, err);
    EXPECT_LT(err, c.tolerance) << toString(c.kind);
  }
}

/// The one-step-per-period schemes on the conservative world (cuff springs, gravity, a displaced
/// and moving human), their error control relaxed so that no period is split: exactly one step
/// and two dynamics evaluations per period, and second order: the error after 0.3 s against a
/// tight RK-Merson reference falls by ~4 when the period halves.
TEST(World, OneStepSchemesTakeTwoEvaluationsPerPeriodAndAreSecondOrder) {
  Vector5 qh = test::neutralPosture(), vh;
  qh[3] += 0.05;
  vh << 0.3, -0.2, 0.4, -0.5, 0.6;
  auto finalState = [&](IntegratorKind kind, double accuracy, double period) {
    WorldParams p = conservativeWorld();
    p.integrator = {kind, accuracy, std::nullopt};
    p.controlPeriod = period;
    World w(p);
    w.reset(test::neutralPosture(), Vector5::Zero(), qh, vh);
    const std::uint64_t s0 = w.integratorSteps(), e0 = w.integratorEvaluations();
    const long n = std::lround(0.3 / period);
    for (long k = 0; k < n; ++k) EXPECT_EQ(w.step(), StepStatus::kOk) << w.statusMessage();
    if (kind != IntegratorKind::kRungeKuttaMerson) {
      EXPECT_EQ(w.integratorSteps() - s0, static_cast<std::uint64_t>(n)) << toString(kind);
      EXPECT_EQ(w.integratorEvaluations() - e0, static_cast<std::uint64_t>(2 * n)) << toString(kind);
    }
    Eigen::Matrix<double, 10, 1> x;  // head/tail, not <<: GCC 12 -march=native warns on that (-Warray-bounds)
    x.head<5>() = w.exoQ();
    x.tail<5>() = w.humanQ();
    return x;
  };
  const auto ref = finalState(IntegratorKind::kRungeKuttaMerson, 1e-10, 0.002);
  for (IntegratorKind kind : {IntegratorKind::kHeun, IntegratorKind::kMidpoint, IntegratorKind::kArkodeHeun}) {
    const double e2 = (finalState(kind, 0.9, 0.002) - ref).cwiseAbs().maxCoeff();
    const double e1 = (finalState(kind, 0.9, 0.001) - ref).cwiseAbs().maxCoeff();
    std::printf("%-12s error after 0.3 s: %.3e rad (2 ms), %.3e rad (1 ms), ratio %.2f\n", toString(kind), e2, e1, e2 / e1);
    EXPECT_GT(e2 / e1, 3.0) << toString(kind);
    EXPECT_LT(e2 / e1, 5.5) << toString(kind);
    EXPECT_GT(e1, 1e-12) << toString(kind);  // above the reference's own error
  }
}

/// A stiff episode: the human's pronation starts beyond its range with a strong limit damping
/// (c / I far above 2 / h, where one explicit step per period is unstable). Heun and midpoint
/// split those periods (more steps than periods) and stay with a tight RK-Merson reference; the
/// error control is what keeps them stable.
TEST(World, OneStepSchemesSplitThePeriodsWhereTheArmIsStiff) {
  auto run = [&](IntegratorKind kind, double accuracy, std::uint64_t* steps) {
    WorldParams p = alignedWorld(test::neutralPosture());
    p.withExo = false;
    p.integrator = {kind, accuracy, std::nullopt};
    human::JointParams& j = p.human.joints[4];
    j.limit_damping = 50.0;  // c / I ~ 1e5 1/s for the hand about its long axis
    World w(p);
    Vector5 q = test::neutralPosture(), qd = Vector5::Zero();
    q[4] = j.upper + 0.05;
    qd[4] = 2.0;
    w.reset(q, qd);
    const std::uint64_t s0 = w.integratorSteps();
    for (int k = 0; k < 200; ++k) EXPECT_EQ(w.step(), StepStatus::kOk) << toString(kind) << ": " << w.statusMessage();
    if (steps) *steps = w.integratorSteps() - s0;
    return w.humanQ();
  };
  const Vector5 ref = run(IntegratorKind::kRungeKuttaMerson, 1e-9, nullptr);
  for (IntegratorKind kind : {IntegratorKind::kHeun, IntegratorKind::kMidpoint}) {
    std::uint64_t steps = 0;
    const double err = (run(kind, 1e-3, &steps) - ref).cwiseAbs().maxCoeff();
    std::printf("%-10s %llu steps in 200 periods, max |q - q_ref| = %.2e rad\n", toString(kind),
                static_cast<unsigned long long>(steps), err);
    EXPECT_GT(steps, 200u) << toString(kind);
    EXPECT_LT(err, 1e-4) << toString(kind);
  }
}

struct ReachResult {
  double rmsError{0};     ///< human elbow tracking RMS [rad]
  double rmsCuff{0};      ///< RMS of the summed cuff force magnitudes [N]
  double minActivation{1}, maxActivation{0};
};

/// The human reaches 60 deg with the elbow in 1 s (min-jerk), then holds 0.5 s.
ReachResult reach(const std::string& exoController, bool withExo, const control::ParamValues& params = {}) {
  Vector5 start = test::neutralPosture();
  start[3] = 0.6;
  Vector5 target = start;
  target[3] += M_PI / 3;
  WorldParams p = alignedWorld(start);
  p.withExo = withExo;
  World w(p);
  std::unique_ptr<control::ControllerStack> ctrl;
  if (withExo) ctrl = control::buildController({exoController, params, {}}, p.exo, p.controlPeriod, 0.01);
  human::IntendedMotion motion(start);
  motion.reach(target, 1.0).hold(0.5);
  human::MotorController human(p.human, motion);
  w.reset(start, Vector5::Zero());
  ReachResult r;
  double se = 0, sf = 0;
  const int steps = 1500;
  for (int k = 0; k < steps; ++k) {
    const double t = w.time();
    if (withExo) w.setExoCommand(ctrl->controller().update(w.observe()));
    w.setHumanControls(human.update({t, w.humanQ(), w.humanQDot(), w.human().getMuscleActivations(w.state()),
                                     w.human().getTorqueActivations(w.state())}));
    EXPECT_EQ(w.step(), StepStatus::kOk) << w.statusMessage();
    const double e = w.humanQ()[3] - motion.evaluate(w.time()).q[3];
    se += e * e;
    if (withExo) {
      double f = 0;
      for (const auto& c : w.truth().cuffs) f += c.force_G.norm();
      sf += f * f;
    }
    const auto a = w.human().getMuscleActivations(w.state());
    r.minActivation = std::min(r.minActivation, a.minCoeff());
    r.maxActivation = std::max(r.maxActivation, a.maxCoeff());
  }
  r.rmsError = std::sqrt(se / steps);
  r.rmsCuff = std::sqrt(sf / steps);
  return r;
}

TEST(World, HumanAloneTracksAMinJerkElbowReachWithin2Degrees) {
  const ReachResult r = reach("none", false);
  std::printf("human alone: RMS elbow error %.3f deg, activations in [%.3f, %.3f]\n",
              r.rmsError * 180 / M_PI, r.minActivation, r.maxActivation);
  EXPECT_LT(r.rmsError, 2.0 * M_PI / 180);
  EXPECT_GE(r.minActivation, 0.0);
  EXPECT_LE(r.maxActivation, 1.0);
}

TEST(World, UnpoweredExoLoadsTheCuffsMoreThanAGravityCompensatingOne) {
  const ReachResult none = reach("none", true), gravity = reach("gravity", true),
                    friction = reach("gravity", true, {{"friction_compensation", {1.0}}}),
                    alone = reach("none", false);
  std::printf("RMS cuff force: unpowered %.2f N, gravity %.2f N, gravity + friction %.2f N; RMS elbow error: "
              "alone %.3f, gravity + friction %.3f, gravity %.3f, unpowered %.3f deg\n",
              none.rmsCuff, gravity.rmsCuff, friction.rmsCuff, alone.rmsError * 180 / M_PI,
              friction.rmsError * 180 / M_PI, gravity.rmsError * 180 / M_PI, none.rmsError * 180 / M_PI);
  EXPECT_GT(none.rmsCuff, 2.0 * gravity.rmsCuff);
  EXPECT_LT(alone.rmsError, none.rmsError);
  // The human pushes the exo's harmonic-drive friction (1.0 / 0.6 N m Coulomb) through the cuffs
  // unless the exo compensates it: with gravity compensation alone the reach is tracked worse than
  // alone but far better than unpowered; feeding the (here exact) friction forward as well brings
  // cuff force and tracking back near the human alone.
  EXPECT_LT(gravity.rmsError, none.rmsError);
  EXPECT_LT(friction.rmsCuff, gravity.rmsCuff);
  EXPECT_LT(friction.rmsError, gravity.rmsError);
}

}  // namespace
}  // namespace exo::coupling

namespace exo::coupling {
namespace {

TEST(World, SameInputsGiveBitIdenticalRuns) {
  const auto a = runCoSim(IntegratorKind::kRungeKuttaMerson, 1e-5, 0.5);
  const auto b = runCoSim(IntegratorKind::kRungeKuttaMerson, 1e-5, 0.5);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
}

TEST(World, HumanAloneHoldsAPostureUnderGravity) {
  const Vector5 q0 = test::neutralPosture();
  WorldParams p = alignedWorld(q0);
  p.withExo = false;
  World w(p);
  human::MotorController human(p.human, human::IntendedMotion(q0).hold(1.0));
  const auto hold = human.holdingSolution(q0);  // muscles in equilibrium at the start
  w.reset(q0, Vector5::Zero(), std::nullopt, std::nullopt, hold.muscle_activation, hold.torque_activation);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    w.setHumanControls(human.update({w.time(), w.humanQ(), w.humanQDot(), w.human().getMuscleActivations(w.state()),
                                     w.human().getTorqueActivations(w.state())}));
    ASSERT_EQ(w.step(), StepStatus::kOk) << w.statusMessage();
    worst = std::max(worst, (w.humanQ() - q0).cwiseAbs().maxCoeff());
  }
  std::printf("human alone, 1 s hold from equilibrium: max joint deviation %.2e rad\n", worst);
  EXPECT_LT(worst, 1e-13);  // measured 3.5e-16 rad: the equilibrium is exact up to round-off
  // From zero activations the arm first sags under gravity (peak at 0.07 s), then the feedback
  // brings it back: the deviation over the last 0.5 s is a small fraction of the sag.
  w.reset(q0, Vector5::Zero());
  human.reset();
  double sag = 0, late = 0;  // max deviation over the whole run, over t in (1, 1.5] s [rad]
  for (int k = 0; k < 1500; ++k) {
    w.setHumanControls(human.update({w.time(), w.humanQ(), w.humanQDot(), w.human().getMuscleActivations(w.state()),
                                     w.human().getTorqueActivations(w.state())}));
    ASSERT_EQ(w.step(), StepStatus::kOk) << w.statusMessage();
    const double d = (w.humanQ() - q0).cwiseAbs().maxCoeff();
    sag = std::max(sag, d);
    if (w.time() > 1.0 + 1e-9) late = std::max(late, d);
  }
  std::printf("from zero activation: max sag %.3e rad, max deviation over the last 0.5 s %.3e rad\n", sag, late);
  EXPECT_GT(sag, 1e-3);  // measured 2.3e-3 rad (0.134 deg)
  EXPECT_LT(late, 3e-6);  // measured 2.7e-7 rad
}

}  // namespace
}  // namespace exo::coupling

namespace exo::coupling {
namespace {

// Issue 17, bounded runs: WorldParams::maxEvaluations ends a run with kEvaluationLimit once the
// integrator has made that many dynamics evaluations since reset. The reference is the same
// world without a limit: its per-period evaluation counts predict the period that is refused
// (Simbody: the check is made before each internal-step batch, so a period starting at or past
// the limit is not taken), and every state before it must be bit-identical (the limit does not
// change the numerics).
void checkLimitAgainstUnlimitedRun(IntegratorKind kind, double accuracy, std::uint64_t limit) {
  WorldParams p = test::alignedWorld(test::neutralPosture());
  p.integrator = {kind, accuracy, std::nullopt};
  World free(p);
  p.maxEvaluations = limit;
  World bounded(p);
  free.reset(test::neutralPosture(), Vector5::Zero());
  bounded.reset(test::neutralPosture(), Vector5::Zero());
  const std::uint64_t e0 = free.integratorEvaluations();
  ASSERT_EQ(bounded.integratorEvaluations(), e0);
  for (int k = 0; k < 200; ++k) {
    const std::uint64_t before = free.integratorEvaluations() - e0;
    const StepStatus sf = free.step();
    ASSERT_EQ(sf, StepStatus::kOk) << k;
    const StepStatus sb = bounded.step();
    if (kind == IntegratorKind::kRungeKuttaMerson && before >= limit) {
      // Refused before any step of this period: time and state stay at the period start.
      ASSERT_EQ(sb, StepStatus::kEvaluationLimit) << "period " << k;
      EXPECT_NEAR(bounded.time(), k * p.controlPeriod, 1e-12);
      EXPECT_NE(bounded.statusMessage().find("dynamics evaluation limit"), std::string::npos);
      return;
    }
    if (sb == StepStatus::kEvaluationLimit) {
      // SUNDIALS: the right-hand side refuses the evaluation that would pass the limit, inside
      // the period whose evaluations cross it.
      EXPECT_LT(before, limit);
      EXPECT_GT(free.integratorEvaluations() - e0, limit) << "period " << k;
      EXPECT_EQ(bounded.integratorEvaluations() - e0, limit);
      return;
    }
    ASSERT_EQ(sb, StepStatus::kOk) << k;
    ASSERT_EQ(bounded.exoQ(), free.exoQ()) << k;  // bitwise
    ASSERT_EQ(bounded.humanQ(), free.humanQ()) << k;
  }
  ADD_FAILURE() << "the limit " << limit << " was never reached";
}

TEST(World, EvaluationLimitEndsTheRunWithAStatusAtThePredictedPeriod) {
  checkLimitAgainstUnlimitedRun(IntegratorKind::kRungeKuttaMerson, 1e-5, 123);
  checkLimitAgainstUnlimitedRun(IntegratorKind::kCvodeAdams, 1e-6, 400);
  // The recursive engine's midpoint (2 evaluations per period): an odd limit falls inside a
  // period, after its first evaluation, as for SUNDIALS.
  checkLimitAgainstUnlimitedRun(IntegratorKind::kMidpoint, 1e-3, 123);
}

TEST(World, WithoutALimitReachedTheRunIsUnchanged) {
  // A limit far above what 50 periods use changes nothing, bit for bit.
  WorldParams p = test::alignedWorld(test::neutralPosture());
  World free(p);
  p.maxEvaluations = 1000000;
  World bounded(p);
  free.reset(test::neutralPosture(), Vector5::Zero());
  bounded.reset(test::neutralPosture(), Vector5::Zero());
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(free.step(), StepStatus::kOk);
    ASSERT_EQ(bounded.step(), StepStatus::kOk);
  }
  EXPECT_EQ(bounded.exoQDot(), free.exoQDot());
  EXPECT_EQ(bounded.integratorEvaluations(), free.integratorEvaluations());
}

}  // namespace
}  // namespace exo::coupling
