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

IntendedMotion& IntendedMotion::recorded(std::shared_ptr<const RecordedTrajectory> r) {
  EXO_THROW_UNLESS(r != nullptr, "recorded motion: no trajectory");
  Vector5 end = m_end;
  Vector5 q, qd, qdd;
  r->evaluate(r->duration(), q, qd, qdd);
  for (int j = 0; j < kNumJoints; ++j)
    if (r->driven()[static_cast<std::size_t>(j)]) end[j] = q[j];
  Segment seg{Segment::Kind::kRecorded, m_t, r->duration(), m_end, end, 0, 0, 0, std::move(r)};
  m_segments.push_back(std::move(seg));
  m_t += m_segments.back().duration;
  m_end = end;
  return *this;
}

double IntendedMotion::duration() const { return m_t; }

// --- RecordedTrajectory -----------------------------------------------------------------------

RecordedTrajectory::RecordedTrajectory(std::vector<double> t, std::vector<Vector5> q,
                                       std::array<bool, kNumJoints> driven)
    : m_t(std::move(t)), m_q(std::move(q)), m_driven(driven) {
  EXO_THROW_UNLESS(m_t.size() >= 2 && m_t.size() == m_q.size(),
                   "recorded motion: expected at least 2 samples with a posture each, got {} times "
                   "and {} postures", m_t.size(), m_q.size());
  const double t0 = m_t.front();
  for (double& x : m_t) x -= t0;
  for (std::size_t i = 1; i < m_t.size(); ++i)
    EXO_THROW_UNLESS(m_t[i] > m_t[i - 1], "recorded motion: times must increase (sample {} at {} s "
                     "after {} s)", i, m_t[i] + t0, m_t[i - 1] + t0);
  for (const Vector5& x : m_q)
    EXO_THROW_UNLESS(x.allFinite(), "recorded motion: non-finite joint angle");
  // Natural cubic spline per joint: tridiagonal system for the second derivatives (Thomas
  // algorithm), zero at both ends.
  const std::size_t n = m_t.size();
  m_m.assign(n, Vector5::Zero());
  if (n > 2) {
    std::vector<double> c(n, 0.0);
    std::vector<Vector5> d(n, Vector5::Zero());
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = m_t[i] - m_t[i - 1], h1 = m_t[i + 1] - m_t[i];
      const Vector5 rhs = 6.0 * ((m_q[i + 1] - m_q[i]) / h1 - (m_q[i] - m_q[i - 1]) / h0);
      const double b = 2.0 * (h0 + h1) - h0 * c[i - 1];
      c[i] = h1 / b;
      d[i] = (rhs - h0 * d[i - 1]) / b;
    }
    for (std::size_t i = n - 2; i >= 1; --i) m_m[i] = d[i] - c[i] * m_m[i + 1];
  }
}

void RecordedTrajectory::evaluate(double t, Vector5& q, Vector5& qd, Vector5& qdd) const {
  t = std::clamp(t, 0.0, m_t.back());
  const std::size_t i = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(m_t.begin(), m_t.end(), t) - m_t.begin()), m_t.size() - 1) - 1;
  const double h = m_t[i + 1] - m_t[i], a = (m_t[i + 1] - t) / h, b = (t - m_t[i]) / h;
  const Vector5& m0 = m_m[i];
  const Vector5& m1 = m_m[i + 1];
  q = a * m_q[i] + b * m_q[i + 1] + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0);
  qd = (m_q[i + 1] - m_q[i]) / h + ((1 - 3 * a * a) * m0 + (3 * b * b - 1) * m1) * (h / 6.0);
  qdd = a * m0 + b * m1;
  for (int j = 0; j < kNumJoints; ++j)
    if (!m_driven[static_cast<std::size_t>(j)]) q[j] = qd[j] = qdd[j] = 0.0;
}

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
    case Segment::Kind::kRecorded: {
      Vector5 q, qd, qdd;
      seg->recorded->evaluate(tl, q, qd, qdd);
      d.q = seg->from;
      for (int j = 0; j < kNumJoints; ++j)
        if (seg->recorded->driven()[static_cast<std::size_t>(j)]) {
          d.q[j] = q[j];
          d.qd[j] = qd[j];
          d.qdd[j] = qdd[j];
        }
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
    : m_subject((validate(subject), subject)), m_motion(std::move(motion)), m_params(params), m_arm(m_subject) {
  EXO_THROW_UNLESS(m_params.control_period > 0, "control_period must be > 0 s, got {}",
                   m_params.control_period);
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
  m_noiseA = std::exp(-2 * kPi * kMotorNoiseBandwidth * m_params.control_period);
  reset();
}

void MotorController::reset() {
  m_history.clear();
  m_lastSolution = {};
  m_lastTorque.setZero();
  m_lastTremor.setZero();
  m_estimate.setZero();
  m_rng = makeRng(m_subject.tremor.seed, 0x7E3E0);
  for (auto& b : m_bq) b.fill(0.0);
  m_lastCocontraction = 0;
  m_noiseRng = makeRng(m_params.noise_seed, 0x40A15E);
  m_noise.setZero();
  m_efferenceCopy.setZero();
  m_haveEfferenceCopy = false;
}

double MotorController::cocontractionAt(double t) const {
  const double c = m_params.cocontraction ? m_params.cocontraction(t) : m_subject.cocontraction;
  return std::isfinite(c) ? std::clamp(c, 0.0, 1.0) : 0.0;
}

void MotorController::nextMotorNoise() {
  // AR(1): n_k = a n_{k-1} + sqrt(1 - a^2) w_k has unit variance at every step when n_0 ~ N(0, 1).
  const bool first = !m_haveEfferenceCopy;
  const double b = std::sqrt(1 - m_noiseA * m_noiseA);
  for (int i = 0; i < kNumActivations; ++i) {
    const double w = sampleNormal(m_noiseRng);
    m_noise[i] = first ? w : m_noiseA * m_noise[i] + b * w;
  }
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
                                                         const Vector5& tau, double cocontraction) {
  m_arm.setConfiguration(q, qd);
  return solveConverged(tau, m_arm.calcPassiveJointTorques(), cocontraction);
}

StaticOptimizationResult MotorController::solveConverged(const Vector5& tau, const Vector5& passiveJointTorque,
                                                         double cocontraction) {
  StaticOptimizationResult so = solveAtCurrentState(tau, passiveJointTorque, cocontraction);
  // Compliant tendon: re-solve with the tangent at the solution's own activations until they
  // stop changing (a fixed point: the muscles then make exactly the planned force).
  for (int it = 0; m_subject.tendon == TendonModel::kCompliant && it < kMaxLinearisationIterations; ++it) {
    const MuscleVector a = so.muscle_activation;
    so = solveAtCurrentState(tau, passiveJointTorque, cocontraction, false, &a);
    if ((so.muscle_activation - a).cwiseAbs().maxCoeff() < 1e-12) break;
  }
  return so;
}

StaticOptimizationResult MotorController::solveAtCurrentState(const Vector5& tau,
                                                              const Vector5& passiveJointTorque,
                                                              double cocontraction, bool warmStart,
                                                              const MuscleVector* linearisationActivation) {
  StaticOptimizationInput in;
  EXO_THROW_UNLESS(cocontraction >= 0 && cocontraction <= 1, "co-contraction level must be in [0, 1], got {}",
                   cocontraction);
  in.cocontraction_activation = cocontraction * kMaxCocontractionActivation;
  if (warmStart && m_lastSolution.converged)
    in.warm_start << m_lastSolution.muscle_activation, m_lastSolution.torque_activation;
  std::array<MuscleKinematics, kNumMuscles> kin;
  MuscleVector passive;
  if (m_subject.tendon == TendonModel::kRigid) {
    m_arm.calcMomentArmsAndKinematics(in.moment_arms, kin);
    for (int i = 0; i < kNumMuscles; ++i) {
      in.active_factor[i] = kin[static_cast<std::size_t>(i)].active_factor;
      passive[i] = kin[static_cast<std::size_t>(i)].passive_force;
    }
  } else {
    // Compliant tendon: the tendon force F(a) of the fibre-tendon equilibrium is not linear in
    // a. Static optimisation gets its tangent at a_s, the activation this solution is expected
    // near (the previous period's: exact when the plan does not move, second order in the
    // change when it does): F(a) ~ F(a_s) + F'(a_s) (a - a_s).
    MuscleVector L, v;
    m_arm.calcMomentArmsAndKinematics(in.moment_arms, kin, &L, &v);
    const MuscleVector as = (linearisationActivation ? *linearisationActivation
                             : warmStart && m_lastSolution.converged ? m_lastSolution.muscle_activation
                                                                     : MuscleVector::Constant(kDefaultLinearisationActivation))
                                .cwiseMax(0.0)
                                .cwiseMin(1.0);
    for (int i = 0; i < kNumMuscles; ++i) {
      const MuscleKinematics k = calcCompliantMuscleKinematics(
          m_subject.muscles[static_cast<std::size_t>(i)], m_subject.curves, m_arm.model().max_force[i], L[i], v[i], as[i]);
      in.active_factor[i] = k.force_activation_slope;
      passive[i] = as[i] * k.active_factor + k.passive_force - as[i] * k.force_activation_slope;
    }
  }
  const MomentArmMatrix& r = in.moment_arms;
  in.max_torque = m_arm.model().max_torque;
  in.reserve_max_torque = m_subject.reserve_max_torque;
  in.torque = tau - passiveJointTorque - r.transpose() * passive;
  return solveStaticOptimization(in);
}

StaticOptimizationResult MotorController::holdingSolution(const Vector5& q) {
  m_arm.setConfiguration(q, Vector5::Zero());
  const Vector5 tau = m_arm.calcInverseDynamics(Vector5::Zero());
  return solveConverged(tau, m_arm.calcPassiveJointTorques(), cocontractionAt(0.0));
}

Vector5 MotorController::estimateCurrentPosture(const Sample& sensed) const {
  // Forward model over the sensory delay (first order): p = q_s + d q'_s.
  Vector5 p = sensed.q + m_subject.sensory_delay * sensed.qd;
  // Keep the internal model off the shoulder Euler singularity (abduction +-pi/2).
  p[1] = std::clamp(p[1], -kMaxEstimatedAbduction, kMaxEstimatedAbduction);
  return p;
}

HumanControls MotorController::update(const ArmSensing& s) {
  EXO_THROW_UNLESS(m_history.empty() || s.time > m_history.back().t,
                   "MotorController::update: time must increase, got {} after {}", s.time,
                   m_history.back().t);
  m_history.push_back({s.time, s.q, s.qd});
  const double keep = std::max(m_subject.sensory_delay, m_subject.reflex.delay) + 0.1;
  while (m_history.size() > 2 && m_history[1].t < s.time - keep) m_history.pop_front();

  const DesiredMotion d = m_motion.evaluate(s.time);
  // Delayed PD feedback on the sensed state of one sensory delay ago, compared with what was
  // intended for that same instant (the expected sensory consequence of the plan): comparing it
  // with the current intention instead would see an error of q'_d d in any movement tracked
  // perfectly.
  const Sample fb = delayed(s.time, m_subject.sensory_delay);
  const DesiredMotion then = m_motion.evaluate(s.time - m_subject.sensory_delay);
  const Vector5 w = 2 * kPi * m_subject.feedback.natural_frequency;
  const Vector5 accFB = w.cwiseProduct(w).cwiseProduct(then.q - fb.q) +
                        2 * m_subject.feedback.damping_ratio * w.cwiseProduct(then.qd - fb.qd);
  // The internal model is evaluated at the estimated current posture m_estimate (the sensed
  // one carried forward over the delay) with the intended joint speeds: the inverse dynamics
  // (gravity where the arm is, M(p) for the feedback), the muscles' moment arms, force-length
  // factors and passive forces. Muscles then deliver the requested torque where the arm is, not
  // only at q_d: planned at q_d, their torque at fixed activation changes with the posture (for
  // arm26's via-point paths, with a negative stiffness at some shoulder postures) and so does
  // gravity's, and a delayed PD loop cannot hold against that. The muscles' force-velocity
  // factors use the intended speeds and the passive joint torques the intended state, so both
  // keep acting as intrinsic damping and stiffness.
  // The short-range stiffness reference: the musculotendon lengths of the intended posture.
  m_arm.setConfiguration(d.q, Vector5::Zero());
  const MuscleVector referenceLength = m_arm.calcMuscleLengths();
  m_estimate = estimateCurrentPosture(fb);
  m_arm.setConfiguration(m_estimate, d.qd);
  const Vector5 tauFF = m_arm.calcInverseDynamics(d.qdd);
  const Vector5 tauFB = m_arm.calcInverseDynamics(d.qdd + accFB) - tauFF;  // M(p) accFB
  m_lastTremor = nextTremor();
  m_lastTorque = tauFF + tauFB + m_lastTremor;
  Vector5 passiveJoint;
  for (int j = 0; j < kNumJoints; ++j)
    passiveJoint[j] = calcPassiveJointTorque(m_subject.joints[static_cast<std::size_t>(j)], d.q[j], d.qd[j]);
  m_lastCocontraction = cocontractionAt(s.time);
  m_lastSolution = solveAtCurrentState(m_lastTorque, passiveJoint, m_lastCocontraction, /*warmStart=*/true);

  // With motor noise the activation-dynamics inversion starts from the efference copy (the
  // activations the noise-free commands give), since the noise is not sensed; without it, from
  // the plant's activations.
  const bool noisy = m_subject.motor_noise > 0;
  if (noisy) {
    if (!m_haveEfferenceCopy) m_efferenceCopy << s.muscle_activation, s.torque_activation;
    nextMotorNoise();
    m_haveEfferenceCopy = true;
  }
  HumanControls c;
  const double dt = m_params.control_period;
  for (int i = 0; i < kNumMuscles; ++i) {
    const double target = m_lastSolution.muscle_activation[i];
    double u = target;
    const double a0 = std::clamp(noisy ? m_efferenceCopy[i] : s.muscle_activation[i], 0.0, 1.0);
    const MuscleParams& mp = m_subject.muscles[static_cast<std::size_t>(i)];
    const double tau = target > a0 ? mp.activation_time_constant * (0.5 + 1.5 * a0)
                                   : mp.deactivation_time_constant / (0.5 + 1.5 * a0);
    const double e = std::exp(-dt / tau);
    // a(dt) = u + (a0 - u) exp(-dt/tau) solved for u, with tau at the current activation.
    if (m_params.invert_activation_dynamics) u = (target - a0 * e) / (1 - e);
    c.muscle_excitation[i] = std::clamp(u, 0.0, 1.0);
    if (noisy) {
      m_efferenceCopy[i] = c.muscle_excitation[i] + (a0 - c.muscle_excitation[i]) * e;
      // Signal-dependent noise (Harris & Wolpert 1998): SD = motor_noise x the excitation.
      c.muscle_excitation[i] =
          std::clamp(c.muscle_excitation[i] * (1 + m_subject.motor_noise * m_noise[i]), 0.0, 1.0);
    }
  }
  for (int k = 0; k < kNumTorqueActuators; ++k) {
    const double target = m_lastSolution.torque_activation[k];
    double u = target;
    const double a0 = noisy ? m_efferenceCopy[kNumMuscles + k] : s.torque_activation[k];
    const double e = std::exp(-dt / m_subject.torque_actuators[static_cast<std::size_t>(k)].time_constant);
    if (m_params.invert_activation_dynamics) u = (target - a0 * e) / (1 - e);
    c.torque_excitation[k] = std::clamp(u, -1.0, 1.0);
    if (noisy) {
      m_efferenceCopy[kNumMuscles + k] = c.torque_excitation[k] + (a0 - c.torque_excitation[k]) * e;
      c.torque_excitation[k] = std::clamp(
          c.torque_excitation[k] + m_subject.motor_noise * std::abs(c.torque_excitation[k]) * m_noise[kNumMuscles + k],
          -1.0, 1.0);
    }
  }
  c.torque_cocontraction.setConstant(m_lastCocontraction * kMaxCocontractionActivation);
  c.reserve = m_lastSolution.reserve;
  c.has_reference = true;
  c.reference_length = referenceLength;
  c.reference_angle = d.q;
  // Velocity-dependent stretch reflex (spasticity): excitation added to muscles lengthening
  // faster than the threshold, as sensed after the reflex delay. Not compensated by the
  // static optimisation: it is involuntary.
  if (m_subject.reflex.enabled) {
    const Sample rs = delayed(s.time, m_subject.reflex.delay);
    m_arm.setConfiguration(rs.q, rs.qd);
    const MuscleVector v = m_arm.calcMuscleLengtheningSpeeds();
    for (int i = 0; i < kNumMuscles; ++i) {
      if (!m_subject.reflex.muscles[static_cast<std::size_t>(i)]) continue;
      const double vn = v[i] / m_subject.muscles[static_cast<std::size_t>(i)].optimal_fiber_length;
      const double extra = m_subject.reflex.gain * std::max(0.0, vn - m_subject.reflex.velocity_threshold);
      c.muscle_excitation[i] = std::clamp(c.muscle_excitation[i] + extra, 0.0, 1.0);
    }
  }
  return c;
}

}  // namespace exo::human
