#include "scenarios/run/runner.h"

#include "scenarios/run/episode.h"
#include "scenarios/run/plan.h"

namespace exo::scenarios {

RunResult runController(const Scenario& s, const ControllerSpec& controller, std::optional<double> duration,
                        RecordPlan recording) {
  PlanOptions opt;
  opt.recording = std::move(recording);
  opt.controller = controller;
  opt.duration = duration;
  return runPlan(compilePlan(s, std::move(opt)));
}

RunResult runHumanOnly(const Scenario& s, std::optional<double> duration, RecordPlan recording) {
  if (s.mode == RunMode::kExoOnly) {
    RunResult r;
    r.controller = "human_only";
    r.status = "not applicable";
    r.message = "exo-only scenario: there is no human";
    r.withHuman = false;
    return r;
  }
  PlanOptions opt;
  opt.duration = duration;
  opt.recording = std::move(recording);
  return runPlan(compilePlan(s, std::move(opt)));
}

void checkPlans(const Scenario& s, const std::vector<ControllerSpec>& controllers, std::optional<double> duration) {
  if (s.mode == RunMode::kCoSimulation) {
    PlanOptions opt;
    opt.duration = duration;
    compilePlan(s, std::move(opt));
  }
  for (const ControllerSpec& c : controllers) {
    PlanOptions opt;
    opt.controller = c;
    opt.duration = duration;
    compilePlan(s, std::move(opt));
  }
}

}  // namespace exo::scenarios
