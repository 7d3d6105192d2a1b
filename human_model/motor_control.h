#pragma once
/// The human's motor control (a plain class, outside Simbody), called once per control period:
///   1. intended motion -> desired q_d, qd_d, qdd_d (IntendedMotion);
///   2. desired torque = inverse dynamics of its OWN arm at the desired motion (internal model:
///      its segments, gravity; it knows nothing of the exo) + PD feedback on the sensed joint
///      state delayed by `sensory_delay` (MotorControlParams) + optional tremor torque;
///   3. minus the passive joint and passive muscle torques it expects at the intended state;
///   4. static optimisation -> activations (static_optimization.h), with moment arms and
///      force-length-velocity factors of the intended state;
///   5. activations -> excitations by inverting first-order activation dynamics over one
///      control period (or excitation = activation), plus the optional stretch reflex.
#include <deque>
#include <memory>
#include <vector>

#include "core/rng.h"
#include "core/types.h"
#include "human_model/human_builder.h"
#include "human_model/static_optimization.h"

namespace exo::human {

struct DesiredMotion {
  Vector5 q{Vector5::Zero()}, qd{Vector5::Zero()}, qdd{Vector5::Zero()};
};

/// A sequence of segments starting at t = 0 from `start`: hold, min-jerk point-to-point
/// (Flash & Hogan 1985), sinusoid about one joint (q = centre + A sin(2 pi f t')). After the
/// last segment the final posture is held.
class IntendedMotion {
 public:
  explicit IntendedMotion(const Vector5& start = Vector5::Zero());
  IntendedMotion& hold(double duration);
  IntendedMotion& reach(const Vector5& target, double duration);
  IntendedMotion& sinusoid(int joint, double amplitude, double frequency, double duration);
  DesiredMotion evaluate(double t) const;
  double duration() const;
  const Vector5& endPosture() const { return m_end; }

 private:
  struct Segment {
    enum class Kind { kHold, kReach, kSinusoid } kind;
    double t0, duration;
    Vector5 from, to;
    int joint{0};
    double amplitude{0}, frequency{0};
  };
  std::vector<Segment> m_segments;
  Vector5 m_start, m_end;
  double m_t{0};
};

/// Feedback: tau_fb = M(q_s) (w^2 (q_d - q_s) + 2 zeta w (qd_d - qd_s)), q_s the sensed state
/// one sensory delay ago and M its internal model's mass matrix, so the loop has the same
/// natural frequency w on every joint whatever its inertia (pronation's is ~1000x the
/// shoulder's smaller). w d must stay well below 1 rad for the delayed loop to be stable.
struct MotorControlParams {
  Vector5 natural_frequency{1.5, 1.5, 1.5, 1.5, 1.5};  ///< w / (2 pi) [Hz]
  double damping_ratio{1.0};           ///< zeta
  double control_period{0.001};        ///< [s]
  bool invert_activation_dynamics{true};
};

/// Sensed state passed to the controller each period (what the human's proprioception sees,
/// before delay) and the plant's current activations (for the activation-dynamics inversion).
struct ArmSensing {
  double time{0};
  Vector5 q{Vector5::Zero()}, qd{Vector5::Zero()};
  MuscleVector muscle_activation{MuscleVector::Zero()};
  TorqueActuatorVector torque_activation{TorqueActuatorVector::Zero()};
};

class MotorController {
 public:
  MotorController(const HumanParams& subject, IntendedMotion motion, MotorControlParams params = {});
  /// Computes the inputs for the next control period. Call once per control period
  /// (MotorControlParams::control_period: the activation inversion and the tremor filter
  /// assume that rate) with increasing times; `sensed.*_activation` are the plant's current
  /// activation states (HumanHandles::getMuscleActivations / getTorqueActivations).
  HumanControls update(const ArmSensing& sensed);
  void reset();

  const StaticOptimizationResult& lastSolution() const { return m_lastSolution; }
  const Vector5& lastDesiredTorque() const { return m_lastTorque; }
  const Vector5& lastTremorTorque() const { return m_lastTremor; }
  const IntendedMotion& motion() const { return m_motion; }

  /// Activations that the internal model's static optimisation gives for a torque at a
  /// posture (no delay, no reflex); used by update() and by tests.
  StaticOptimizationResult solveForTorque(const Vector5& q, const Vector5& qd, const Vector5& tau);
  /// Activations that hold posture q at rest against gravity (internal model): the world sets
  /// these as the initial activation states so an episode starts in equilibrium.
  StaticOptimizationResult holdingSolution(const Vector5& q);

 private:
  struct Sample {
    double t;
    Vector5 q, qd;
  };
  Sample delayed(double t, double delay) const;
  /// solveForTorque at the internal state as it is (set and realised to Velocity); update()
  /// warm-starts the QP from the previous period's activations.
  StaticOptimizationResult solveAtCurrentState(const Vector5& tau, bool warmStart = false);
  Vector5 nextTremor();

  HumanParams m_subject;
  IntendedMotion m_motion;
  MotorControlParams m_params;
  std::unique_ptr<HumanOnlySystem> m_internal;  ///< internal model of its own arm
  SimTK::State m_state;
  std::deque<Sample> m_history;
  StaticOptimizationResult m_lastSolution;
  Vector5 m_lastTorque{Vector5::Zero()}, m_lastTremor{Vector5::Zero()};
  // Tremor: one band-pass biquad per DOF driven by unit white noise.
  Rng m_rng;
  double m_b0{0}, m_b2{0}, m_a1{0}, m_a2{0}, m_tremorGain{0};
  std::array<std::array<double, 4>, kNumJoints> m_bq{};  ///< x1, x2, y1, y2
};

}  // namespace exo::human
