// Simulated seconds per wall second of the co-simulation world on one core, per configuration,
// with the error against a tight-tolerance reference (RK-Merson 1e-9) of the same configuration.
// Prints a table; `--json` prints one object. Wall time is noisy on a shared machine: compare
// rows of one run, not runs.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "control/registry.h"
#include "coupling/world.h"
#include "human_model/motor_control.h"

using namespace exo;
using namespace exo::coupling;

namespace {

struct Config {
  std::string name;
  bool human, muscles;
  IntegratorKind kind;
  double accuracy, stiffness;
  bool rotors{true};
};

struct Result {
  double rtf, err;
  std::uint64_t steps;
};

Vector5 neutral() {
  Vector5 q;
  q << 0.5, 0.3, 0.0, 1.57, 0.0;
  return q;
}

Result run(const Config& c, double T, std::pair<Vector5, Vector5>* finalQ) {
  WorldParams p;
  p.human = human::makeSubject("male50");
  p.exo = makeExoParams(KinematicPreset::kAnatomical, p.human.upper_arm.length, p.human.forearm.length);
  p.exo.reflectedInertia = c.rotors;
  p.withHuman = c.human;
  p.strapPosture = neutral();
  p.integrator = {c.kind, c.accuracy};
  for (auto& s : p.straps) s.stiffness = Vector3::Constant(c.stiffness);
  World w(p);
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  human::MotorController hm(p.human, human::IntendedMotion(neutral()).sinusoid(3, 0.3, 0.5, T));
  w.reset(neutral(), Vector5::Zero());
  const int steps = static_cast<int>(std::lround(T / p.controlPeriod));
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    w.setExoCommand(ctrl->controller().update(w.observe()));
    if (c.human && c.muscles)
      w.setHumanControls(hm.update({w.time(), w.humanQ(), w.humanQDot(),
                                    w.human().getMuscleActivations(w.state()),
                                    w.human().getTorqueActivations(w.state())}));
    if (w.step() != StepStatus::kOk) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), w.statusMessage().c_str());
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (finalQ) *finalQ = {w.exoQ(), c.human ? w.humanQ() : Vector5::Zero()};
  return {T / wall, 0.0, w.integratorSteps()};
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false, profile = false;
  for (int i = 1; i < argc; ++i) {
    json = json || std::strcmp(argv[i], "--json") == 0;
    profile = profile || std::strcmp(argv[i], "--profile") == 0;  // the default world only, 10 s
  }
  const double T = 2.0;
  if (profile) {
    const Result r = run({"full world", true, true, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000}, 10.0, nullptr);
    std::printf("full world: %.2fx real time, %llu steps\n", r.rtf, static_cast<unsigned long long>(r.steps));
    return 0;
  }
  std::vector<Config> configs = {
      {"exo alone", false, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000},
      {"exo alone, no rotors", false, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000, false},
      {"exo + human (passive arm)", true, false, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000},
  };
  for (IntegratorKind k : {IntegratorKind::kRungeKuttaMerson, IntegratorKind::kRungeKutta3,
                           IntegratorKind::kVerlet, IntegratorKind::kSemiExplicitEuler2})
    for (double ks : {2e3, 2e4, 2e5})
      configs.push_back({fmt::format("full world, k={:.0e}", ks), true, true, k, 1e-5, ks});
  configs.push_back({"full world, no rotors", true, true, IntegratorKind::kRungeKuttaMerson, 1e-5, 3000, false});
  nlohmann::json out = nlohmann::json::array();
  if (!json) std::printf("%-28s %-22s %10s %12s %10s\n", "configuration", "integrator", "x realtime", "max|dq| rad", "steps");
  double defaultRtf = 0;
  for (const Config& c : configs) {
    std::pair<Vector5, Vector5> q, qref;
    const Result r = run(c, T, &q);
    Config ref = c;
    ref.kind = IntegratorKind::kRungeKuttaMerson;
    ref.accuracy = 1e-9;
    run(ref, T, &qref);
    const double err = std::max((q.first - qref.first).cwiseAbs().maxCoeff(),
                                (q.second - qref.second).cwiseAbs().maxCoeff());
    if (c.name == "full world, k=2e+03" && c.kind == IntegratorKind::kRungeKuttaMerson) defaultRtf = r.rtf;
    if (json)
      out.push_back({{"configuration", c.name}, {"integrator", toString(c.kind)}, {"accuracy", c.accuracy},
                     {"strap_stiffness", c.stiffness}, {"realtime_factor", r.rtf}, {"error_rad", err},
                     {"steps", r.steps}});
    else
      std::printf("%-28s %-22s %10.2f %12.2e %10llu\n", c.name.c_str(), toString(c.kind), r.rtf, err,
                  static_cast<unsigned long long>(r.steps));
  }
  if (json) std::printf("%s\n", nlohmann::json{{"default_realtime_factor", defaultRtf}, {"configurations", out}}.dump(2).c_str());
  return 0;
}
