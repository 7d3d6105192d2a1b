#pragma once
/// What the wearer felt after each injected fault, and what the safety layer did about it
/// (docs/faults.md): the `faults` and `safety` keys of a controller's summary.
#include <nlohmann/json.hpp>

#include "scenarios/run/run_result.h"

namespace exo::scenarios {

// The window after a fault's onset (kFaultWindow) and the cuff-force trace (kFaultTraceBefore,
// kFaultTraceStep) are in scenarios/run/run_metrics.h, whose RunMetrics accumulates them online.

/// One entry per injected fault: kind, target, at, duration, detected, detection_latency [s],
/// detected_by (check and signal), reaction (the state after the detection), time_to_safe_state
/// [s], and over [at, at + kFaultWindow]: peak_cuff_force and rms_cuff_force [N] (the largest over
/// the cuffs), peak and rms interaction_torque [N m] (|tau_int|), peak_pressure and peak_shear
/// [kPa] with the comfort thresholds they passed, range_exceeded (a joint left its range),
/// intention_deviation [rad] (max), and cuff_force_trace. Window metrics are null without
/// recorded metrics (RunResult::metrics, accumulated online).
nlohmann::json faultSummaries(const RunResult& r);

/// {state, transitions, events, margins} of the run's safety layer.
nlohmann::json safetySummary(const RunResult& r);

}  // namespace exo::scenarios
