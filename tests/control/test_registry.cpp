#include <gtest/gtest.h>

#include "control/registry.h"
#include "control/safety.h"
#include "control/sliding_mode.h"
#include "exo_model/actuator_model.h"
#include "exo_model/nominal_model.h"

namespace exo::control {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, EveryControllerBuildsWithDefaultsAndGivesFiniteTorques) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  const NominalModel nominal(exo);  // independent of the stack's own copy
  Vector5 q;
  q << 0.5, 0.3, 0.0, 1.57, 0.0;
  const Vector5 G = nominal.calcGravity(q);
  for (const auto& info : controllerInfos()) {
    auto stack = buildController(ControllerConfig{info.name, {}, {}}, exo, 0.001, 0.01);
    Observation o = Observation::zeros(kNumJoints);
    o.q = q;
    o.tauInt << 0.5, -0.3, 0.1, 0.2, 0.0;
    for (int k = 0; k < 20; ++k) {
      o.t = k * 0.001;
      const Vector5 u = stack->controller().update(o);
      ASSERT_TRUE(u.allFinite()) << info.name;
      // |u| <= limit alone holds by saturation; these small errors must not saturate, and each
      // law must give what it is: none 0, gravity G^(q), and the force controllers G^(q) plus a
      // correction that moves each joint the way the human pushes (docs/architecture.md correction 4).
      for (int i = 0; i < kNumJoints; ++i) {
        const double lim = exo.actuators[static_cast<std::size_t>(i)].torqueLimit;
        EXPECT_LT(std::abs(u[i]), 0.9 * lim) << info.name << " joint " << i;
        const double corr = u[i] - G[i], e = o.tauInt[i];
        if (info.name == "none") {
          EXPECT_EQ(u[i], 0.0);
        } else if (info.name == "gravity") {
          EXPECT_NEAR(u[i], G[i], 1e-9) << i;
        } else if (e != 0) {
          EXPECT_GT(corr * e, 0.0) << info.name << " joint " << i << " step " << k;
        } else if (info.name != "passivity") {
          // The sliding-mode laws act joint by joint (no E, no correction); passivity's
          // admittance reference goes through the coupled inertia M(q), so a joint without E moves.
          EXPECT_NEAR(corr, 0.0, 1e-9) << info.name << " joint " << i << " step " << k;
        }
      }
    }
    EXPECT_EQ(stack->controller().name(), info.name);
  }
}

TEST(Registry, BadNamesKeysAndRangesNameTheKey) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  std::string msg = errorOf([&] { buildController({"pid", {}, {}}, exo, 0.001, 0.01); });
  EXPECT_NE(msg.find("unknown controller 'pid'; expected one of: none, gravity, smc, itsmc, aitsmc, passivity"),
            std::string::npos) << msg;
  msg = errorOf([&] { buildController({"itsmc", {{"alpha3", {1.0}}}, {}}, exo, 0.001, 0.01); });
  EXPECT_NE(msg.find("controller itsmc: unknown parameter 'alpha3'"), std::string::npos) << msg;
  msg = errorOf([&] { buildController({"itsmc", {{"gamma", {2.5}}}, {}}, exo, 0.001, 0.01); });
  EXPECT_NE(msg.find("parameter 'gamma' must be in [0.01, 1.99]"), std::string::npos) << msg;
  msg = errorOf([&] { buildController({"itsmc", {{"alpha1", {1.0, 2.0}}}, {}}, exo, 0.001, 0.01); });
  EXPECT_NE(msg.find("parameter 'alpha1' expects one number"), std::string::npos) << msg;
  msg = errorOf([&] { buildController({"smc", {}, {{"velocity_limit", {-1.0}}}}, exo, 0.001, 0.01); });
  EXPECT_NE(msg.find("controller safety: parameter 'velocity_limit'"), std::string::npos) << msg;
}

TEST(Registry, PerJointParametersTakeOneOrFiveValues) {
  const auto& t = ItsmcParams::table();
  ItsmcParams p = bindParams(t, {{"k1", {0.7}}}, "x");
  EXPECT_EQ(p.k1, Vector5::Constant(0.7));
  p = bindParams(t, {{"k2", {1, 2, 3, 4, 5}}}, "x");
  EXPECT_EQ(p.k2, Vector5(1, 2, 3, 4, 5));
  EXPECT_EQ(p.k1, ItsmcParams().k1);  // untouched keys keep their defaults
}

TEST(Safety, ProtectiveStopLatchesWithItsCauseAndDamps) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  auto stack = buildController({"itsmc", {}, {}}, exo, 0.001, 0.01);
  Observation o = Observation::zeros(kNumJoints);
  o.q << 0.5, 0.3, 0.0, 1.57, 0.0;
  stack->controller().update(o);
  EXPECT_FALSE(stack->safety().stop().has_value());
  const Vector5 u0 = stack->controller().update(o);
  o.t = 0.002;
  o.qdot[3] = 7.0;  // above the 6 rad/s default
  const Vector5 u1 = stack->controller().update(o);
  ASSERT_TRUE(stack->safety().stop().has_value());
  EXPECT_EQ(stack->safety().stop()->t, 0.002);
  EXPECT_NE(stack->safety().stop()->cause.find("joint 3 (elbow_flexion) speed 7"), std::string::npos);
  // The torque ramps from the last command to the damped hold over ramp_time (0.02 s): never a step.
  EXPECT_LT((u1 - u0).cwiseAbs().maxCoeff(), 1e-12);
  const Vector5 expected = stack->nominal().calcGravity(o.q) - 3.0 * o.qdot;
  o.t = 0.012;
  const Vector5 half = stack->controller().update(o);
  EXPECT_LT((half - 0.5 * (u0 + expected)).cwiseAbs().maxCoeff(), 1e-12);
  o.t = 0.022;
  const Vector5 u = stack->controller().update(o);
  EXPECT_LT((u - expected).cwiseAbs().maxCoeff(), 1e-12);
  o.t = 0.023;
  o.qdot.setZero();  // latched: still in stop mode
  stack->controller().update(o);
  EXPECT_TRUE(stack->safety().stop().has_value());
  stack->controller().reset();
  o.t = 0;
  EXPECT_FALSE(stack->safety().stop().has_value());
  // Cuff force limit.
  o.cuffs.push_back(CuffMeasurement{"forearm", 4, Vector6::Zero()});
  o.cuffs[0].w_C[5] = 250.0;
  stack->controller().update(o);
  ASSERT_TRUE(stack->safety().stop().has_value());
  EXPECT_NE(stack->safety().stop()->cause.find("cuff forearm force 250 N"), std::string::npos);
}

}  // namespace
}  // namespace exo::control

namespace exo::control {

namespace {

/// A stamped observation as the sensor model makes one: motor encoders equal to the joint ones.
Observation stamped(int k, const Vector5& q) {
  Observation o = Observation::zeros(kNumJoints);
  o.t = 0.001 * k;
  o.q = q;
  o.motorQ = q;
  o.motorQdot = o.qdot;
  o.encoderStamp = o.t - 0.001;
  CuffMeasurement c{"forearm", 4, Vector6::Zero()};
  c.w_C << 0.01 * k, 0.0, 0.0, 1.0 + 0.1 * std::sin(k), 0.5, 0.0;  // a changing reading
  c.stamp = o.t - 0.001;
  o.cuffs.push_back(c);
  return o;
}

}  // namespace

TEST(Safety, FaultStateMachineDegradesThenStopsWithRampsAndRecordsEachTransition) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  auto stack = buildController({"itsmc", {}, {}}, exo, 0.001, 0.01);
  Vector5 q;
  q << 0.5, 0.3, 0.0, 1.2, 0.0;
  for (int k = 0; k < 10; ++k) stack->controller().update(stamped(k, q));
  EXPECT_EQ(stack->safety().state(), SafetyState::kOk);
  EXPECT_TRUE(stack->safety().events().empty());
  // A load cell frozen: five identical readings -> degraded at the fifth (4 ms after the first repeat).
  Observation frozen = stamped(10, q);
  Vector5 last;
  for (int k = 10; k < 14; ++k) {
    Observation o = stamped(k, q);
    o.cuffs[0].w_C = frozen.cuffs[0].w_C;
    last = stack->controller().update(o);
    EXPECT_EQ(stack->safety().state(), SafetyState::kOk) << k;
  }
  Observation o = stamped(14, q);
  o.cuffs[0].w_C = frozen.cuffs[0].w_C;
  const Vector5 first = stack->controller().update(o);
  ASSERT_EQ(stack->safety().state(), SafetyState::kDegraded);
  EXPECT_EQ(stack->safety().events().back().check, "load_cell_frozen");
  EXPECT_LT((first - last).cwiseAbs().maxCoeff(), 1e-12);  // the ramp starts at the last command
  // 20 ms later: gravity compensation with damping 2 N m s/rad.
  Observation later = stamped(34, q);
  later.cuffs[0].w_C.setConstant(std::nan(""));  // the controller is not run any more: no effect
  const Vector5 deg = stack->controller().update(later);
  EXPECT_LT((deg - (stack->nominal().calcGravity(q) - 2.0 * later.qdot)).cwiseAbs().maxCoeff(), 1e-12);
  // An encoder that disagrees with its motor encoder -> the stop, on the motor encoder's angle.
  Observation bad = stamped(35, q);
  bad.q[3] += 0.05;
  stack->controller().update(bad);
  ASSERT_EQ(stack->safety().state(), SafetyState::kStop);
  Observation end = stamped(60, q);
  end.q[3] += 0.05;
  const Vector5 stop = stack->controller().update(end);
  EXPECT_LT((stop - (stack->nominal().calcGravity(q) - 3.0 * end.qdot)).cwiseAbs().maxCoeff(), 1e-12);
  const auto& tr = stack->safety().transitions();
  ASSERT_EQ(tr.size(), 2u);
  EXPECT_EQ(tr[0].from, SafetyState::kOk);
  EXPECT_EQ(tr[0].to, SafetyState::kDegraded);
  EXPECT_DOUBLE_EQ(tr[0].t, 0.014);
  EXPECT_EQ(tr[1].to, SafetyState::kStop);
  EXPECT_DOUBLE_EQ(tr[1].t, 0.035);
}

TEST(Safety, MissedCyclesAreAnEventAndALongGapDegrades) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  auto stack = buildController({"gravity", {}, {}}, exo, 0.001, 0.01);
  Vector5 q;
  q << 0.2, 0.1, 0.0, 1.0, 0.0;
  for (int k = 0; k < 5; ++k) stack->controller().update(stamped(k, q));
  stack->controller().update(stamped(7, q));  // two missed: an event, still ok
  ASSERT_EQ(stack->safety().events().size(), 1u);
  EXPECT_EQ(stack->safety().events()[0].check, "missed_cycles");
  EXPECT_EQ(stack->safety().state(), SafetyState::kOk);
  stack->controller().reset();
  for (int k = 0; k < 5; ++k) stack->controller().update(stamped(k, q));
  stack->controller().update(stamped(8, q));  // three missed (the missed_cycles default): degraded
  EXPECT_EQ(stack->safety().state(), SafetyState::kDegraded);
}

TEST(Safety, AStaleSampleDegrades) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  auto stack = buildController({"gravity", {}, {}}, exo, 0.001, 0.01);
  Vector5 q = Vector5::Constant(0.3);
  for (int k = 0; k < 8; ++k) {
    Observation o = stamped(k, q);
    if (k >= 3) o.cuffs[0].stamp = 0.001;  // no new frame since k = 2
    stack->controller().update(o);
    // Age t - stamp > 4 ms from k = 6 (0.006 - 0.001 = 5 ms).
    EXPECT_EQ(stack->safety().state(), k >= 6 ? SafetyState::kDegraded : SafetyState::kOk) << k;
  }
}

namespace {

/// A law that swings every joint: the nominal gravity plus a PD on a sinusoid per joint (0.3 rad,
/// 0.7-2.3 Hz), so the posture, the speeds and M(q) all change.
class Swing final : public Controller {
 public:
  explicit Swing(const ExoDynamics& m) : m_model(m) {}
  std::string name() const override { return "swing"; }
  void reset() override {}
  ExoVector update(const Observation& o) override {
    ExoVector u = m_model.calcGravity(o.q);
    for (int i = 0; i < u.size(); ++i) {
      const double target = kStart[i] + 0.3 * std::sin(2 * M_PI * (0.7 + 0.4 * i) * o.t);
      u[i] += 20.0 * (target - o.q[i]) - 1.0 * o.qdot[i];
    }
    return u;
  }
  static constexpr double kStart[5] = {0.5, 0.3, 0.0, 1.2, 0.0};

 private:
  const ExoDynamics& m_model;
};

constexpr double kObserverGain = 100.0;  // the validated gain (the observer is off by default)

struct ObserverRun {
  std::vector<double> t;
  std::vector<ExoVector> residual, command;
  const SafetyLayer* safety{nullptr};
  std::unique_ptr<ControllerStack> stack;
};

/// The exo alone, integrated by the test (RK4 at 0.1 ms of M q'' = u + d - C q' - G - f with the
/// nominal model's terms), driven through the safety layer at 1 ms with zero-order hold; the drives
/// are the nominal actuator model and report what they apply, and `disturbance` (not reported) acts
/// on `joint` from `onset`.
ObserverRun runObserved(double disturbance, int joint, double onset, double T) {
  const ExoParams exo = makeExoParams(KinematicPreset::kAnatomical);
  ObserverRun run;
  run.stack = buildControllerAround([](const ControllerSetup& s) { return std::make_unique<Swing>(*s.model); },
                                    {"swing", {}, {{"observer_gain", {kObserverGain}}}}, exo, 0.001, 0.01);
  const ExoDynamics& plant = run.stack->nominal();
  run.safety = &run.stack->safety();
  const int n = exo.numJoints();
  ExoVector q(n), v = ExoVector::Zero(n);
  for (int i = 0; i < n; ++i) q[i] = Swing::kStart[i];
  auto accel = [&](double t, const ExoVector& qq, const ExoVector& vv, const ExoVector& u) {
    ExoVector tau = u - plant.calcCoriolis(qq, vv) - plant.calcGravity(qq) - plant.calcFriction(vv);
    if (t >= onset) tau[joint] += disturbance;
    return ExoVector(plant.calcMassMatrix(qq).llt().solve(tau));
  };
  ExoActuatorModel drives(exo, 0.001);
  ExoVector u = ExoVector::Zero(n);
  const double h = 1e-4;
  for (int k = 0; k * 0.001 <= T + 1e-12; ++k) {
    Observation o = Observation::zeros(n);
    o.t = 0.001 * k;
    o.q = o.motorQ = q;
    o.qdot = o.motorQdot = v;
    o.uMeasured = u;  // what the drives applied over the last period
    o.encoderStamp = o.t;
    const ExoVector command = run.stack->controller().update(o);
    u = drives.update(command);
    run.t.push_back(o.t);
    run.residual.push_back(run.safety->momentumResidual());
    run.command.push_back(command);
    for (int s = 0; s < 10; ++s) {  // RK4 over the period
      const double t = o.t + s * h;
      const ExoVector k1v = accel(t, q, v, u), k1q = v;
      const ExoVector k2v = accel(t + h / 2, q + h / 2 * k1q, v + h / 2 * k1v, u), k2q = v + h / 2 * k1v;
      const ExoVector k3v = accel(t + h / 2, q + h / 2 * k2q, v + h / 2 * k2v, u), k3q = v + h / 2 * k2v;
      const ExoVector k4v = accel(t + h, q + h * k3q, v + h * k3v, u), k4q = v + h * k3v;
      q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  return run;
}

}  // namespace

TEST(Safety, MomentumObserverResidualFollowsAnUnreportedTorqueOnEveryJoint) {
  // The residual is the first-order response (1/K_O = 10 ms) to the torque that the model and the
  // reported drive torques do not explain: here a step d on one joint, while every joint swings
  // (so M(q), the Coriolis terms and their C^T q' part all change). Sampled at 1 ms, m samples
  // after the onset it is d (1 - (1 - K_O dt)^m) on that joint and 0 elsewhere (the discrete
  // first-order lag). The observer integrates once per sample what the plant integrates
  // continuously (its friction turns quickly at a velocity reversal, M' is a difference): it is
  // allowed 0.06 N m plus 1 % of d from that (0.046 N m measured; 0.74-0.87 at K_O = 50 1/s with
  // the C^T q' term left out).
  const double K = kObserverGain, onset = 0.3, d = 0.8;  // below the 2 N m bound
  for (int joint = 0; joint < kNumJoints; ++joint) {
    SCOPED_TRACE(joint);
    const ObserverRun run = runObserved(d, joint, onset, 0.6);
    double worst = 0;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (run.t[k] < 0.012) continue;  // the observer starts at 10 ms
      const double age = run.t[k] - onset;
      for (int i = 0; i < kNumJoints; ++i) {
        const double m = std::round(age / 0.001);
        const double expected = i == joint && m > 0 ? d * (1 - std::pow(1 - K * 0.001, m)) : 0.0;
        worst = std::max(worst, std::abs(run.residual[k][i] - expected));
      }
    }
    EXPECT_LT(worst, 0.06 + 0.01 * d);
    // 0.8 N m stays below the bound.
    for (const SafetyEvent& e : run.safety->events()) ADD_FAILURE() << e.check << " " << e.signal << ": " << e.cause;
  }
}

TEST(Safety, AnUnexplainedTorqueAboveTheBoundStopsAndTakesThatDriveOff) {
  // 6 N m unreported on the elbow (a drive wired backwards gives -2 u): the check fires within
  // the time the residual needs to reach 2 N m + 0.25 |u| (a few ms at K_O = 100 1/s), the layer
  // stops, and from then on the elbow's command is exactly 0 (its drive switched off at once, not
  // ramped) while the others ramp into the damped hold.
  const double onset = 0.3;
  const ObserverRun run = runObserved(6.0, 3, onset, 0.5);
  ASSERT_FALSE(run.safety->events().empty());
  const SafetyEvent& e = run.safety->events().front();
  EXPECT_EQ(e.check, "momentum_residual");
  EXPECT_EQ(e.signal, "elbow_flexion");
  EXPECT_GE(e.t, onset);
  EXPECT_LE(e.t, onset + 0.015);
  EXPECT_EQ(run.safety->state(), SafetyState::kStop);
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.t[k] < e.t - 1e-9) continue;
    EXPECT_EQ(run.command[k][3], 0.0) << run.t[k];
    EXPECT_NE(run.command[k][0], 0.0) << run.t[k];
  }
}

}  // namespace exo::control
