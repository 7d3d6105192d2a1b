#pragma once
/// The fixed-rate loop (docs/architecture.md "Design decisions"): the only code that advances a World. It runs a
/// RunPlan one control period at a time: the co-simulation world (exo + human + straps), the
/// human's motor control, the loads and, unless it is the human-only baseline, one controller
/// inside its safety layer. runPlan() drives it to the end; the training environment
/// (scenarios/experiments/training_env.h) drives it a policy period at a time and chooses the
/// aitsmc gains itself; benchmarks and the profiler time it.
///
/// Each control instant t_k: the loads F(t_k) are set (a virtual load cell reads the sensed
/// ones), observe() (sensors, exactly once per instant, from the world's truth snapshot), then
/// advance() (controller update, recording, zero-order-hold inputs, one world step, which fills
/// the next truth snapshot). The instant k = steps() is recorded and ends the run without a step.
#include <chrono>
#include <memory>
#include <optional>

#include "control/registry.h"
#include "coupling/world.h"
#include "human_model/motor_control.h"
#include "scenarios/run/plan.h"
#include "scenarios/run/run_recorder.h"
#include "scenarios/run/run_result.h"

namespace exo::scenarios {

class Episode {
 public:
  explicit Episode(RunPlan plan);
  ~Episode();
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  long steps() const { return m_plan.periods; }  ///< control periods in the run
  long index() const { return m_k; }             ///< the current instant k
  bool finished() const { return m_finished; }

  /// The controller's view at the current instant (computed once per instant, then cached).
  const Observation& observe();
  /// Controller update, recording, one control period of the world. After the last instant
  /// or a failed step, finished() is true.
  void advance();

  /// The truth at the current instant (what the recorder and the training reward read).
  const coupling::TruthSnapshot& truth() const { return m_world->truth(); }
  const coupling::World& world() const { return *m_world; }
  const RunPlan& plan() const { return m_plan; }
  /// The human's motor control (co-simulation only: null in exo-only mode).
  const human::MotorController* human() const { return m_human.get(); }
  /// Null for the human-only baseline.
  control::ControllerStack* controller() { return m_stack.get(); }
  /// The command of the last advance() (after the safety layer) [N·m].
  const ExoVector& lastCommand() const { return m_lastCommand; }

  /// Status, message, safety stop and the recorded series; call once, at the end.
  RunResult takeResult();

 private:
  void beginInstant();
  /// Fills m_sample with the instant's state and command (its applied torque comes after the step).
  void record(double t, const ExoVector& u, const Observation& obs);
  /// Completes m_sample with the torque applied over the period and hands it to the recorder.
  void emit();
  /// Ends the run with status human_off_intention when the human is further than the plan's
  /// deviation limit from its intended posture on any joint; true when it did.
  bool checkIntention();

  RunPlan m_plan;
  std::unique_ptr<coupling::World> m_world;
  std::unique_ptr<human::MotorController> m_human;
  std::unique_ptr<control::ControllerStack> m_stack;
  Observation m_obs;        ///< this instant's observation (its storage is reused every instant)
  bool m_observed{false};   ///< m_obs is this instant's
  ExoVector m_lastCommand;
  human::HumanControls m_humanControls;  ///< the human's controls held over the current period
  long m_k{0};
  bool m_finished{false};
  bool m_spasms{false};   ///< the run has spasm faults
  bool m_spasmOn{false};  ///< a spasm acted over the last period
  RunResult m_result;
  std::unique_ptr<RunRecorder> m_recorder;  ///< null when the plan records nothing
  RunSample m_sample;                       ///< this instant's, sized once
  Eigen::MatrixXd m_Jstack;                 ///< stacked cuff Jacobians (null-space force), sized once
  Eigen::VectorXd m_Wstack;                 ///< stacked cuff wrenches, sized once
  std::chrono::steady_clock::time_point m_wall0;
};

/// Runs a plan to its end.
RunResult runPlan(RunPlan plan);

}  // namespace exo::scenarios
