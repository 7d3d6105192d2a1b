#include "scenarios/run/run_metrics.h"

#include <algorithm>
#include <cmath>

namespace exo::scenarios {

// Each add() below repeats, term for term, the expression of its batch function in
// scenarios/reports/metrics.cpp (and fault_metrics.cpp): same operands, same order, so the sums
// round alike.

namespace {

/// a b rounded to a double: the compiler may not fuse it into the add that follows.
double roundedProduct(double a, double b) {
  volatile double p = a * b;
  return p;
}

}  // namespace

void BatchProductSum::add(double a, double b) {
  if (m_pending == kBatchTail - 1) {  // the oldest pending term is not in the tail: rounded product
    m_sum = m_sum + roundedProduct(m_a[0], m_b[0]);
    for (long i = 1; i < m_pending; ++i) m_a[i - 1] = m_a[i], m_b[i - 1] = m_b[i];
    --m_pending;
  }
  m_a[m_pending] = a;
  m_b[m_pending] = b;
  ++m_pending;
  ++m_count;
}

double BatchProductSum::value() const {
  double sum = m_sum;
  const long fused = m_count % kBatchTail;  // the scalar tail's terms, the last ones
  for (long i = 0; i < m_pending; ++i)
    sum = i >= m_pending - fused ? std::fma(m_a[i], m_b[i], sum) : sum + roundedProduct(m_a[i], m_b[i]);
  return sum;
}

double rmsOf(const TrapezoidSum& s) { return s.span() > 0 ? std::sqrt(s.value() / s.span()) : 0.0; }

void ErrorAccumulator::add(double t, const ExoVector& e) {
  const double sq = e.squaredNorm();
  m_ise.add(t, sq);
  m_itse.add(t, t * sq);
}

ErrorMetrics ErrorAccumulator::result() const {
  ErrorMetrics m;
  m.ise = m_ise.value();
  m.itse = m_itse.value();
  m.acm = rmsOf(m_ise);
  return m;
}

void ChatteringAccumulator::add(double t, const ExoVector& u) {
  // Sample j adds the term of sample j - 1: the last sample's term is never in the mean.
  if (m_n >= 2) {
    m_sum += (m_u1 - m_u2).cwiseAbs().sum() / (m_t1 - m_t2);
    ++m_terms;
  }
  m_u2 = m_u1;
  m_t2 = m_t1;
  m_u1 = u;
  m_t1 = t;
  ++m_n;
}

double ChatteringAccumulator::result() const {
  if (m_n < 3) return 0.0;
  return m_sum / static_cast<double>(m_terms);
}

void ForceAccumulator::add(double t, const Vector3& f) {
  m_ise.add(t, f.squaredNorm());
  m_peak = std::max(m_peak, f.norm());
}

ForceMetrics ForceAccumulator::result() const { return {m_ise.value(), rmsOf(m_ise), m_peak}; }

void StressAccumulator::add(double t, double x) {
  m_sq.add(t, x * x);
  m_peak = std::max(m_peak, x);
  m_above1.add(t, x > m_discomfort ? 1.0 : 0.0);
  m_above2.add(t, x > m_pain ? 1.0 : 0.0);
}

StressMetrics StressAccumulator::result() const {
  return {rmsOf(m_sq), m_peak, m_above1.value(), m_above2.value()};
}

void RmsDifferenceAccumulator::add(double t, const Vector5& a, const Vector5& b) { m_sq.add(t, (a - b).squaredNorm()); }

RunMetrics::RunMetrics(const RunLayout& layout, const coupling::ComfortThresholds& comfort, bool withHuman,
                       const std::vector<coupling::FaultSpec>& faults, const std::vector<JointRange>& exoRanges)
    : m_withHuman(withHuman), m_ranges(exoRanges) {
  m_cuffForce.resize(layout.cuffNames.size());
  for (std::size_t c = 0; c < layout.cuffNames.size(); ++c) {
    m_pressure.emplace_back(comfort.pressureDiscomfort, comfort.pressurePain);
    m_shear.emplace_back(comfort.shearDiscomfort, comfort.shearPain);
  }
  for (const coupling::FaultSpec& f : faults) {
    FaultWindow w;
    w.at = f.at;
    m_faults.push_back(w);
  }
}

void RunMetrics::add(const RunSample& s) {
  if (m_n == 0) m_tFirst = s.t;
  m_tLast = s.t;
  m_error.add(s.t, s.tauTrue);
  m_measured.add(s.t, s.tauMeasured);
  m_ce.add(s.t, s.uApplied.squaredNorm());
  m_chattering.add(s.t, s.uCommand);
  m_muscles.add(s.t, s.activationSq);
  m_torqueActuators.add(s.t, s.torqueActivationSq);
  m_reserves.add(s.t, s.reserveSq);
  m_reserveTorque.add(s.t, s.reserveTorque);
  m_humanTorque.add(s.t, s.humanTorque);
  m_tracking.add(s.t, s.humanQ, s.desiredQ);
  m_intentionMax = std::max(m_intentionMax, (s.humanQ - s.desiredQ).cwiseAbs().maxCoeff());
  if (s.hasCuffs) {
    for (std::size_t c = 0; c < m_cuffForce.size(); ++c) {
      m_cuffForce[c].add(s.t, s.cuffForce[c]);
      m_pressure[c].add(s.t, s.cuffPressure[c]);
      m_shear[c].add(s.t, s.cuffShear[c]);
    }
    m_nullSpace.add(s.t, Vector3(s.nullSpaceForce, 0.0, 0.0));  // as calcRunSummary's batch call
  }
  if (!m_faults.empty()) addFaults(s);
  ++m_n;
}

EffortMetrics RunMetrics::effort() const {
  EffortMetrics e;
  e.muscles = m_muscles.value();
  e.torque_actuators = m_torqueActuators.value();
  e.reserves = m_reserves.value();
  e.total = e.muscles + e.torque_actuators + e.reserves;
  return e;
}

double RunMetrics::reserveShare() const {
  const double all = m_humanTorque.value();
  return all > 0 ? m_reserveTorque.value() / all : 0.0;
}

void RunMetrics::addFaults(const RunSample& s) {
  const bool cuffs = s.hasCuffs && !s.cuffForce.empty();
  double maxCuffForce = 0;
  if (cuffs)
    for (const Vector3& f : s.cuffForce) maxCuffForce = std::max(maxCuffForce, f.norm());
  if (m_n == 0) m_maxCuffForce0 = maxCuffForce;
  // The trace's instants, once dt = t_1 - t_0 is known (fault_metrics.cpp's loop over tt).
  if (m_n == 1 && cuffs) {
    const double dt = s.t - m_tFirst;
    for (FaultWindow& w : m_faults)
      for (double tt = w.at - kFaultTraceBefore; tt <= w.at + kFaultWindow + 1e-9; tt += kFaultTraceStep) {
        w.traceK.push_back(std::lround((tt - m_tFirst) / dt));
        w.trace.push_back(w.traceK.back() == 0 ? m_maxCuffForce0 : std::numeric_limits<double>::quiet_NaN());
      }
  }
  for (FaultWindow& w : m_faults) {
    if (m_n >= 1)
      for (std::size_t i = 0; i < w.traceK.size(); ++i)  // short (121 entries), the instants increase
        if (w.traceK[i] == m_n) w.trace[i] = maxCuffForce;
    if (s.t < w.at - 1e-9 || s.t > w.at + kFaultWindow + 1e-9) continue;
    ++w.n;
    if (cuffs) {
      double f2 = 0;
      for (std::size_t c = 0; c < s.cuffForce.size(); ++c) {
        const double fc = s.cuffForce[c].norm();
        f2 = std::max(f2, fc * fc);
        w.peakP = std::max(w.peakP, s.cuffPressure[c]);
        w.peakS = std::max(w.peakS, s.cuffShear[c]);
      }
      w.peakF = std::max(w.peakF, std::sqrt(f2));
      w.sumF2 += f2;
    }
    const double tau = s.tauTrue.norm();
    w.peakT = std::max(w.peakT, tau);
    w.sumT2 += tau * tau;
    if (m_withHuman) w.dev = std::max(w.dev, (s.humanQ - s.desiredQ).cwiseAbs().maxCoeff());
    for (int i = 0; i < s.exoQ.size() && static_cast<std::size_t>(i) < m_ranges.size(); ++i)
      w.range = w.range || s.exoQ[i] < m_ranges[static_cast<std::size_t>(i)].lower ||
                s.exoQ[i] > m_ranges[static_cast<std::size_t>(i)].upper;
  }
}

}  // namespace exo::scenarios
