#pragma once
/// The safety layer every controller runs inside, as on a real exoskeleton (docs/faults.md): it
/// validates every signal before the control law sees it, and moves through a fault state
/// machine ok -> degraded -> protective stop, ramping the torque between modes, never stepping it.
///
/// Checks, each a documented key of SafetyParams (one event per check and signal, latched):
///  - load cells: finite, inside the transducer's range, rate of change, sample age (its stamp),
///    frozen (identical readings of a noisy transducer) -> degraded;
///  - encoders: finite -> stop; sample age -> degraded; the joint encoder against the drive's
///    motor-side encoder (angle and velocity) -> stop;
///  - actuators: the torque a drive reports against what the nominal actuator model makes of
///    the commands sent -> stop;
///  - timing: a gap in the control instants (missed cycles) -> an event, degraded when long;
///  - limits on the validated signals: joint speed, joint range, cuff force -> stop.
/// Modes: ok runs the controller; degraded is gravity compensation with damping,
/// u = G^(q) - D_deg q'; the protective stop is a damped hold u = G^(q) - D_stop q' on the
/// encoders it still trusts (a faulty joint encoder's motor-side one). Each entry into a mode
/// ramps linearly from the last command over ramp_time. The controller never sees a non-finite
/// value: it is not called in an instant whose signals failed a check.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/param_table.h"
#include "exo_model/actuator_model.h"
#include "exo_model/exo_params.h"

namespace exo::control {

struct SafetyParams {
  double enabled{1.0};          ///< 1 = on, 0 = off (a number so it sits in the field table)
  double velocityLimit{6.0};    ///< |q'_i| above this [rad/s] stops
  double cuffForceLimit{200.0}; ///< |force| of any cuff above this [N] stops
  double rangeMargin{0.10};     ///< q beyond the joint range by this [rad] stops
  double stopDamping{3.0};      ///< D_stop [N·m·s/rad]
  double monitor{1.0};          ///< 1 = the signal checks and the fault state machine on, 0 = limits only
  double loadCellRange{290.0};  ///< |force| of a reading above this is outside the transducer [N]
  double loadCellRate{2.0e4};   ///< |change of force| between readings above this [N/s]
  double sampleAge{0.004};      ///< a reading sampled longer ago than this is stale [s]
  double freezeSamples{5};      ///< this many identical consecutive load-cell readings: frozen; 0 = off
  double encoderMismatch{0.02}; ///< |q_joint - q_motor| above this [rad]
  double velocityMismatch{1.0}; ///< |q'_joint - q'_motor| above this [rad/s]
  double torqueMismatch{0.5};   ///< |reported - expected torque| above this plus the share below [N·m]
  double torqueMismatchShare{0.1};    ///< ... plus this share of |expected| [-]
  double torqueMismatchSamples{3};    ///< ... for this many consecutive periods
  double missedCycles{3};       ///< a gap of this many missed control periods or more degrades
  double rampTime{0.02};        ///< torque ramp into a mode [s]
  double degradedDamping{2.0};  ///< D_deg [N·m·s/rad]
  /// The momentum observer (De Luca & Mattone 2003): its residual r estimates, per joint, the torque
  /// that the nominal model, the drives' reported torques and the load cells do not explain.
  double observerGain{0.0};     ///< K_O [1/s]: r follows that torque with time constant 1/K_O; 0 = off (default, docs/faults.md)
  double observerStart{0.01};   ///< the observer starts at the first clean sample after this [s]
  double momentumResidual{2.0}; ///< |r_i| above this plus the share below fires [N·m]
  double momentumResidualShare{0.25}; ///< ... plus this share of |reported torque| [-]
  static const std::vector<FieldBinding<SafetyParams>>& table();
};

enum class SafetyState { kOk, kDegraded, kStop };
const char* toString(SafetyState s);  ///< "ok", "degraded", "protective_stop"

struct SafetyStop {
  double t{0};
  std::string cause;  ///< e.g. "joint 3 (elbow_flexion) speed 7.2 rad/s > 6 rad/s"
};

/// One check that fired.
struct SafetyEvent {
  double t{0};
  std::string check;    ///< e.g. "load_cell_frozen", "encoder_mismatch", "missed_cycles", "velocity_limit"
  std::string signal;   ///< the cuff or joint name, or "control_loop"
  std::string cause;    ///< the values, in words
  SafetyState reaction{SafetyState::kOk};  ///< the state the layer was in after it
};

struct SafetyTransition {
  double t{0};
  SafetyState from{SafetyState::kOk}, to{SafetyState::kOk};
  std::string cause;   ///< the event's check and signal
  double rampEnd{0};   ///< when the torque ramp into `to` ends [s]
};

/// The largest value of each check's statistic over the run, as a share of its threshold (1 would
/// fire): how close healthy runs come to a false alarm (docs/faults.md, validation).
struct SafetyMargins {
  double loadCellRate{0}, sampleAge{0}, frozen{0}, encoderMismatch{0}, velocityMismatch{0}, torqueMismatch{0},
      momentumResidual{0};
};

class SafetyLayer final : public Controller {
 public:
  /// `nominal`: the controller's exo parameters (its actuator model predicts the drives' torque).
  SafetyLayer(std::unique_ptr<Controller> inner, const SafetyParams& p, const ControllerSetup& setup,
              const ExoParams& nominal);
  std::string name() const override { return m_inner->name(); }
  void reset() override;
  ExoVector update(const Observation& obs) override;
  const ControllerDiagnostics& diagnostics() const override { return m_inner->diagnostics(); }
  const std::optional<SafetyStop>& stop() const { return m_stop; }
  SafetyState state() const { return m_state; }
  const std::vector<SafetyEvent>& events() const { return m_events; }
  const std::vector<SafetyTransition>& transitions() const { return m_transitions; }
  const SafetyMargins& margins() const { return m_margins; }
  /// The momentum observer's residual r [N·m] (zero until it starts).
  const ExoVector& momentumResidual() const { return m_residual; }
  const SafetyParams& params() const { return m_p; }
  Controller& inner() { return *m_inner; }

 private:
  enum Check : int {
    kLoadCellNan, kLoadCellStale, kLoadCellRange, kLoadCellRate, kLoadCellFrozen, kEncoderNan, kEncoderStale,
    kEncoderMismatch, kEncoderVelocityMismatch, kActuatorMismatch, kMomentumResidual, kMissedCycles, kVelocityLimit,
    kRangeLimit, kCuffForceLimit, kNumChecks
  };
  /// Records the event (once per check and signal) and moves to `to` if it is worse than now.
  void fire(double t, Check check, int signal, const std::string& signalName, const std::string& cause,
            SafetyState to);
  void enter(double t, SafetyState to, const std::string& cause);
  /// The checks of one instant; true when the controller may run on `obs`.
  bool checkSignals(const Observation& obs);
  ExoVector modeTorque(const Observation& obs);
  /// One step of the momentum observer on a clean sample; fires on a joint whose residual exceeds
  /// its bound, and takes that joint's drive off.
  void observeMomentum(const Observation& obs);

  std::unique_ptr<Controller> m_inner;
  SafetyParams m_p;
  ControllerSetup m_setup;
  std::vector<JointRange> m_ranges;
  ExoActuatorModel m_actuator;
  std::optional<SafetyStop> m_stop;
  SafetyState m_state{SafetyState::kOk};
  double m_modeStart{0};
  ExoVector m_rampFrom, m_lastOut, m_expected, m_lastQ;
  bool m_haveLast{false};
  double m_lastT{0};
  std::vector<Vector6> m_prevW;
  std::vector<int> m_sameCount;
  std::vector<int> m_torqueCount;
  std::vector<bool> m_badEncoder;
  std::vector<bool> m_passive;   // joints without a drive (the observer does not judge them)
  std::vector<bool> m_driveOff;  // joints whose drive the layer no longer trusts: no torque
  bool m_observing{false};       // the observer has a state (it starts on the first clean sample)
  double m_observedT{0};         // the sample the observer last ran at
  ExoVector m_momentumIntegral, m_residual;
  ExoMatrix m_lastM;
  std::vector<bool> m_fired;  // [check * signals + signal]
  int m_signals{0};
  std::vector<SafetyEvent> m_events;
  std::vector<SafetyTransition> m_transitions;
  SafetyMargins m_margins;
};

}  // namespace exo::control
