// A short run of the main job's default world for profilers (docs/performance.md):
//   valgrind --tool=callgrind --toggle-collect='exo::bench::runPeriods*' build/bench/coupling/profile_world 200
// compiles scenarios/paper_scenario1.yaml with itsmc into a run plan and advances the loop
// (scenarios/run/episode.h) N control periods after 10 warm-up periods, then prints the
// integrator steps. Optional: an integrator name (replacing the plan's), then "simbody" for the
// Simbody nominal model, then the motor command period in control periods. Arguments of the form
// KEY=VALUE anywhere are scenario overrides (as `exozero run --set`), e.g. human.tendon=compliant.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "scenarios/format/scenario.h"
#include "scenarios/run/episode.h"
#include "scenarios/run/plan.h"

namespace exo::bench {

__attribute__((noinline)) void runPeriods(scenarios::Episode& e, int n) {
  for (int k = 0; k < n && !e.finished(); ++k) e.advance();
}

}  // namespace exo::bench

int main(int argc, char** argv) {
  using namespace exo;
  std::vector<std::string> args, sets;
  for (int i = 1; i < argc; ++i) (std::string(argv[i]).find('=') != std::string::npos ? sets : args).push_back(argv[i]);
  const auto narg = static_cast<std::size_t>(args.size());
  const int n = narg > 0 ? std::atoi(args[0].c_str()) : 200;
  const scenarios::Scenario s = scenarios::loadScenario(EXOZERO_SOURCE_DIR "/scenarios/paper_scenario1.yaml", sets);
  scenarios::PlanOptions po;
  po.controller = scenarios::findControllerSpec(s, "itsmc");
  po.duration = (n + 20) * s.controlPeriod;
  po.record = false;
  scenarios::RunPlan plan = scenarios::compilePlan(s, std::move(po));
  if (narg > 1) plan.world.integrator.kind = coupling::parseIntegratorKind(args[1]);
  if (narg > 2 && args[2] == "simbody") plan.controller->config.nominal = NominalBackend::kSimbody;
  if (narg > 3) plan.human->commandEvery = std::atoi(args[3].c_str());
  scenarios::Episode e(std::move(plan));
  bench::runPeriods(e, 10);  // warm-up outside the profile window
  bench::runPeriods(e, n);
  if (e.finished()) {
    std::fprintf(stderr, "the run ended early: %s\n", e.takeResult().message.c_str());
    return 1;
  }
  std::printf("%d periods, %llu integrator steps, t = %.3f s\n", n + 10,
              static_cast<unsigned long long>(e.world().integratorSteps()), e.world().time());
  return 0;
}
