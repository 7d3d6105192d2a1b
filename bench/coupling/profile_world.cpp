// A short full-default-world run for profilers (docs/performance.md):
//   valgrind --tool=callgrind --toggle-collect='exo::bench::runPeriods*' build/bench/coupling/profile_world 200
// runs the world (exo + muscle human + 3 cuffs + itsmc at 1 kHz, rk-merson 1e-5) for N control
// periods and prints the integrator steps.
#include <cstdio>
#include <cstdlib>

#include "control/registry.h"
#include "coupling/world.h"
#include "human_model/motor_control.h"

namespace exo::bench {

struct Loop {
  coupling::World& w;
  control::ControllerStack& ctrl;
  human::MotorController& hm;
};

__attribute__((noinline)) void runPeriods(Loop& l, int n) {
  for (int k = 0; k < n; ++k) {
    l.w.setExoCommand(l.ctrl.controller().update(l.w.observe()));
    l.w.setHumanControls(l.hm.update({l.w.time(), l.w.humanQ(), l.w.humanQDot(),
                                      l.w.human().getMuscleActivations(l.w.state()),
                                      l.w.human().getTorqueActivations(l.w.state())}));
    if (l.w.step() != coupling::StepStatus::kOk) std::abort();
  }
}

}  // namespace exo::bench

int main(int argc, char** argv) {
  using namespace exo;
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  Vector5 q0;
  q0 << 0.5, 0.3, 0.0, 1.57, 0.0;
  coupling::WorldParams p;
  p.human = human::makeSubject("male50");
  p.exo = makeExoParams(KinematicPreset::kAnatomical, p.human.upper_arm.length, p.human.forearm.length);
  p.strapPosture = q0;
  if (argc > 2) p.integrator.kind = coupling::parseIntegratorKind(argv[2]);
  coupling::World w(p);
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  human::MotorController hm(p.human, human::IntendedMotion(q0).sinusoid(3, 0.3, 0.5, 1e6));
  w.reset(q0, Vector5::Zero());
  bench::Loop loop{w, *ctrl, hm};
  bench::runPeriods(loop, 10);  // warm-up outside the profile window
  bench::runPeriods(loop, n);
  std::printf("%d periods, %llu integrator steps, t = %.3f s\n", n + 10,
              static_cast<unsigned long long>(w.integratorSteps()), w.time());
  return 0;
}
