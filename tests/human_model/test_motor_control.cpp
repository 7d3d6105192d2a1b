// Static optimisation, intended motions and the motor controller.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "human_model/motor_control.h"
#include "human_model/static_optimization.h"

using namespace exo::human;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

exo::Vector5 v5(double a, double b, double c, double d, double e) {
  exo::Vector5 q;
  q << a, b, c, d, e;
  return q;
}

// Static-optimisation input of the subject at a posture, built from the Simbody model.
StaticOptimizationInput inputAt(const HumanParams& p, const exo::Vector5& q) {
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  h.setJointAngles(s, q);
  sys.system().realize(s, SimTK::Stage::Velocity);
  StaticOptimizationInput in;
  in.moment_arms = h.calcMomentArms(s);
  const auto k = h.calcMuscleKinematics(s);
  for (int i = 0; i < kNumMuscles; ++i) in.active_factor[i] = k[static_cast<std::size_t>(i)].active_factor;
  in.max_torque = h.model().max_torque;
  in.reserve_max_torque = p.reserve_max_torque;
  return in;
}

MatrixXd actuatorMatrix(const StaticOptimizationInput& in) {
  MatrixXd A = MatrixXd::Zero(5, kNumMuscles + kNumTorqueActuators);
  for (int i = 0; i < kNumMuscles; ++i) A.col(i) = in.moment_arms.row(i).transpose() * in.active_factor[i];
  for (int k = 0; k < kNumTorqueActuators; ++k)
    A(kTorqueActuatorDofs[static_cast<std::size_t>(k)], kNumMuscles + k) = in.max_torque[k];
  return A;
}

// Independent solver for min |x|^2 s.t. A x = b, lo <= x <= hi: augmented Lagrangian with an
// accelerated projected-gradient (FISTA) inner loop. Slow but simple.
VectorXd referenceSolve(const MatrixXd& A, const VectorXd& b, const VectorXd& lo, const VectorXd& hi) {
  const int n = static_cast<int>(A.cols());
  const double rho = 300.0 / A.squaredNorm();
  VectorXd x = VectorXd::Zero(n), lambda = VectorXd::Zero(A.rows());
  const double L = 2.0 + rho * (A.transpose() * A).eigenvalues().real().maxCoeff();
  for (int outer = 0; outer < 400; ++outer) {
    VectorXd y = x, xPrev = x;
    double t = 1;
    for (int k = 0; k < 2000; ++k) {
      const VectorXd g = 2 * y + A.transpose() * (lambda + rho * (A * y - b));
      const VectorXd xn = (y - g / L).cwiseMax(lo).cwiseMin(hi);
      const double tn = 0.5 * (1 + std::sqrt(1 + 4 * t * t));
      y = xn + ((t - 1) / tn) * (xn - xPrev);
      xPrev = xn;
      t = tn;
    }
    x = xPrev;
    lambda += rho * (A * x - b);
  }
  return x;
}

VectorXd bounds(bool upper) {
  VectorXd v(kNumMuscles + kNumTorqueActuators);
  v.head(kNumMuscles).setConstant(upper ? 1.0 : 0.0);
  v.tail(kNumTorqueActuators).setConstant(upper ? 1.0 : -1.0);
  return v;
}

}  // namespace

TEST(StaticOptimization, ReproducesAFeasibleTorqueExactlyWithinBoundsWithoutReserves) {
  const HumanParams p = makeSubject("male50");
  const exo::Vector5 postures[] = {v5(0.3, 0.2, 0.1, 1.2, 0.2), v5(1.0, 0.5, -0.3, 0.4, 0.0),
                                   v5(0.0, 0.0, 0.0, 2.0, -0.5)};
  const exo::Vector5 torques[] = {v5(5, 3, -2, 15, 0.5), v5(-10, 8, 4, -12, -1), v5(20, -5, 1, 30, 2)};
  for (int c = 0; c < 3; ++c) {
    StaticOptimizationInput in = inputAt(p, postures[c]);
    in.torque = torques[c];
    const StaticOptimizationResult r = solveStaticOptimization(in);
    ASSERT_TRUE(r.converged);
    EXPECT_FALSE(r.reserves_used);
    EXPECT_EQ(r.reserve.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((r.actuator_torque - in.torque).cwiseAbs().maxCoeff(), 1e-8);  // [N m]
    const MatrixXd A = actuatorMatrix(in);
    VectorXd x(10);
    x << r.muscle_activation, r.torque_activation;
    EXPECT_LT((A * x - in.torque).cwiseAbs().maxCoeff(), 1e-8);  // independent of r.actuator_torque
    EXPECT_GE(x.head(kNumMuscles).minCoeff(), 0.0);
    EXPECT_LE(x.head(kNumMuscles).maxCoeff(), 1.0);
    EXPECT_GE(x.tail(kNumTorqueActuators).minCoeff(), -1.0);
    EXPECT_LE(x.tail(kNumTorqueActuators).maxCoeff(), 1.0);
    // Optimal: no better than an independent solver, and at least as good (to 1e-6 relative).
    const VectorXd ref = referenceSolve(A, in.torque, bounds(false), bounds(true));
    EXPECT_LT((A * ref - in.torque).norm(), 1e-6);
    EXPECT_NEAR(x.squaredNorm(), ref.squaredNorm(), 1e-6 * ref.squaredNorm()) << "case " << c;
  }
}

TEST(StaticOptimization, StructuredStepsFollowTheDenseKktActiveSet) {
  // solveStaticOptimization takes each active-set step in closed form through the pseudo-inverse
  // of A_F (static_optimization.cpp); solveBoxQp factorises the dense KKT matrix. The same two phases
  // through solveBoxQp must give the same activations: 400 requests at random postures of three
  // subjects, a third of them beyond what the muscles can reach, cold and warm-started.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  int infeasible = 0, denseFailed = 0;
  for (const char* name : {"male50", "female05", "stroke_moderate"}) {
    const HumanParams p = makeSubject(name);
    for (int n = 0; n < 133; ++n) {
      const exo::Vector5 q = v5(0.6 + 0.6 * u(rng), 0.4 + 0.4 * u(rng), 0.5 * u(rng), 1.2 + 0.9 * u(rng), 0.6 * u(rng));
      StaticOptimizationInput in = inputAt(p, q);
      const double size = n % 3 == 0 ? 120.0 : 15.0;
      in.torque = v5(size * u(rng), size * u(rng), 0.3 * size * u(rng), size * u(rng), 0.1 * size * u(rng));
      if (n % 2) for (int i = 0; i < 10; ++i) in.warm_start[i] = i < kNumMuscles ? 0.5 + 0.5 * u(rng) : u(rng);
      const StaticOptimizationResult r = solveStaticOptimization(in);
      ASSERT_TRUE(r.converged) << name << " request " << n << " iterations " << r.iterations;
      infeasible += r.reserves_used;
      // The dense path.
      const MatrixXd A = actuatorMatrix(in);
      const VectorXd lo = bounds(false), hi = bounds(true);
      const VectorXd start = n % 2 ? VectorXd(in.warm_start) : VectorXd::Zero(10);
      const BoxQpResult p1 = solveBoxQp(A.transpose() * A + 1e-12 * MatrixXd::Identity(10, 10), -A.transpose() * in.torque,
                                        MatrixXd(0, 10), lo, hi, start);
      const BoxQpResult p2 = solveBoxQp(2.0 * MatrixXd::Identity(10, 10), VectorXd::Zero(10), A, lo, hi, p1.x);
      if (!(p1.converged && p2.converged)) {  // the dense path cycled (seen once, phase 1): nothing to compare
        ++denseFailed;
        continue;
      }
      VectorXd x(10);
      x << r.muscle_activation, r.torque_activation;
      const double e = (x - p2.x).cwiseAbs().maxCoeff();
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-7) << name << " request " << n;
      EXPECT_LT((r.actuator_torque - A * p2.x).cwiseAbs().maxCoeff(), 1e-6) << name << " request " << n;  // [N m]
    }
  }
  std::printf("structured vs dense KKT: largest activation difference %.2e (%d of 399 requests need reserves; "
              "the dense path did not converge on %d)\n", worst, infeasible, denseFailed);
  EXPECT_GT(infeasible, 50);  // both regimes are exercised
  EXPECT_LE(denseFailed, 10);  // the dense reference cycles on a few degenerate requests (ours switches to Bland's rule)
}

TEST(StaticOptimization, UsesReservesOnlyForWhatTheMusclesCannotSupply) {
  const HumanParams p = makeSubject("male50");
  StaticOptimizationInput in = inputAt(p, v5(0, 0, 0, 1.5707963267948966, 0));
  // Elbow flexion capacity: every flexor (r > 0) fully active; the extensors off.
  double capacity = 0;
  for (int i = 0; i < kNumMuscles; ++i)
    if (in.moment_arms(i, 3) > 0) capacity += in.moment_arms(i, 3) * in.active_factor[i];
  in.torque = v5(0, 0, 0, 0.95 * capacity, 0);
  StaticOptimizationResult r = solveStaticOptimization(in);
  EXPECT_FALSE(r.reserves_used);
  EXPECT_LT((r.actuator_torque - in.torque).cwiseAbs().maxCoeff(), 1e-8);
  // 4 N m beyond capacity: flexors saturate, the elbow reserve supplies exactly the rest, and
  // the shoulder torque actuators cancel the biceps' shoulder moments (no reserve there).
  in.torque = v5(0, 0, 0, capacity + 4.0, 0);
  r = solveStaticOptimization(in);
  EXPECT_TRUE(r.reserves_used);
  EXPECT_FALSE(r.reserves_saturated);
  for (int i = 0; i < kNumMuscles; ++i) {
    if (in.moment_arms(i, 3) > 0) EXPECT_NEAR(r.muscle_activation[i], 1.0, 1e-9) << i;
    else EXPECT_NEAR(r.muscle_activation[i], 0.0, 1e-9) << i;
  }
  EXPECT_NEAR(r.reserve_torque[3], 4.0, 1e-6);
  for (int j : {0, 1, 2, 4}) EXPECT_NEAR(r.reserve_torque[j], 0.0, 1e-6) << j;
  EXPECT_LT((r.actuator_torque + r.reserve_torque - in.torque).cwiseAbs().maxCoeff(), 1e-8);
  // Pronation beyond its torque actuator (8 N m; no arm26 muscle crosses it): the reserve
  // takes exactly the 4 N m the actuator cannot.
  in.torque = v5(0, 0, 0, 0, 12);
  r = solveStaticOptimization(in);
  EXPECT_TRUE(r.reserves_used);
  EXPECT_NEAR(r.torque_activation[3], 1.0, 1e-12);
  EXPECT_NEAR(r.reserve_torque[4], 4.0, 1e-9);
  for (int j : {0, 1, 2, 3}) EXPECT_NEAR(r.reserve_torque[j], 0.0, 1e-9) << j;
  // Far beyond even the reserves: commands clamp to [-1, 1] and saturation is reported.
  in.torque = v5(0, 0, 0, capacity + 50.0, 0);
  r = solveStaticOptimization(in);
  EXPECT_TRUE(r.reserves_saturated);
  EXPECT_LE(r.reserve.cwiseAbs().maxCoeff(), 1.0);
}

TEST(IntendedMotion, MinJerkReachAndSinusoidHaveConsistentDerivatives) {
  const exo::Vector5 a = v5(0.1, 0.2, 0.0, 0.5, 0.0), b = v5(0.8, 0.4, -0.3, 1.5, 0.6);
  IntendedMotion m(a);
  m.hold(0.2).reach(b, 0.8).sinusoid(3, 0.2, 1.5, 1.0);
  EXPECT_DOUBLE_EQ(m.duration(), 2.0);
  EXPECT_LT((m.evaluate(0.1).q - a).norm(), 1e-15);
  // Min-jerk: starts and ends at rest; midpoint is half-way (s(0.5) = 0.5).
  EXPECT_LT((m.evaluate(0.2).q - a).norm(), 1e-12);
  EXPECT_LT(m.evaluate(0.2).qd.norm(), 1e-12);
  EXPECT_LT((m.evaluate(0.6).q - 0.5 * (a + b)).norm(), 1e-12);
  EXPECT_LT((m.evaluate(1.0 - 1e-12).q - b).norm(), 1e-9);
  EXPECT_LT(m.evaluate(1.0 - 1e-12).qd.norm(), 1e-9);
  EXPECT_LT((m.evaluate(5.0).q - b).norm(), 1e-15);  // holds the end posture afterwards
  // Derivatives vs central differences (h = 1e-6, tolerance 1e-6).
  for (double t : {0.35, 0.6, 0.9, 1.2, 1.7}) {
    const double h = 1e-6;
    const DesiredMotion d = m.evaluate(t), dp = m.evaluate(t + h), dm = m.evaluate(t - h);
    EXPECT_LT((d.qd - (dp.q - dm.q) / (2 * h)).norm(), 1e-6) << t;
    EXPECT_LT((d.qdd - (dp.qd - dm.qd) / (2 * h)).norm(), 1e-6) << t;
  }
  EXPECT_NEAR(m.evaluate(1.0 + 1.0 / 6.0).q[3], b[3] + 0.2, 1e-12);  // quarter period: peak
}

// The feedback acts on the sensed state of one sensory delay ago; the internal model is
// evaluated at that state carried forward over the delay (the estimate of where the arm is now):
// desired torque = G(p) + M(p) (w^2 (q_d - q_s) + 2 zeta w (qd_d - qd_s)), p = q_s + d q'_s.
TEST(MotorController, FeedbackSeesTheDelayedStateAndPlansAtTheEstimatedPosture) {
  HumanParams p = makeSubject("male50");
  p.sensory_delay = 0.05;
  const exo::Vector5 q0 = v5(0.3, 0.2, 0.0, 1.0, 0.0);
  MotorController mc(p, IntendedMotion(q0).hold(10.0));
  HumanOnlySystem ref(p);
  const auto& h = ref.handles();
  SimTK::State s = ref.makeState();
  const exo::Vector5 rate = v5(0.1, -0.2, 0.05, 0.3, 0.4);  // sensed posture drifts linearly
  const double w = 2 * 3.14159265358979323846 * 1.5, zeta = 1.0;
  const Eigen::Matrix<double, 5, 5> S = v5(1, -1, 1, 1, 1).asDiagonal();  // abduction = -q1
  for (int k = 0; k <= 200; ++k) {
    ArmSensing in;
    in.time = 0.001 * k;
    in.q = q0 + rate * in.time;
    in.qd = rate;
    mc.update(in);
    if (in.time > 0.06) {
      // Independent: Simbody's mass matrix and gravity at the estimated posture, mapped to the
      // convention coordinates (the human alone has mobilities in convention order).
      const exo::Vector5 qSeen = q0 + rate * (in.time - 0.05);
      const exo::Vector5 est = qSeen + 0.05 * rate;
      EXPECT_LT((mc.lastEstimatedPosture() - est).cwiseAbs().maxCoeff(), 1e-12);
      h.setJointAngles(s, est);
      h.setJointSpeeds(s, exo::Vector5::Zero());
      ref.system().realize(s, SimTK::Stage::Dynamics);
      SimTK::Matrix Ms;
      ref.matter().calcM(s, Ms);
      Eigen::Matrix<double, 5, 5> M;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) M(i, j) = Ms(i, j);
      M = S * M * S;
      // Gravity: the generalised force of the segments' weights, J^T m g, as Simbody applies it.
      const SimTK::Vector_<SimTK::SpatialVec>& F = ref.system().getRigidBodyForces(s, SimTK::Stage::Dynamics);
      SimTK::Vector g;
      ref.matter().multiplyBySystemJacobianTranspose(s, F, g);
      exo::Vector5 hold;
      for (int i = 0; i < 5; ++i) hold[i] = -S(i, i) * g[i];  // torque that holds the weight
      const exo::Vector5 acc = w * w * (q0 - qSeen) + 2 * zeta * w * (exo::Vector5::Zero() - rate);
      const exo::Vector5 expected = hold + M * acc;
      EXPECT_LT((mc.lastDesiredTorque() - expected).cwiseAbs().maxCoeff(), 1e-9) << in.time;
    }
  }
}

namespace {

struct TrackingResult {
  double maxError{0};
  double finalError{0};
  double maxReserve{0};
};

// Human alone: Simbody plant + motor controller at 1 kHz, zero-order hold, RK-Merson.
TrackingResult track(const HumanParams& p, const IntendedMotion& motion, double T) {
  HumanOnlySystem plant(p);
  const auto& h = plant.handles();
  MotorController mc(p, motion);
  SimTK::State s = plant.makeState();
  h.setJointAngles(s, motion.evaluate(0).q);
  plant.system().realize(s, SimTK::Stage::Velocity);
  // Start in equilibrium: activations that hold the initial posture.
  const StaticOptimizationResult eq = mc.holdingSolution(motion.evaluate(0).q);
  h.setMuscleActivations(s, eq.muscle_activation);
  h.setTorqueActivations(s, eq.torque_activation);
  SimTK::RungeKuttaMersonIntegrator integ(plant.system());
  integ.setAccuracy(1e-5);
  SimTK::TimeStepper ts(plant.system(), integ);
  TrackingResult out;
  const double dt = 0.001;
  for (int k = 0; k * dt < T; ++k) {
    ArmSensing in{s.getTime(), h.getJointAngles(s), h.getJointSpeeds(s), h.getMuscleActivations(s),
                  h.getTorqueActivations(s)};
    const HumanControls c = mc.update(in);
    h.setControls(s, c);
    out.maxReserve = std::max(out.maxReserve, mc.lastSolution().reserve_torque.cwiseAbs().maxCoeff());
    ts.initialize(s);
    const double tEnd = (k + 1) * dt;
    while (ts.getState().getTime() < tEnd - 1e-12) ts.stepTo(tEnd);
    s = ts.getState();
    const double e = (h.getJointAngles(s) - motion.evaluate(s.getTime()).q).cwiseAbs().maxCoeff();
    out.maxError = std::max(out.maxError, e);
    out.finalError = e;
  }
  return out;
}

}  // namespace

// Human-alone closed loop (the world issue owns the exo + human loop): with the internal model
// equal to the plant, holding a posture against gravity stays within 0.2 deg, and a 0.6 s
// min-jerk elbow reach stays within 1 deg of its plan, without reserves (posture holding over
// the whole workspace: test_posture.cpp; movements: test_movement.cpp).
TEST(MotorController, HumanAloneHoldsAPostureAndTracksAMinJerkReach) {
  const HumanParams p = makeSubject("male50");
  const exo::Vector5 q0 = v5(0.5, 0.3, 0.0, 1.2, 0.0);
  const TrackingResult hold = track(p, IntendedMotion(q0).hold(0.4), 0.4);
  EXPECT_LT(hold.maxError, 0.2 * 3.14159265358979323846 / 180);
  EXPECT_LT(hold.maxReserve, 1e-6);
  IntendedMotion reach(q0);
  reach.reach(v5(0.5, 0.3, 0.0, 0.6, 0.0), 0.6).hold(0.2);
  const TrackingResult r = track(p, reach, 0.8);
  EXPECT_LT(r.finalError, 0.2 * 3.14159265358979323846 / 180);
  EXPECT_LT(r.maxError, 1.0 * 3.14159265358979323846 / 180);
}

TEST(MotorController, TremorIsBandLimitedNoiseOfTheRequestedRmsAndReproducible) {
  HumanParams p = makeSubject("male50");
  p.tremor.enabled = true;
  p.tremor.amplitude = v5(0.5, 0.5, 0.3, 0.4, 0.1);
  const exo::Vector5 q0 = v5(0.3, 0.2, 0.0, 1.0, 0.0);
  MotorController a(p, IntendedMotion(q0).hold(100)), b(p, IntendedMotion(q0).hold(100));
  exo::Vector5 sum2 = exo::Vector5::Zero();
  double lag1 = 0, var0 = 0, prev = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    ArmSensing in{0.001 * k, q0, exo::Vector5::Zero(), MuscleVector::Zero(), TorqueActuatorVector::Zero()};
    a.update(in);
    b.update(in);
    ASSERT_EQ(a.lastTremorTorque(), b.lastTremorTorque());  // same seed, same noise
    const exo::Vector5 x = a.lastTremorTorque();
    sum2 += x.cwiseProduct(x);
    lag1 += x[3] * prev;
    var0 += x[3] * x[3];
    prev = x[3];
  }
  const exo::Vector5 rms = (sum2 / n).cwiseSqrt();
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(rms[j], p.tremor.amplitude[j], 0.15 * p.tremor.amplitude[j]) << j;
  // Band-limited around 6 Hz at 1 kHz: consecutive samples are strongly correlated
  // (white noise would give ~0).
  EXPECT_GT(lag1 / var0, 0.9);
}

TEST(MotorController, StretchReflexExcitesMusclesThatAreStretchedFast) {
  HumanParams p = makeSubject("male50");
  const exo::Vector5 q0 = v5(0.0, 0.0, 0.0, 1.2, 0.0);
  auto bicepsExcitation = [&](bool reflex) {
    HumanParams s = p;
    s.reflex.enabled = reflex;
    s.feedback.natural_frequency.setZero();  // feedback off: only the reflex reacts
    MotorController mc(s, IntendedMotion(q0).hold(10));
    HumanControls c;
    for (int k = 0; k <= 100; ++k) {  // elbow extending at 3 rad/s: flexors lengthen
      ArmSensing in{0.001 * k, q0, v5(0, 0, 0, -3.0, 0), MuscleVector::Zero(),
                    TorqueActuatorVector::Zero()};
      c = mc.update(in);
    }
    return c.muscle_excitation;
  };
  const MuscleVector off = bicepsExcitation(false), on = bicepsExcitation(true);
  for (int i : {0, 1, 2}) EXPECT_GT(on[i], off[i] + 0.1) << kMuscleNames[static_cast<std::size_t>(i)];
  for (int i : {3, 4, 5}) EXPECT_NEAR(on[i], off[i], 1e-12) << kMuscleNames[static_cast<std::size_t>(i)];
}

namespace exo::human {
namespace {

// A warm start changes the path of the active-set QP, not its optimum: random postures and
// torques (feasible and not), warm-started from another request's solution, agree with the cold
// start; the warm start from the solution itself takes fewer iterations.
TEST(StaticOptimization, WarmStartReachesTheColdStartOptimum) {
  const HumanParams p = makeSubject("male50");
  Rng rng = makeRng(91);
  int coldIterations = 0, warmIterations = 0;
  for (int n = 0; n < 40; ++n) {
    exo::Vector5 q, tau, other;
    for (int j = 0; j < kNumJoints; ++j) {
      q[j] = sampleUniform(rng, -0.3, 0.3) + (j == 3 ? 1.2 : 0.3);
      tau[j] = sampleUniform(rng, -25, 25);
      other[j] = sampleUniform(rng, -25, 25);
    }
    StaticOptimizationInput in = inputAt(p, q);
    in.torque = other;
    const StaticOptimizationResult prev = solveStaticOptimization(in);
    in.torque = tau;
    const StaticOptimizationResult cold = solveStaticOptimization(in);
    in.warm_start << prev.muscle_activation, prev.torque_activation;
    const StaticOptimizationResult warm = solveStaticOptimization(in);
    ASSERT_TRUE(cold.converged && warm.converged);
    EXPECT_LT((warm.muscle_activation - cold.muscle_activation).cwiseAbs().maxCoeff(), 1e-9) << n;
    EXPECT_LT((warm.torque_activation - cold.torque_activation).cwiseAbs().maxCoeff(), 1e-9) << n;
    EXPECT_LT((warm.reserve - cold.reserve).cwiseAbs().maxCoeff(), 1e-9) << n;
    in.warm_start << cold.muscle_activation, cold.torque_activation;
    coldIterations += cold.iterations;
    warmIterations += solveStaticOptimization(in).iterations;
  }
  std::printf("QP iterations over 40 requests: cold %d, warm-started at the optimum %d\n", coldIterations,
              warmIterations);
  EXPECT_LT(warmIterations, coldIterations);
}

}  // namespace
}  // namespace exo::human
