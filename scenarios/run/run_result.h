#pragma once
/// What one run of the loop (scenarios/run/episode.h) leaves: its status and the recorded time
/// series the metrics, the CSV files and the figures are made of.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "control/safety.h"
#include "core/types.h"
#include "coupling/coupling_params.h"
#include "coupling/world.h"
#include "scenarios/run/recorder.h"
#include "scenarios/run/run_metrics.h"

namespace exo::scenarios {

/// Samples at the control instants t_k = k dt, k = 0..N. State columns are the state at t_k;
/// input columns (u_command, u_applied) are what is held over [t_k, t_k+1) (the last row's
/// inputs are computed but never applied).
struct RunSeries {
  std::vector<double> t;                   ///< [s]
  std::vector<std::string> exoJoints;      ///< the exo's joint names (its columns' names), joint order
  std::vector<ExoVector> exoQ;             ///< exo joint angles (truth) [rad]
  std::vector<Vector5> humanQ;             ///< human joint angles [rad]
  std::vector<Vector5> desiredQ;           ///< the human's intended posture [rad]
  std::vector<ExoVector> uCommand;         ///< controller output (after the safety layer) [N·m]
  std::vector<ExoVector> uApplied;         ///< torque at the joints after the actuator model [N·m]
  std::vector<ExoVector> tauTrue;          ///< true tau_int from the straps [N·m]
  std::vector<ExoVector> tauMeasured;      ///< tau_int the controller saw (obs.tauInt) [N·m]
  std::vector<std::string> cuffNames;
  std::vector<std::vector<Vector3>> cuffForce;  ///< [cuff][k] force part of w_C, cuff frame [N]
  std::vector<std::vector<Vector3>> cuffForceG;     ///< [cuff][k] the same force in ground [N]
  /// [cuff][k] velocity of the cuff origin on the exo side, in ground [m/s] (the limb at the
  /// cuff moves with it up to the strap's deflection rate): the v of the apparent impedance.
  std::vector<std::vector<Vector3>> cuffVelocityG;
  std::vector<double> activationSq;        ///< sum_m a_m^2 of the muscle activations [-]
  /// The human's other actuators, each normalised by its own capacity: sum_k a_k^2 of the
  /// torque-actuator activations and sum_j r_j^2 of the reserve commands [-].
  std::vector<double> torqueActivationSq, reserveSq;
  /// Joint torque the human's plan gives its actuators, summed over joints: |reserves| and
  /// |muscles + torque actuators| + |reserves| [N·m] (reserve share).
  std::vector<double> reserveTorque, humanTorque;
  /// [cuff][k] contact pressure and shear stress under each cuff [Pa] (calcCuffStress).
  std::vector<std::vector<double>> cuffPressure, cuffShear;
  /// [k] |part of the stacked cuff wrench in null(J^T)| [N] (calcNullSpaceWrenchNorm, torques as
  /// forces at kNullSpaceLengthScale): cuff loads no joint torque can see, e.g. misalignment.
  std::vector<double> nullSpaceForce;
  /// aitsmc only (empty otherwise): reaching-law gains in use over [t_k, t_k+1), per joint;
  /// K1 [N·m], K2 [N^0.5 m^0.5], K3 [-] (README, reaching law).
  std::vector<ExoVector> gainK1, gainK2, gainK3;

  /// Sized for a run of this layout: the names set, one empty series per cuff.
  RunSeries() = default;
  explicit RunSeries(const RunLayout& layout);
  /// Appends one sample to every series.
  void append(const RunSample& s);
  /// Appends t and the cuff vectors only (RecordPlan::strapSeries).
  void appendCuffVectors(const RunSample& s);
  /// Sample k as the loop recorded it (the inverse of append; k < t.size()).
  RunSample sample(std::size_t k) const;
  RunLayout layout(const std::string& controller) const { return {controller, exoJoints, cuffNames}; }
};

struct RunResult {
  std::string controller;         ///< registry name, or "human_only"
  /// ok | safety_stop | human_off_intention | diverged | non-finite state | integrator failed
  std::string status{"ok"};
  std::string message;            ///< the world's message or the safety stop cause
  std::optional<control::SafetyStop> stop;
  std::string gainSource;         ///< aitsmc: where K1..K3 came from
  bool withHuman{true};           ///< false in exo-only mode (no effort, no tracking error)
  coupling::ComfortThresholds comfort;  ///< the scenario's, for the comfort metrics
  double wallSeconds{0};
  /// The exo's initial posture when the world solved it (cuffs placed on the human by distance).
  std::optional<coupling::ExoPostureFit> initialPosture;
  /// The injected faults (the scenario's) and what the safety layer made of the run: its checks
  /// that fired, its state transitions, its final state and how close each check came to firing.
  std::vector<coupling::FaultSpec> faults;
  std::vector<control::SafetyEvent> safetyEvents;
  std::vector<control::SafetyTransition> safetyTransitions;
  std::optional<control::SafetyMargins> safetyMargins;  ///< null without a controller
  std::string safetyState{"ok"};
  std::vector<JointRange> exoRanges;        ///< the plant exo's joint ranges (the fault metrics)
  std::vector<std::string> cuffFrames;      ///< per cuff, the exo frame its load cell is named after
  /// The series RecordPlan::series asked for: every sample, only the cuff vectors
  /// (RecordPlan::strapSeries), or only the names.
  RunSeries series;
  /// With RecordPlan::previewPoints: the samples the figures draw (scenarios/reports/plots.h).
  RunSeries preview;
  /// Every metric of summary.json that needs the samples, accumulated online (RunPlan::record).
  RunMetrics metrics;
  /// With RecordPlan::humanTrace: the file holding t and the human's q of every sample.
  std::filesystem::path humanTrace;
  bool completed() const { return status == "ok" || status == "safety_stop"; }
};

}  // namespace exo::scenarios
