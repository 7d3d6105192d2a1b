#pragma once
/// Runs one controller on the co-simulation world of a scenario (exo + human + straps, the
/// human's motor control, the disturbances), or the same human alone (the transparency
/// baseline), recording its metrics and what `recording` asks for (by default the whole series in
/// memory; scenarios/run/recorder.h): the scenario is
/// compiled into a run plan (scenarios/run/plan.h) and the plan run by the loop
/// (scenarios/run/episode.h).
#include <optional>
#include <vector>

#include "scenarios/format/scenario.h"
#include "scenarios/run/run_result.h"

namespace exo::scenarios {

/// One controller for `duration` seconds (default: the scenario's).
RunResult runController(const Scenario& s, const ControllerSpec& controller,
                        std::optional<double> duration = std::nullopt, RecordPlan recording = {});
/// The same human, task and disturbances without the exo. An exo-only scenario has no human:
/// the result is empty with status "not applicable".
RunResult runHumanOnly(const Scenario& s, std::optional<double> duration = std::nullopt, RecordPlan recording = {});

/// Compiles, without running them, the plans runHumanOnly and runController would run for each
/// of `controllers`: names resolved, expressions compiled, every policy file read, its checksum
/// verified and its pins checked. Throws the first plan's error. `exozero scenario check` is this;
/// compare, sweep and evaluate call it before any run starts or any output exists.
void checkPlans(const Scenario& s, const std::vector<ControllerSpec>& controllers,
                std::optional<double> duration = std::nullopt);

}  // namespace exo::scenarios
