#include "scenarios/runner.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "control/registry.h"
#include "coupling/world.h"
#include "exo_model/nominal_model.h"
#include "human_model/motor_control.h"
#include "scenarios/time_function.h"

namespace exo::scenarios {

namespace {

human::IntendedMotion makeMotion(const Scenario& s, const Vector5& q0, double duration) {
  human::IntendedMotion m(q0);
  for (const TaskSegment& seg : s.task) {
    if (seg.kind == TaskSegment::Kind::kHold) m.hold(seg.duration);
    else if (seg.kind == TaskSegment::Kind::kReach) m.reach(seg.target, seg.duration);
    else m.sinusoid(seg.joint, seg.amplitude, seg.frequency, seg.duration);
  }
  if (s.task.empty()) m.hold(duration);  // after the last segment the final posture is held
  return m;
}

/// Activations that hold the human's own arm still at q0 (muscles in equilibrium at t = 0).
human::MuscleVector holdingActivations(const human::HumanParams& subject, human::MotorController& mc,
                                       const Vector5& q0) {
  human::HumanOnlySystem arm(subject);
  SimTK::State st = arm.makeState();
  arm.handles().setJointAngles(st, q0);
  arm.system().realize(st, SimTK::Stage::Velocity);
  const Vector5 tau = arm.handles().calcInverseDynamics(st, Vector5::Zero());
  return mc.solveForTorque(q0, Vector5::Zero(), tau).muscle_activation;
}

RunResult run(const Scenario& s, const ControllerSpec* spec, std::optional<double> durationOpt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double duration = durationOpt.value_or(s.duration);
  EXO_THROW_UNLESS(duration > 0 && std::isfinite(duration), "duration must be > 0 s, got {}", duration);
  const human::HumanParams subject = human::makeSubject(s.subject);
  const InitialState init = resolveInitialState(s);

  coupling::WorldParams wp;
  wp.exo = makeExoParams(KinematicPreset::kAnatomical,
                         s.exoUpperArmLength.value_or(subject.upper_arm.length),
                         s.exoForearmLength.value_or(subject.forearm.length));
  wp.human = subject;
  wp.withExo = spec != nullptr;
  wp.strapPosture = init.q;
  wp.exoShoulderOffset = s.exoShoulderOffset;
  wp.integrator.kind = coupling::parseIntegratorKind(s.integrator);
  wp.integrator.accuracy = s.accuracy;
  wp.controlPeriod = s.controlPeriod;
  wp.seed = s.seed;
  coupling::World world(wp);

  std::vector<int> sites;
  std::vector<std::array<TimeFunction, 3>> forces;
  for (const DisturbanceSpec& d : s.disturbances) {
    sites.push_back(world.addLoadSite({d.body, d.point}));
    forces.push_back({TimeFunction(d.force[0]), TimeFunction(d.force[1]), TimeFunction(d.force[2])});
  }

  human::MotorControlParams mcp;
  mcp.control_period = s.controlPeriod;
  human::MotorController human(subject, makeMotion(s, init.q, duration), mcp);
  const human::MuscleVector a0 = holdingActivations(subject, human, init.q);

  RunResult r;
  std::unique_ptr<control::ControllerStack> stack;
  if (spec) {
    r.controller = spec->name;
    const ExoParams belief = perturbParams(wp.exo, NominalModelErrors{s.massError, s.comError, {1, 1, 1, 1, 1}});
    stack = control::buildController({spec->name, spec->params, spec->safety}, belief, s.controlPeriod,
                                     s.policyPeriod);
    stack->controller().reset();
    if (spec->name == "aitsmc")
      r.gainSource = "fixed gains k1, k2, k3 (FixedGainPolicy): no trained PPO policy yet";
  } else {
    r.controller = "human_only";
  }
  world.reset(init.q, init.qdot, std::nullopt, std::nullopt, a0);

  RunSeries& ser = r.series;
  for (const auto& st : wp.straps) ser.cuffNames.push_back(st.name);
  if (!spec) ser.cuffNames.clear();
  ser.cuffForce.resize(ser.cuffNames.size());
  const long n = std::lround(duration / s.controlPeriod);
  Vector5 lastApplied = Vector5::Zero();
  for (long k = 0; k <= n; ++k) {
    const double t = world.time();
    Vector5 u = Vector5::Zero();
    Observation obs;
    if (spec) {
      obs = world.observe();
      u = stack->controller().update(obs);
      if (spec->name == "aitsmc") {
        const control::ControllerDiagnostics& d = stack->controller().diagnostics();
        ser.gainK1.push_back(d.k1);
        ser.gainK2.push_back(d.k2);
        ser.gainK3.push_back(d.k3);
      }
    }
    const human::MuscleVector act = world.human().getMuscleActivations(world.state());
    ser.t.push_back(t);
    ser.exoQ.push_back(spec ? world.exoQ() : Vector5::Zero());  // human-only: no exo (zeros)
    ser.humanQ.push_back(world.humanQ());
    ser.desiredQ.push_back(human.motion().evaluate(t).q);
    ser.uCommand.push_back(u);
    ser.tauTrue.push_back(spec ? world.trueInteractionTorque() : Vector5::Zero());
    ser.tauMeasured.push_back(obs.tauInt);
    if (spec) {
      const auto w = world.cuffWrenches();
      for (std::size_t c = 0; c < w.size(); ++c) ser.cuffForce[c].push_back(w[c].w_C.tail<3>());
    }
    ser.activationSq.push_back(act.squaredNorm());
    if (k == n) {
      ser.uApplied.push_back(lastApplied);  // never applied: the run ends here
      break;
    }

    if (spec) world.setExoCommand(u);
    world.setHumanControls(human.update(human::ArmSensing{
        t, world.humanQ(), world.humanQDot(), act, world.human().getTorqueActivations(world.state())}));
    for (std::size_t i = 0; i < sites.size(); ++i)
      world.setExternalForce(sites[i], Vector3(forces[i][0](t), forces[i][1](t), forces[i][2](t)));
    const coupling::StepStatus status = world.step();
    lastApplied = spec ? world.appliedExoTorque() : Vector5::Zero();
    ser.uApplied.push_back(lastApplied);
    if (status != coupling::StepStatus::kOk) {
      r.status = coupling::toString(status);
      r.message = world.statusMessage();
      break;
    }
  }
  if (stack && stack->safety().stop()) {
    r.stop = stack->safety().stop();
    if (r.status == "ok") {
      r.status = "safety_stop";
      r.message = fmt::format("protective stop at t = {:.3f} s: {}", r.stop->t, r.stop->cause);
    }
  }
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace

RunResult runController(const Scenario& s, const ControllerSpec& controller,
                        std::optional<double> duration) {
  return run(s, &controller, duration);
}

RunResult runHumanOnly(const Scenario& s, std::optional<double> duration) {
  return run(s, nullptr, duration);
}

}  // namespace exo::scenarios
