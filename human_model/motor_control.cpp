#include "human_model/motor_control.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::human {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// --- IntendedMotion ---------------------------------------------------------------------------

IntendedMotion::IntendedMotion(const Vector5& start) : m_start(start), m_end(start) {}

IntendedMotion& IntendedMotion::hold(double duration) {
  EXO_THROW_UNLESS(duration >= 0, "hold duration must be >= 0 s, got {}", duration);
  m_segments.push_back({Segment::Kind::kHold, m_t, duration, m_end, m_end, 0, 0, 0});
  m_t += duration;
  return *this;
}

IntendedMotion& IntendedMotion::reach(const Vector5& target, double duration) {
  EXO_THROW_UNLESS(duration > 0, "reach duration must be > 0 s, got {}", duration);
  m_segments.push_back({Segment::Kind::kReach, m_t, duration, m_end, target, 0, 0, 0});
  m_t += duration;
  m_end = target;
  return *this;
}

IntendedMotion& IntendedMotion::sinusoid(int joint, double amplitude, double frequency,
                                         double duration) {
  EXO_THROW_UNLESS(joint >= 0 && joint < kNumJoints, "sinusoid joint must be in [0, 4], got {}",
                   joint);
  EXO_THROW_UNLESS(frequency > 0 && duration >= 0,
                   "sinusoid frequency must be > 0 Hz and duration >= 0 s");
  m_segments.push_back(
      {Segment::Kind::kSinusoid, m_t, duration, m_end, m_end, joint, amplitude, frequency});
  m_t += duration;
  return *this;
}

double IntendedMotion::duration() const { return m_t; }

DesiredMotion IntendedMotion::evaluate(double t) const {
  DesiredMotion d;
  d.q = m_end;
  const Segment* seg = nullptr;
  for (const Segment& s : m_segments)
    if (t >= s.t0 && t < s.t0 + s.duration) {
      seg = &s;
      break;
    }
  if (!seg) {
    if (!m_segments.empty() && t < m_segments.front().t0) d.q = m_start;
    return d;
  }
  const double tl = t - seg->t0;
  switch (seg->kind) {
    case Segment::Kind::kHold:
      d.q = seg->from;
      break;
    case Segment::Kind::kReach: {
      // Minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (Flash & Hogan 1985).
      const double T = seg->duration, x = tl / T;
      const double s = x * x * x * (10 - 15 * x + 6 * x * x);
      const double ds = (30 * x * x - 60 * x * x * x + 30 * x * x * x * x) / T;
      const double dds = (60 * x - 180 * x * x + 120 * x * x * x) / (T * T);
      const Vector5 delta = seg->to - seg->from;
      d.q = seg->from + s * delta;
      d.qd = ds * delta;
      d.qdd = dds * delta;
      break;
    }
    case Segment::Kind::kSinusoid: {
      const double w = 2 * kPi * seg->frequency;
      d.q = seg->from;
      d.q[seg->joint] += seg->amplitude * std::sin(w * tl);
      d.qd[seg->joint] = seg->amplitude * w * std::cos(w * tl);
      d.qdd[seg->joint] = -seg->amplitude * w * w * std::sin(w * tl);
      break;
    }
  }
  return d;
}

// --- MotorController --------------------------------------------------------------------------

MotorController::MotorController(const HumanParams& subject, IntendedMotion motion,
                                 MotorControlParams params)
    : m_subject(subject), m_motion(std::move(motion)), m_params(params) {
  validate(m_subject);
  EXO_THROW_UNLESS(m_params.control_period > 0, "control_period must be > 0 s, got {}",
                   m_params.control_period);
  EXO_THROW_UNLESS((m_params.natural_frequency.array() >= 0).all() && m_params.damping_ratio >= 0,
                   "motor control natural_frequency and damping_ratio must be >= 0");
  m_internal = std::make_unique<HumanOnlySystem>(m_subject);
  m_state = m_internal->makeState();
  // RBJ band-pass biquad (0 dB peak) at the tremor frequency and bandwidth.
  const TremorParams& tr = m_subject.tremor;
  const double w0 = 2 * kPi * tr.frequency * m_params.control_period;
  EXO_THROW_UNLESS(w0 < kPi, "tremor frequency {} Hz is above the Nyquist frequency of the "
                             "control period {} s", tr.frequency, m_params.control_period);
  const double alpha = std::sin(w0) * tr.bandwidth / (2 * tr.frequency);
  const double a0 = 1 + alpha;
  m_b0 = alpha / a0;
  m_b2 = -alpha / a0;
  m_a1 = -2 * std::cos(w0) / a0;
  m_a2 = (1 - alpha) / a0;
  // Output variance for unit white input = sum of the squared impulse response.
  double y1 = 0, y2 = 0, x1 = 0, x2 = 0, energy = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k == 0 ? 1.0 : 0.0;
    const double y = m_b0 * x + m_b2 * x2 - m_a1 * y1 - m_a2 * y2;
    x2 = x1, x1 = x, y2 = y1, y1 = y;
    energy += y * y;
  }
  m_tremorGain = 1.0 / std::sqrt(energy);
  reset();
}

void MotorController::reset() {
  m_history.clear();
  m_lastSolution = {};
  m_lastTorque.setZero();
  m_lastTremor.setZero();
  m_rng = makeRng(m_subject.tremor.seed, 0x7E3E0);
  for (auto& b : m_bq) b.fill(0.0);
}

MotorController::Sample MotorController::delayed(double t, double delay) const {
  EXO_DEMAND(!m_history.empty(), "no sensed samples");
  const double td = t - delay;
  if (td <= m_history.front().t) return m_history.front();
  for (std::size_t i = m_history.size(); i-- > 1;) {
    const Sample& a = m_history[i - 1];
    const Sample& b = m_history[i];
    if (td >= a.t) {
      const double w = b.t > a.t ? std::clamp((td - a.t) / (b.t - a.t), 0.0, 1.0) : 1.0;
      return {td, a.q + w * (b.q - a.q), a.qd + w * (b.qd - a.qd)};
    }
  }
  return m_history.front();
}

Vector5 MotorController::nextTremor() {
  Vector5 out = Vector5::Zero();
  if (!m_subject.tremor.enabled) return out;
  for (int j = 0; j < kNumJoints; ++j) {
    auto& b = m_bq[static_cast<std::size_t>(j)];
    const double x = sampleNormal(m_rng);
    const double y = m_b0 * x + m_b2 * b[1] - m_a1 * b[2] - m_a2 * b[3];
    b[1] = b[0], b[0] = x, b[3] = b[2], b[2] = y;
    out[j] = m_subject.tremor.amplitude[j] * m_tremorGain * y;
  }
  return out;
}

StaticOptimizationResult MotorController::solveForTorque(const Vector5& q, const Vector5& qd,
                                                         const Vector5& tau) {
  const HumanHandles& h = m_internal->handles();
  h.setJointAngles(m_state, q);
  h.setJointSpeeds(m_state, qd);
  m_internal->system().realize(m_state, SimTK::Stage::Velocity);
  return solveAtCurrentState(tau);
}

StaticOptimizationResult MotorController::solveAtCurrentState(const Vector5& tau, bool warmStart) {
  const HumanHandles& h = m_internal->handles();
  StaticOptimizationInput in;
  if (warmStart && m_lastSolution.converged)
    in.warm_start << m_lastSolution.muscle_activation, m_lastSolution.torque_activation;
  std::array<MuscleKinematics, kNumMuscles> kin;
  h.calcMomentArmsAndKinematics(m_state, in.moment_arms, kin);
  const MomentArmMatrix& r = in.moment_arms;
  MuscleVector passive;
  for (int i = 0; i < kNumMuscles; ++i) {
    in.active_factor[i] = kin[static_cast<std::size_t>(i)].active_factor;
    passive[i] = kin[static_cast<std::size_t>(i)].passive_force;
  }
  in.max_torque = h.model().max_torque;
  in.reserve_max_torque = m_subject.reserve_max_torque;
  in.torque = tau - h.calcPassiveJointTorques(m_state) - r.transpose() * passive;
  return solveStaticOptimization(in);
}

StaticOptimizationResult MotorController::holdingSolution(const Vector5& q) {
  const HumanHandles& h = m_internal->handles();
  h.setJointAngles(m_state, q);
  h.setJointSpeeds(m_state, Vector5::Zero());
  m_internal->system().realize(m_state, SimTK::Stage::Velocity);
  const Vector5 tau = h.calcInverseDynamics(m_state, Vector5::Zero());
  return solveForTorque(q, Vector5::Zero(), tau);
}

HumanControls MotorController::update(const ArmSensing& s) {
  EXO_THROW_UNLESS(m_history.empty() || s.time > m_history.back().t,
                   "MotorController::update: time must increase, got {} after {}", s.time,
                   m_history.back().t);
  m_history.push_back({s.time, s.q, s.qd});
  const double keep = std::max(m_subject.sensory_delay, m_subject.reflex.delay) + 0.1;
  while (m_history.size() > 2 && m_history[1].t < s.time - keep) m_history.pop_front();

  const HumanHandles& h = m_internal->handles();
  const DesiredMotion d = m_motion.evaluate(s.time);
  // Delayed PD feedback (first, so that the internal state is left at the intended one, where
  // the feed-forward and the static optimisation are evaluated: one realize fewer).
  const Sample fb = delayed(s.time, m_subject.sensory_delay);
  const Vector5 w = 2 * kPi * m_params.natural_frequency;
  const Vector5 accFB = w.cwiseProduct(w).cwiseProduct(d.q - fb.q) +
                        2 * m_params.damping_ratio * w.cwiseProduct(d.qd - fb.qd);
  h.setJointAngles(m_state, fb.q);
  h.setJointSpeeds(m_state, fb.qd);
  m_internal->system().realize(m_state, SimTK::Stage::Velocity);
  const Vector5 tauFB = h.calcInverseDynamics(m_state, accFB) - h.calcInverseDynamics(m_state, Vector5::Zero());  // M(q_s) accFB
  // Feed-forward: inverse dynamics of its own arm along the intended motion.
  h.setJointAngles(m_state, d.q);
  h.setJointSpeeds(m_state, d.qd);
  m_internal->system().realize(m_state, SimTK::Stage::Velocity);
  const Vector5 tauFF = h.calcInverseDynamics(m_state, d.qdd);
  m_lastTremor = nextTremor();
  m_lastTorque = tauFF + tauFB + m_lastTremor;
  // Muscle geometry, force-length-velocity and passive torques are planned at the intended
  // state (the sensed one is a delay old and would lag the plan during motion).
  m_lastSolution = solveAtCurrentState(m_lastTorque, /*warmStart=*/true);

  HumanControls c;
  const double dt = m_params.control_period;
  for (int i = 0; i < kNumMuscles; ++i) {
    const double target = m_lastSolution.muscle_activation[i];
    double u = target;
    if (m_params.invert_activation_dynamics) {
      // a(dt) = u + (a0 - u) exp(-dt/tau) solved for u, with tau at the current activation.
      const MuscleParams& mp = m_subject.muscles[static_cast<std::size_t>(i)];
      const double a0 = std::clamp(s.muscle_activation[i], 0.0, 1.0);
      const double tau = target > a0 ? mp.activation_time_constant * (0.5 + 1.5 * a0)
                                     : mp.deactivation_time_constant / (0.5 + 1.5 * a0);
      const double e = std::exp(-dt / tau);
      u = (target - a0 * e) / (1 - e);
    }
    c.muscle_excitation[i] = std::clamp(u, 0.0, 1.0);
  }
  for (int k = 0; k < kNumTorqueActuators; ++k) {
    const double target = m_lastSolution.torque_activation[k];
    double u = target;
    if (m_params.invert_activation_dynamics) {
      const double e = std::exp(-dt / m_subject.torque_actuators[static_cast<std::size_t>(k)].time_constant);
      u = (target - s.torque_activation[k] * e) / (1 - e);
    }
    c.torque_excitation[k] = std::clamp(u, -1.0, 1.0);
  }
  c.reserve = m_lastSolution.reserve;
  // Velocity-dependent stretch reflex (spasticity): excitation added to muscles lengthening
  // faster than the threshold, as sensed after the reflex delay. Not compensated by the
  // static optimisation: it is involuntary.
  if (m_subject.reflex.enabled) {
    const Sample rs = delayed(s.time, m_subject.reflex.delay);
    h.setJointAngles(m_state, rs.q);
    h.setJointSpeeds(m_state, rs.qd);
    m_internal->system().realize(m_state, SimTK::Stage::Velocity);
    const MuscleVector v = h.calcMuscleLengtheningSpeeds(m_state);
    for (int i = 0; i < kNumMuscles; ++i) {
      const double vn = v[i] / m_subject.muscles[static_cast<std::size_t>(i)].optimal_fiber_length;
      const double extra = m_subject.reflex.gain * std::max(0.0, vn - m_subject.reflex.velocity_threshold);
      c.muscle_excitation[i] = std::clamp(c.muscle_excitation[i] + extra, 0.0, 1.0);
    }
  }
  return c;
}

}  // namespace exo::human
