// `exozero bench world [--json]`: simulated seconds per wall second of the co-simulation world on
// one core, per configuration, each with its error against a tight-tolerance reference (the
// same configuration with RK-Merson at accuracy 1e-9). Wall time is noisy on a shared machine:
// compare the rows of one run, not runs.
#include <chrono>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "control/registry.h"
#include "coupling/world.h"
#include "human_model/motor_control.h"

namespace exo::app {

namespace {

using coupling::IntegratorKind;

struct BenchConfig {
  std::string name;
  bool human, muscles;
  IntegratorKind kind;
  double accuracy, stiffness;
  bool armature{true};
};

struct BenchRun {
  double realtimeFactor{0};
  std::uint64_t steps{0};
  Vector5 exoQ, humanQ;
  std::string status{"ok"};
};

Vector5 neutralPosture() {
  Vector5 q;
  q << 0.5, 0.3, 0.0, 1.57, 0.0;
  return q;
}

/// The human holds the neutral posture with an elbow sinusoid (0.3 rad, 0.5 Hz); itsmc at 1 kHz.
BenchRun runWorld(const BenchConfig& c, double T) {
  coupling::WorldParams p;
  p.human = human::makeSubject("male50");
  p.exo = makeExoParams(KinematicPreset::kAnatomical, p.human.upper_arm.length, p.human.forearm.length);
  p.exo.reflectedInertia = c.armature;
  p.withHuman = c.human;
  p.strapPosture = neutralPosture();
  p.integrator = {c.kind, c.accuracy};
  for (auto& s : p.straps) s.stiffness = Vector3::Constant(c.stiffness);
  coupling::World w(p);
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  human::MotorController hm(p.human, human::IntendedMotion(neutralPosture()).sinusoid(3, 0.3, 0.5, T));
  w.reset(neutralPosture(), Vector5::Zero());
  const int steps = static_cast<int>(std::lround(T / p.controlPeriod));
  BenchRun r;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    w.setExoCommand(ctrl->controller().update(w.observe()));
    if (c.human && c.muscles)
      w.setHumanControls(hm.update({w.time(), w.humanQ(), w.humanQDot(),
                                    w.human().getMuscleActivations(w.state()),
                                    w.human().getTorqueActivations(w.state())}));
    if (w.step() != coupling::StepStatus::kOk) {
      r.status = w.statusMessage();
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.realtimeFactor = w.time() / wall;
  r.steps = w.integratorSteps();
  r.exoQ = w.exoQ();
  r.humanQ = c.human ? w.humanQ() : Vector5::Zero();
  return r;
}

}  // namespace

int runBenchWorld(bool asJson) {
  const double T = 2.0;
  std::vector<BenchConfig> configs = {
      {"exo alone", false, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000},
      {"exo alone, no armature", false, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000, false},
      {"exo + human, torque-driven", true, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000},
  };
  for (IntegratorKind k : {IntegratorKind::kRungeKuttaMerson, IntegratorKind::kRungeKutta3,
                           IntegratorKind::kVerlet, IntegratorKind::kSemiExplicitEuler2,
                           IntegratorKind::kCvodeBdf})
    for (double ks : {2e3, 2e4, 2e5})
      configs.push_back({fmt::format("full world, k={:.0e} N/m", ks), true, true, k,
                         k == IntegratorKind::kCvodeBdf ? 1e-6 : 1e-5, ks});
  nlohmann::json rows = nlohmann::json::array();
  double defaultRtf = 0;
  if (!asJson)
    fmt::print("{:<30} {:<22} {:>10} {:>13} {:>9}  status\n", "configuration", "integrator",
               "x realtime", "max|dq| rad", "steps");
  for (const BenchConfig& c : configs) {
    const BenchRun r = runWorld(c, T);
    BenchConfig ref = c;
    ref.kind = IntegratorKind::kRungeKuttaMerson;
    ref.accuracy = 1e-9;
    const BenchRun rr = runWorld(ref, T);
    const double err = std::max((r.exoQ - rr.exoQ).cwiseAbs().maxCoeff(),
                                (r.humanQ - rr.humanQ).cwiseAbs().maxCoeff());
    if (c.kind == IntegratorKind::kRungeKuttaMerson && c.human && c.muscles && c.stiffness == 2e3)
      defaultRtf = r.realtimeFactor;
    rows.push_back({{"configuration", c.name}, {"integrator", coupling::toString(c.kind)},
                    {"accuracy", c.accuracy}, {"strap_stiffness", c.stiffness},
                    {"realtime_factor", r.realtimeFactor}, {"error_rad", err}, {"steps", r.steps},
                    {"status", r.status}});
    if (!asJson)
      fmt::print("{:<30} {:<22} {:>10.2f} {:>13.2e} {:>9}  {}\n", c.name, coupling::toString(c.kind),
                 r.realtimeFactor, err, r.steps, r.status);
  }
  if (asJson) {
    fmt::print("{}\n", nlohmann::json{{"default_realtime_factor", defaultRtf},
                                      {"default", "full world, male50, 3 cuffs k=2e3 N/m, itsmc at 1 kHz, rk-merson 1e-5"},
                                      {"simulated_seconds_per_run", T},
                                      {"configurations", rows}}.dump(2));
  } else {
    fmt::print("default_realtime_factor={:.2f}\n", defaultRtf);
  }
  return 0;
}

}  // namespace exo::app
