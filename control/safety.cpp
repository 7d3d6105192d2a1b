#include "control/safety.h"

#include <cmath>

namespace exo::control {

namespace {
constexpr int kMaxSignals = 16;  // joints (<= 8) or load cells (cuffs and sensed load sites)

int severity(SafetyState s) { return static_cast<int>(s); }
}  // namespace

const char* toString(SafetyState s) {
  switch (s) {
    case SafetyState::kOk: return "ok";
    case SafetyState::kDegraded: return "degraded";
    case SafetyState::kStop: return "protective_stop";
  }
  return "?";
}

const std::vector<FieldBinding<SafetyParams>>& SafetyParams::table() {
  using P = SafetyParams;
  static const std::vector<FieldBinding<P>> t = {
      field("enabled", "-", 0.0, 1.0, &P::enabled, "1 = protective stop armed, 0 = off"),
      field("velocity_limit", "rad/s", 0.1, 100.0, &P::velocityLimit, "joint speed that triggers a stop"),
      field("cuff_force_limit", "N", 1.0, 1e4, &P::cuffForceLimit, "cuff force that triggers a stop"),
      field("range_margin", "rad", 0.0, 1.0, &P::rangeMargin, "excursion beyond a joint range that triggers a stop"),
      field("stop_damping", "N m s/rad", 0.0, 100.0, &P::stopDamping, "damping of the stop mode"),
      field("monitor", "-", 0.0, 1.0, &P::monitor, "1 = signal checks and fault state machine on, 0 = limits only"),
      field("load_cell_range", "N", 1.0, 1e5, &P::loadCellRange, "load-cell force beyond the transducer's range"),
      field("load_cell_rate", "N/s", 1.0, 1e8, &P::loadCellRate, "load-cell force change between readings"),
      field("sample_age", "s", 1e-4, 10.0, &P::sampleAge, "a reading older than this is stale"),
      field("freeze_samples", "-", 0.0, 1e6, &P::freezeSamples,
            "identical consecutive load-cell readings that mean frozen (0 = off)"),
      field("encoder_mismatch", "rad", 1e-5, 10.0, &P::encoderMismatch, "joint against motor-side encoder angle"),
      field("velocity_mismatch", "rad/s", 1e-3, 100.0, &P::velocityMismatch,
            "joint against motor-side encoder velocity"),
      field("torque_mismatch", "N m", 0.0, 1e3, &P::torqueMismatch, "reported against expected drive torque"),
      field("torque_mismatch_share", "-", 0.0, 10.0, &P::torqueMismatchShare,
            "share of the expected torque added to torque_mismatch"),
      field("torque_mismatch_samples", "-", 1.0, 1e6, &P::torqueMismatchSamples,
            "consecutive periods of torque mismatch that fire"),
      field("missed_cycles", "-", 1.0, 1e6, &P::missedCycles, "missed control periods in a row that degrade"),
      field("ramp_time", "s", 0.0, 10.0, &P::rampTime, "torque ramp into the degraded mode or the stop"),
      field("degraded_damping", "N m s/rad", 0.0, 100.0, &P::degradedDamping, "damping of the degraded mode"),
      field("observer_gain", "1/s", 0.0, 1e3, &P::observerGain, "momentum observer gain K_O (0 = observer off; 100 validated, docs/faults.md)"),
      field("observer_start", "s", 0.0, 1e3, &P::observerStart,
            "the observer starts at the first clean sample after this (the encoder velocity has settled)"),
      field("momentum_residual", "N m", 0.0, 1e3, &P::momentumResidual,
            "observer residual (torque the model does not explain) that fires"),
      field("momentum_residual_share", "-", 0.0, 10.0, &P::momentumResidualShare,
            "share of the reported drive torque added to momentum_residual"),
  };
  return t;
}

SafetyLayer::SafetyLayer(std::unique_ptr<Controller> inner, const SafetyParams& p, const ControllerSetup& setup,
                         const ExoParams& nominal)
    : m_inner(std::move(inner)), m_p(p), m_setup(setup), m_ranges(nominal.limits),
      m_actuator(nominal, setup.controlPeriod) {
  EXO_THROW_UNLESS(m_inner != nullptr, "safety layer needs a controller");
  EXO_THROW_UNLESS(static_cast<int>(m_ranges.size()) == setup.numJoints() &&
                       static_cast<int>(setup.jointNames.size()) == setup.numJoints(),
                   "safety layer: {} joint ranges and {} names for {} joints", m_ranges.size(), setup.jointNames.size(),
                   setup.numJoints());
  for (int i = 0; i < setup.numJoints(); ++i) m_passive.push_back(nominal.isPassive(i));
  m_events.reserve(32);
  m_transitions.reserve(4);
  m_fired.assign(static_cast<std::size_t>(kNumChecks * kMaxSignals), false);
  m_prevW.reserve(kMaxSignals);
  m_sameCount.reserve(kMaxSignals);
  reset();
}

void SafetyLayer::reset() {
  m_inner->reset();
  m_stop.reset();
  m_state = SafetyState::kOk;
  const int n = m_setup.numJoints();
  for (ExoVector* v : {&m_rampFrom, &m_lastOut, &m_expected, &m_lastQ}) v->setZero(n);
  m_actuator.reset();
  m_haveLast = false;
  m_prevW.clear();
  m_sameCount.clear();
  m_torqueCount.assign(static_cast<std::size_t>(n), 0);
  m_badEncoder.assign(static_cast<std::size_t>(n), false);
  m_driveOff.assign(static_cast<std::size_t>(n), false);
  m_observing = false;
  m_observedT = 0;
  m_momentumIntegral.setZero(n);
  m_residual.setZero(n);
  m_lastM.setZero(n, n);
  std::fill(m_fired.begin(), m_fired.end(), false);
  m_events.clear();
  m_transitions.clear();
  m_margins = {};
}

void SafetyLayer::enter(double t, SafetyState to, const std::string& cause) {
  if (severity(to) <= severity(m_state)) return;
  m_transitions.push_back({t, m_state, to, cause, t + m_p.rampTime});
  m_state = to;
  m_modeStart = t;
  m_rampFrom = m_lastOut;
  if (to == SafetyState::kStop && !m_stop) m_stop = SafetyStop{t, cause};
}

void SafetyLayer::fire(double t, Check check, int signal, const std::string& signalName, const std::string& cause,
                       SafetyState to) {
  const auto slot = static_cast<std::size_t>(check * kMaxSignals + std::min(signal, kMaxSignals - 1));
  if (m_fired[slot]) return;
  m_fired[slot] = true;
  static const char* const names[kNumChecks] = {
      "load_cell_nan", "load_cell_stale", "load_cell_range", "load_cell_rate", "load_cell_frozen", "encoder_nan",
      "encoder_stale", "encoder_mismatch", "encoder_velocity_mismatch", "actuator_mismatch", "momentum_residual",
      "missed_cycles",
      "velocity_limit", "range_limit", "cuff_force_limit"};
  enter(t, to, cause);
  m_events.push_back({t, names[check], signalName, cause, m_state});
}

bool SafetyLayer::checkSignals(const Observation& obs) {
  const double t = obs.t;
  const double dt = m_setup.controlPeriod;
  const int n = m_setup.numJoints();
  bool clean = true;
  double gap = dt;
  // Timing: the instants the layer ran at. A gap means the loop missed cycles; the drives held the
  // last command meanwhile, so the actuator model goes on with it.
  if (m_haveLast) {
    gap = t - m_lastT;
    const long missed = std::lround(gap / dt) - 1;
    if (missed > 0) {
      for (long k = 0; k < missed; ++k) m_expected = m_actuator.update(m_lastOut);
      if (m_p.monitor > 0.5)
        fire(t, kMissedCycles, 0, "control_loop", fmt::format("{} control periods missed before t = {:.4f} s", missed, t),
             missed >= std::lround(m_p.missedCycles) ? SafetyState::kDegraded : m_state);
    }
  }
  const bool monitor = m_p.monitor > 0.5;
  // Load cells.
  if (m_prevW.size() != obs.cuffs.size()) {
    m_prevW.assign(obs.cuffs.size(), Vector6::Constant(std::numeric_limits<double>::quiet_NaN()));
    m_sameCount.assign(obs.cuffs.size(), 0);
  }
  for (std::size_t c = 0; c < obs.cuffs.size(); ++c) {
    const CuffMeasurement& m = obs.cuffs[c];
    const int sig = static_cast<int>(c);
    if (!m.w_C.allFinite()) {
      fire(t, kLoadCellNan, sig, m.name, fmt::format("load cell {} reads a non-finite value", m.name),
           SafetyState::kDegraded);
      clean = false;
      continue;
    }
    if (!monitor) continue;
    const double f = m.w_C.tail<3>().norm();
    if (std::isfinite(m.stamp)) {
      const double age = t - m.stamp;
      m_margins.sampleAge = std::max(m_margins.sampleAge, age / m_p.sampleAge);
      if (age > m_p.sampleAge)
        fire(t, kLoadCellStale, sig, m.name,
             fmt::format("load cell {} sample is {:.1f} ms old > {:.1f} ms", m.name, 1e3 * age, 1e3 * m_p.sampleAge),
             SafetyState::kDegraded);
    }
    if (f > m_p.loadCellRange)
      fire(t, kLoadCellRange, sig, m.name,
           fmt::format("load cell {} force {:.3g} N beyond the transducer's {:.3g} N", m.name, f, m_p.loadCellRange),
           SafetyState::kDegraded);
    const Vector6& prev = m_prevW[c];
    if (prev.allFinite()) {
      const double rate = (m.w_C.tail<3>() - prev.tail<3>()).norm() / gap;
      m_margins.loadCellRate = std::max(m_margins.loadCellRate, rate / m_p.loadCellRate);
      if (rate > m_p.loadCellRate)
        fire(t, kLoadCellRate, sig, m.name,
             fmt::format("load cell {} force changes at {:.3g} N/s > {:.3g} N/s", m.name, rate, m_p.loadCellRate),
             SafetyState::kDegraded);
      // A live transducer's noise never repeats all six channels; only stamped readings (from
      // the sensor model, not made by hand) are judged.
      if (m_p.freezeSamples > 0 && std::isfinite(m.stamp)) {
        m_sameCount[c] = m.w_C == prev ? m_sameCount[c] + 1 : 0;
        m_margins.frozen = std::max(m_margins.frozen, (m_sameCount[c] + 1) / m_p.freezeSamples);
        if (m_sameCount[c] + 1 >= m_p.freezeSamples)
          fire(t, kLoadCellFrozen, sig, m.name,
               fmt::format("load cell {} repeats the same reading {} times", m.name, m_sameCount[c] + 1),
               SafetyState::kDegraded);
      }
    }
    m_prevW[c] = m.w_C;
  }
  if (!obs.tauInt.allFinite()) clean = false;
  // Encoders.
  const bool motor = obs.motorQ.size() == n && obs.motorQdot.size() == n;
  for (int i = 0; i < n; ++i) {
    const std::string& joint = m_setup.jointNames[static_cast<std::size_t>(i)];
    if (!std::isfinite(obs.q[i]) || !std::isfinite(obs.qdot[i])) {
      m_badEncoder[static_cast<std::size_t>(i)] = true;
      fire(t, kEncoderNan, i, joint, fmt::format("encoder {} reads a non-finite value", joint), SafetyState::kStop);
      clean = false;
      continue;
    }
    if (!monitor || !motor) continue;
    const double dq = std::abs(obs.q[i] - obs.motorQ[i]), dv = std::abs(obs.qdot[i] - obs.motorQdot[i]);
    m_margins.encoderMismatch = std::max(m_margins.encoderMismatch, dq / m_p.encoderMismatch);
    m_margins.velocityMismatch = std::max(m_margins.velocityMismatch, dv / m_p.velocityMismatch);
    if (dq > m_p.encoderMismatch) {
      m_badEncoder[static_cast<std::size_t>(i)] = true;
      fire(t, kEncoderMismatch, i, joint,
           fmt::format("encoder {} reads {:.4g} rad, its motor encoder {:.4g} rad", joint, obs.q[i], obs.motorQ[i]),
           SafetyState::kStop);
    } else if (dv > m_p.velocityMismatch) {
      m_badEncoder[static_cast<std::size_t>(i)] = true;
      fire(t, kEncoderVelocityMismatch, i, joint,
           fmt::format("encoder {} velocity {:.3g} rad/s, its motor encoder's {:.3g} rad/s", joint, obs.qdot[i],
                       obs.motorQdot[i]),
           SafetyState::kStop);
    }
  }
  if (monitor && std::isfinite(obs.encoderStamp) && t - obs.encoderStamp > m_p.sampleAge)
    fire(t, kEncoderStale, 0, "encoders",
         fmt::format("encoder sample is {:.1f} ms old > {:.1f} ms", 1e3 * (t - obs.encoderStamp), 1e3 * m_p.sampleAge),
         SafetyState::kDegraded);
  // Actuators: the torque each drive reports for the last period against the nominal actuator
  // model's response to the commands sent.
  if (monitor && m_haveLast && obs.uMeasured.size() == n) {
    for (int i = 0; i < n; ++i) {
      const double err = std::abs(obs.uMeasured[i] - m_expected[i]);
      const double tol = m_p.torqueMismatch + m_p.torqueMismatchShare * std::abs(m_expected[i]);
      m_margins.torqueMismatch = std::max(m_margins.torqueMismatch, tol > 0 ? err / tol : 0.0);
      int& count = m_torqueCount[static_cast<std::size_t>(i)];
      count = err > tol ? count + 1 : 0;
      if (count >= m_p.torqueMismatchSamples) {
        const std::string& joint = m_setup.jointNames[static_cast<std::size_t>(i)];
        fire(t, kActuatorMismatch, i, joint,
             fmt::format("drive {} reports {:.3g} N m, expected {:.3g} N m", joint, obs.uMeasured[i], m_expected[i]),
             SafetyState::kStop);
      }
    }
  }
  if (monitor && clean && m_p.observerGain > 0 && m_state == SafetyState::kOk && t >= m_p.observerStart &&
      obs.uMeasured.size() == n)
    observeMomentum(obs);
  // Limits, on the signals that passed.
  for (int i = 0; i < n; ++i) {
    if (m_badEncoder[static_cast<std::size_t>(i)]) continue;
    const auto& r = m_ranges[static_cast<std::size_t>(i)];
    const std::string& joint = m_setup.jointNames[static_cast<std::size_t>(i)];
    if (std::abs(obs.qdot[i]) > m_p.velocityLimit)
      fire(t, kVelocityLimit, i, joint,
           fmt::format("joint {} ({}) speed {:.3g} rad/s > {:.3g} rad/s", i, joint, obs.qdot[i], m_p.velocityLimit),
           SafetyState::kStop);
    else if (obs.q[i] < r.lower - m_p.rangeMargin || obs.q[i] > r.upper + m_p.rangeMargin)
      fire(t, kRangeLimit, i, joint,
           fmt::format("joint {} ({}) angle {:.3g} rad outside [{:.3g}, {:.3g}]", i, joint, obs.q[i],
                       r.lower - m_p.rangeMargin, r.upper + m_p.rangeMargin),
           SafetyState::kStop);
  }
  for (std::size_t c = 0; c < obs.cuffs.size(); ++c) {
    const CuffMeasurement& m = obs.cuffs[c];
    const double f = m.w_C.tail<3>().norm();
    if (std::isfinite(f) && f > m_p.cuffForceLimit)
      fire(t, kCuffForceLimit, static_cast<int>(c), m.name,
           fmt::format("cuff {} force {:.3g} N > {:.3g} N", m.name, f, m_p.cuffForceLimit), SafetyState::kStop);
  }
  m_haveLast = true;
  m_lastT = t;
  return clean;
}

void SafetyLayer::observeMomentum(const Observation& obs) {
  // p = M(q) q', and p' = u + tau_int + C(q, q')^T q' - G(q) - f(q'). With M' = C + C^T,
  // C^T q' = M' q' - C q', M' by the difference of the last two samples' M. The residual
  // r = K_O (p - integral of (u + tau_int + C^T q' - G - f + r)) follows the torque the model
  // does not explain with the lag 1/K_O, without an acceleration (De Luca & Mattone 2003).
  const ExoDynamics& model = *m_setup.model;
  const ExoMatrix M = model.calcMassMatrix(obs.q);
  const ExoVector p = M * obs.qdot;
  if (!m_observing) {  // the first clean sample starts the observer with r = 0
    m_momentumIntegral = p;
    m_residual.setZero();
    m_lastM = M;
    m_observing = true;
    m_observedT = obs.t;
    return;
  }
  const double dt = obs.t - m_observedT;  // a period, or more after missed cycles
  m_observedT = obs.t;
  const ExoVector ctq = ((M - m_lastM) / dt) * obs.qdot - model.calcCoriolis(obs.q, obs.qdot);
  m_lastM = M;
  m_momentumIntegral +=
      dt * (obs.uMeasured + obs.tauInt + ctq - model.calcGravity(obs.q) - model.calcFriction(obs.qdot) + m_residual);
  m_residual = m_p.observerGain * (p - m_momentumIntegral);
  for (int i = 0; i < m_residual.size(); ++i) {
    if (m_passive[static_cast<std::size_t>(i)]) continue;  // no drive to judge; its own spring and damper
    const double tol = m_p.momentumResidual + m_p.momentumResidualShare * std::abs(obs.uMeasured[i]);
    const double r = std::abs(m_residual[i]);
    m_margins.momentumResidual = std::max(m_margins.momentumResidual, tol > 0 ? r / tol : 0.0);
    if (r > tol) {
      const std::string& joint = m_setup.jointNames[static_cast<std::size_t>(i)];
      m_driveOff[static_cast<std::size_t>(i)] = true;
      fire(obs.t, kMomentumResidual, i, joint,
           fmt::format("joint {} moves as if {:.3g} N m acted beyond the drive's reported {:.3g} N m", joint,
                       m_residual[i], obs.uMeasured[i]),
           SafetyState::kStop);
    }
  }
}

ExoVector SafetyLayer::modeTorque(const Observation& obs) {
  // The encoders the layer still trusts: a faulty joint encoder's motor-side one, else the last
  // finite reading at rest.
  ExoVector q = obs.q, qd = obs.qdot;
  const bool motor = obs.motorQ.size() == q.size() && obs.motorQdot.size() == q.size();
  for (int i = 0; i < q.size(); ++i) {
    if (!m_badEncoder[static_cast<std::size_t>(i)] && std::isfinite(q[i]) && std::isfinite(qd[i])) continue;
    if (motor && std::isfinite(obs.motorQ[i]) && std::isfinite(obs.motorQdot[i])) {
      q[i] = obs.motorQ[i], qd[i] = obs.motorQdot[i];
    } else {
      q[i] = m_lastQ[i], qd[i] = 0;
    }
  }
  m_lastQ = q;
  const double D = m_state == SafetyState::kStop ? m_p.stopDamping : m_p.degradedDamping;
  return m_setup.model->calcGravity(q) - D * qd;
}

ExoVector SafetyLayer::update(const Observation& obs) {
  if (m_p.enabled <= 0.5) return saturate(m_inner->update(obs), m_setup.torqueLimit);
  const bool clean = checkSignals(obs);
  ExoVector u;
  if (m_state == SafetyState::kOk && clean) {
    u = saturate(m_inner->update(obs), m_setup.torqueLimit);
    for (int i = 0; i < u.size(); ++i)
      if (std::isfinite(obs.q[i])) m_lastQ[i] = obs.q[i];
  } else {
    if (m_state == SafetyState::kOk) enter(obs.t, SafetyState::kDegraded, "non-finite interaction torque");
    const double s = m_p.rampTime > 0 ? std::min(1.0, (obs.t - m_modeStart) / m_p.rampTime) : 1.0;
    u = saturate((1.0 - s) * m_rampFrom + s * modeTorque(obs), m_setup.torqueLimit);
    // A drive that is no longer trusted (it may push the wrong way) is switched off at once, a
    // safe torque off; the others ramp into the mode.
    for (int i = 0; i < u.size(); ++i)
      if (m_driveOff[static_cast<std::size_t>(i)]) u[i] = 0;
  }
  m_lastOut = u;
  m_expected = m_actuator.update(u);
  return u;
}

}  // namespace exo::control
