#pragma once
/// The human's motor control (a plain class, outside Simbody), called once per control period:
///   1. intended motion -> desired q_d, qd_d, qdd_d (IntendedMotion);
///   2. the state estimate: the sensed joint state of one `sensory_delay` ago carried forward
///      over the delay, p = q_s + d q'_s (a forward model compensating the delay: Miall et al.
///      1993, Wolpert et al. 1995);
///   3. desired torque = inverse dynamics of its OWN arm (internal model: its segments, gravity;
///      it knows nothing of the exo) at (p, qd_d, qdd_d) + M(p) times the delayed PD feedback
///      w^2 (q_d(t-d) - q_s) + 2 zeta w (qd_d(t-d) - qd_s) (HumanParams::feedback) + tremor;
///   4. minus the passive joint torques expected at the intended state and the passive muscle
///      forces at p; static optimisation (static_optimization.h) with the moment arms and
///      force-length factors at p and the force-velocity factors of the intended speeds: the
///      muscles produce the requested torque where the arm is (planned at q_d they would not,
///      and gravity's and the muscles' own posture dependence would go uncorrected);
///   5. activations -> excitations by inverting first-order activation dynamics over one
///      control period (or excitation = activation), plus the optional stretch reflex; the
///      controls also carry the intended posture's musculotendon lengths and angles, the
///      reference of the muscles' short-range stiffness (ShortRangeStiffnessParams).
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "core/rng.h"
#include "core/types.h"
#include "human_model/arm_dynamics.h"
#include "human_model/human_builder.h"
#include "human_model/static_optimization.h"

namespace exo::human {

/// Bound of the estimated abduction [rad]: the internal model's shoulder Gimbal is singular at
/// +-pi/2.
inline constexpr double kMaxEstimatedAbduction = 1.5;

struct DesiredMotion {
  Vector5 q{Vector5::Zero()}, qd{Vector5::Zero()}, qdd{Vector5::Zero()};
};

/// A recorded joint trajectory (motion capture, an OpenSim .mot/.sto, a CSV) as a natural cubic
/// spline through its samples, so that the intended speeds and accelerations are continuous.
/// Times start at 0; joints that are not `driven` keep the posture the motion is at when the
/// segment starts.
class RecordedTrajectory {
 public:
  RecordedTrajectory(std::vector<double> t, std::vector<Vector5> q, std::array<bool, kNumJoints> driven);
  double duration() const { return m_t.back(); }
  const std::array<bool, kNumJoints>& driven() const { return m_driven; }
  const std::vector<double>& times() const { return m_t; }
  const std::vector<Vector5>& postures() const { return m_q; }
  /// q, q', q'' of the driven joints at local time t in [0, duration()] (clamped) [rad, rad/s,
  /// rad/s^2]; the others are zero.
  void evaluate(double t, Vector5& q, Vector5& qd, Vector5& qdd) const;

 private:
  std::vector<double> m_t;
  std::vector<Vector5> m_q, m_m;  ///< samples and the spline's second derivatives
  std::array<bool, kNumJoints> m_driven;
};

/// A sequence of segments starting at t = 0 from `start`: hold, min-jerk point-to-point
/// (Flash & Hogan 1985), sinusoid about one joint (q = centre + A sin(2 pi f t')), a recorded
/// trajectory. After the last segment the final posture is held.
class IntendedMotion {
 public:
  explicit IntendedMotion(const Vector5& start = Vector5::Zero());
  IntendedMotion& hold(double duration);
  IntendedMotion& reach(const Vector5& target, double duration);
  IntendedMotion& sinusoid(int joint, double amplitude, double frequency, double duration);
  IntendedMotion& recorded(std::shared_ptr<const RecordedTrajectory> trajectory);
  DesiredMotion evaluate(double t) const;
  double duration() const;
  const Vector5& endPosture() const { return m_end; }

 private:
  struct Segment {
    enum class Kind { kHold, kReach, kSinusoid, kRecorded } kind;
    double t0, duration;
    Vector5 from, to;
    int joint{0};
    double amplitude{0}, frequency{0};
    std::shared_ptr<const RecordedTrajectory> recorded{};
  };
  std::vector<Segment> m_segments;
  Vector5 m_start, m_end;
  double m_t{0};
};

/// The feedback gains are the subject's (HumanParams::feedback); these are the controller's rate
/// and options.
struct MotorControlParams {
  double control_period{0.001};        ///< [s]
  bool invert_activation_dynamics{true};
  /// Co-contraction level C(t) in [0, 1] over time (clamped into it); empty: the subject's
  /// constant HumanParams::cocontraction. The scenario key human.cocontraction sets it.
  std::function<double(double)> cocontraction{};
  /// Seed of the motor-noise stream (the scenario's seed), used when the subject's
  /// HumanParams::motor_noise > 0.
  std::uint64_t noise_seed{1};
};

/// Motor noise is band-limited: unit-variance Gaussian noise through a first-order low-pass
/// at this corner [Hz] (an AR(1) process, exact at any control period), before the activation
/// dynamics filter it further. Force fluctuations in steady contractions lie mostly below
/// ~10 Hz.
inline constexpr double kMotorNoiseBandwidth = 10.0;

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
  /// The co-contraction level C the last update() used, in [0, 1].
  double lastCocontraction() const { return m_lastCocontraction; }
  /// The unit-variance band-limited noise of the last update(), per muscle then torque
  /// actuator (zero when motor_noise is 0); each excitation u got u + motor_noise |u| n.
  const ActivationVector& lastMotorNoise() const { return m_noise; }
  const IntendedMotion& motion() const { return m_motion; }
  /// The posture the last update() planned at: the sensed posture of one sensory delay ago
  /// carried forward over the delay [rad].
  const Vector5& lastEstimatedPosture() const { return m_estimate; }

  /// Activations that the internal model's static optimisation gives for a torque at a
  /// posture (no delay, no reflex); used by update() and by tests.
  /// At co-contraction level `cocontraction` in [0, 1] (HumanParams::cocontraction).
  StaticOptimizationResult solveForTorque(const Vector5& q, const Vector5& qd, const Vector5& tau,
                                          double cocontraction = 0.0);
  /// Activations that hold posture q at rest against gravity (internal model): the world sets
  /// these as the initial activation states so an episode starts in equilibrium (at the
  /// co-contraction level of t = 0). With a compliant tendon both iterate until the tangent of
  /// each muscle's force is taken at its own activation (solveConverged).
  StaticOptimizationResult holdingSolution(const Vector5& q);
  /// The co-contraction level at time t [s], in [0, 1].
  double cocontractionAt(double t) const;

 private:
  struct Sample {
    double t;
    Vector5 q, qd;
  };
  Sample delayed(double t, double delay) const;
  /// solveForTorque at the internal model's configuration as it is; update()
  /// warm-starts the QP from the previous period's activations.
  /// With a compliant tendon each muscle's force is linearised in the activation by its tangent
  /// at `linearisationActivation` (default: the previous solution's activations with warmStart,
  /// else kDefaultLinearisationActivation), MuscleKinematics::force_activation_slope.
  StaticOptimizationResult solveAtCurrentState(const Vector5& tau, const Vector5& passiveJointTorque,
                                               double cocontraction, bool warmStart = false,
                                               const MuscleVector* linearisationActivation = nullptr);
  static constexpr double kDefaultLinearisationActivation = 0.05;
  static constexpr int kMaxLinearisationIterations = 30;
  /// solveAtCurrentState without a warm start; with a compliant tendon repeated with the tangent
  /// at its own solution until the activations change by < 1e-12 (at most
  /// kMaxLinearisationIterations times). solveForTorque and holdingSolution use it.
  StaticOptimizationResult solveConverged(const Vector5& tau, const Vector5& passiveJointTorque, double cocontraction);
  void nextMotorNoise();
  Vector5 estimateCurrentPosture(const Sample& sensed) const;
  Vector5 nextTremor();

  HumanParams m_subject;
  IntendedMotion m_motion;
  MotorControlParams m_params;
  ArmDynamics m_arm;  ///< internal model of its own arm (recursive, Eigen)
  std::deque<Sample> m_history;
  StaticOptimizationResult m_lastSolution;
  Vector5 m_lastTorque{Vector5::Zero()}, m_lastTremor{Vector5::Zero()}, m_estimate{Vector5::Zero()};
  // Tremor: one band-pass biquad per DOF driven by unit white noise.
  Rng m_rng;
  double m_b0{0}, m_b2{0}, m_a1{0}, m_a2{0}, m_tremorGain{0};
  std::array<std::array<double, 4>, kNumJoints> m_bq{};  ///< x1, x2, y1, y2
  double m_lastCocontraction{0};
  // Motor noise: its own stream (the tremor's is unchanged), one AR(1) state per activation,
  // and the efference copy of the noise-free activations (the CNS cannot sense its own noise,
  // so the activation-dynamics inversion works from what its noise-free command gives).
  Rng m_noiseRng;
  double m_noiseA{0};
  ActivationVector m_noise{ActivationVector::Zero()};
  ActivationVector m_efferenceCopy{ActivationVector::Zero()};
  bool m_haveEfferenceCopy{false};
};

}  // namespace exo::human
