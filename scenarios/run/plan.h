#pragma once
/// The run plan (docs/architecture.md "Design decisions"): a scenario compiled once into plain, validated data that
/// the loop (scenarios/run/episode.h) runs without opening a file or parsing anything. It holds
/// the world's parameters (the plant exo, the subject, the cuffs, the sensors, the integrator as
/// an enum, the resolved load sites), the initial state, the human's intended motion and start
/// activations, the controller's configuration with its nominal-model belief and the loaded gain
/// policy, and the compiled time functions of the loads.
///
/// compilePlan() is where names are resolved, expressions compiled and policy files read; its
/// errors name the scenario. A plan runs once (it holds the per-run gain-policy object and the
/// time functions' parsers); compile one per run.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/gain_policy.h"
#include "control/registry.h"
#include "control/sliding_mode.h"
#include "coupling/world.h"
#include "exo_model/nominal_model.h"
#include "human_model/motor_control.h"
#include "scenarios/format/scenario.h"
#include "scenarios/format/time_function.h"
#include "scenarios/run/recorder.h"

namespace exo::scenarios {

/// One external load: where it acts (resolved by coupling::resolveLoadSite; in exo-only mode
/// read by a virtual load cell) and its force F(t) in ground [N], compiled.
struct LoadPlan {
  coupling::ExternalLoadSite site;
  std::array<TimeFunction, 3> force;
};

/// The human of a co-simulation: the plant's subject is WorldParams::human.
struct HumanPlan {
  human::IntendedMotion motion;
  human::MotorControlParams motorControl;
  /// false: the human's inputs stay zero (a passive arm; benchmarks only).
  bool motorControlOn{true};
  /// Motor commands are recomputed every this many control periods and held in between (the
  /// motor-command-rate lever of issue 14, measured by `exozero bench world`; 1 = every period,
  /// the default). motorControl.control_period is then commandEvery x the control period.
  int commandEvery{1};
  /// Muscles and torque actuators at the activations that hold q(0) (MotorController::holdingSolution).
  human::MuscleVector activations0{human::MuscleVector::Zero()};
  human::TorqueActuatorVector torqueActivations0{human::TorqueActuatorVector::Zero()};
};

struct ControllerPlan {
  control::ControllerConfig config;   ///< registry name, parameters, safety layer, nominal backend
  ExoParams belief;                   ///< the nominal model's parameters (the model errors applied)
  std::shared_ptr<control::GainPolicy> policy;  ///< aitsmc: the loaded gain policy; null: fixed gains
  std::string gainSource;             ///< aitsmc: recorded in RunResult::gainSource
  /// Set: this controller runs inside config's safety layer instead of the registry's config.name
  /// (the Python torque environment's external command; control::buildControllerAround).
  std::function<std::unique_ptr<control::Controller>(const control::ControllerSetup&)> custom;
};

struct RunPlan {
  std::string scenario;              ///< the scenario's name (messages)
  coupling::WorldParams world;       ///< withExo: a controller runs; withHuman: co-simulation
  Vector5 q0{Vector5::Zero()};       ///< the human's initial posture (initial_state) [rad]
  Vector5 qdot0{Vector5::Zero()};    ///< [rad/s]
  /// The exo's initial state, exo joint order (the anatomical exo: the human's q0, qdot0; set
  /// both with setInitialState) [rad], [rad/s].
  ExoVector exoQ0, exoQdot0;
  double policyPeriod{0.010};        ///< [s]
  long periods{0};                   ///< control periods in the run
  std::vector<LoadPlan> loads;       ///< one per WorldParams::loads entry, same order
  std::optional<HumanPlan> human;    ///< co-simulation only
  std::optional<ControllerPlan> controller;  ///< empty: the human alone (no exo)
  /// Record the run: its metrics online and what `recording` asks for (training and benchmarks
  /// turn it off: nothing recorded, no metrics).
  bool record{true};
  RecordPlan recording;              ///< with `record`: the series, preview, trace and sinks kept
  coupling::ComfortThresholds comfort;  ///< the scenario's, for the comfort metrics
  /// The run ends with status human_off_intention when the human is further than this from its
  /// intended posture on any joint [rad] (scenario key human.deviation_limit).
  double humanDeviationLimit{0.5};
};

struct PlanOptions {
  std::optional<ControllerSpec> controller;  ///< empty: the human alone (no exo)
  /// aitsmc's gain source; null: ControllerSpec::policy decides (see there).
  std::shared_ptr<control::GainPolicy> policy;
  std::string gainSource;                    ///< aitsmc with `policy`: its name in the results
  std::optional<double> duration;            ///< [s]; default the scenario's
  bool record{true};
  RecordPlan recording;                      ///< RunPlan::recording
};

/// The world of a scenario (exo adjusted to the subject and cuff placement, subject, cuffs,
/// sensors, strap-on posture q(0), misalignment, integrator, control period, seed); no loads,
/// withExo and withHuman as given.
coupling::WorldParams resolveWorldParams(const Scenario& s, bool withExo, bool withHuman);

/// Resolves and compiles everything once; throws exo::Error naming the scenario on anything
/// that cannot run (bad expression, unreadable or mismatched policy, load on a missing body).
RunPlan compilePlan(const Scenario& s, PlanOptions options);

/// Sets the initial state of the human (q, qdot) and of the exo, which takes the same angles (its
/// joints are the human's: the anatomical exo; any other exo throws exo::Error).
void setInitialState(RunPlan& plan, const Vector5& q, const Vector5& qdot);

/// Checks a plan (compilePlan calls it; callers that edit a plan call it again).
void validate(const RunPlan& plan);

/// The aitsmc parameters of a controller spec (registry defaults for the rest).
control::ItsmcParams itsmcParams(const ControllerSpec& spec);

}  // namespace exo::scenarios
