#include "scenarios/reports/metrics.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::scenarios {

namespace {
void checkSizes(const std::vector<double>& t, std::size_t n) {
  EXO_THROW_UNLESS(!t.empty() && t.size() == n, "metric: {} times for {} samples", t.size(), n);
}
double span(const std::vector<double>& t) { return t.back() - t.front(); }

/// a b rounded to a double: the compiler may not fuse it into the add that follows.
double roundedProduct(double a, double b) {
  volatile double p = a * b;
  return p;
}

/// sum_k a(k) b(k) for k = 1..n-1, in order, with a rounding written out rather than left to the
/// compiler: rounded products, except the last (n-1) mod 4 terms, which are fused multiply-adds.
/// That is what GCC 12 made of the plain loop under -march=native (a vectorised body, a scalar
/// tail), so the numbers stay what they were there, and every build, portable or native, now
/// gives them; the online sums (scenarios/run/run_metrics.h, BatchProductSum) round the same way.
template <class A, class B>
double productSum(std::size_t n, A a, B b) {
  double sum = 0;
  const std::size_t terms = n > 0 ? n - 1 : 0, fusedFrom = 1 + terms - terms % 4;
  for (std::size_t k = 1; k < n; ++k) sum = k >= fusedFrom ? std::fma(a(k), b(k), sum) : sum + roundedProduct(a(k), b(k));
  return sum;
}
}  // namespace

double integrateTrapezoid(const std::vector<double>& t, const std::vector<double>& f) {
  checkSizes(t, f.size());
  return productSum(
      t.size(), [&](std::size_t k) { return 0.5 * (f[k] + f[k - 1]); }, [&](std::size_t k) { return t[k] - t[k - 1]; });
}

double integrateZeroOrderHold(const std::vector<double>& t, const std::vector<double>& f) {
  checkSizes(t, f.size());
  return productSum(
      t.size(), [&](std::size_t k) { return f[k - 1]; }, [&](std::size_t k) { return t[k] - t[k - 1]; });
}

ErrorMetrics calcErrorMetrics(const std::vector<double>& t, const std::vector<ExoVector>& E) {
  checkSizes(t, E.size());
  std::vector<double> sq(E.size()), tsq(E.size());
  for (std::size_t k = 0; k < E.size(); ++k) {
    sq[k] = E[k].squaredNorm();
    tsq[k] = t[k] * sq[k];
  }
  ErrorMetrics m;
  m.ise = integrateTrapezoid(t, sq);
  m.itse = integrateTrapezoid(t, tsq);
  m.acm = span(t) > 0 ? std::sqrt(m.ise / span(t)) : 0.0;
  return m;
}

double calcControlEnergy(const std::vector<double>& t, const std::vector<ExoVector>& u) {
  checkSizes(t, u.size());
  std::vector<double> sq(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) sq[k] = u[k].squaredNorm();
  return integrateZeroOrderHold(t, sq);
}

double calcChatteringIndex(const std::vector<double>& t, const std::vector<ExoVector>& u) {
  checkSizes(t, u.size());
  if (u.size() < 3) return 0.0;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 1; k + 1 < u.size(); ++k, ++n)
    sum += (u[k] - u[k - 1]).cwiseAbs().sum() / (t[k] - t[k - 1]);
  return sum / static_cast<double>(n);
}

ForceMetrics calcForceMetrics(const std::vector<double>& t, const std::vector<Vector3>& f) {
  checkSizes(t, f.size());
  std::vector<double> sq(f.size());
  ForceMetrics m;
  for (std::size_t k = 0; k < f.size(); ++k) {
    sq[k] = f[k].squaredNorm();
    m.peak = std::max(m.peak, f[k].norm());
  }
  m.ise = integrateTrapezoid(t, sq);
  m.rms = span(t) > 0 ? std::sqrt(m.ise / span(t)) : 0.0;
  return m;
}

double calcRmsDifference(const std::vector<double>& t, const std::vector<Vector5>& a,
                         const std::vector<Vector5>& b) {
  checkSizes(t, a.size());
  checkSizes(t, b.size());
  std::vector<double> sq(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) sq[k] = (a[k] - b[k]).squaredNorm();
  return span(t) > 0 ? std::sqrt(integrateTrapezoid(t, sq) / span(t)) : 0.0;
}

double calcMuscleEffort(const std::vector<double>& t, const std::vector<double>& sumSquares) {
  return integrateTrapezoid(t, sumSquares);
}

EffortMetrics calcEffort(const std::vector<double>& t, const std::vector<double>& muscleSq,
                         const std::vector<double>& torqueActuatorSq, const std::vector<double>& reserveSq) {
  EffortMetrics e;
  e.muscles = integrateTrapezoid(t, muscleSq);
  e.torque_actuators = integrateTrapezoid(t, torqueActuatorSq);
  e.reserves = integrateTrapezoid(t, reserveSq);
  e.total = e.muscles + e.torque_actuators + e.reserves;
  return e;
}

double calcReserveShare(const std::vector<double>& t, const std::vector<double>& reserveTorque,
                        const std::vector<double>& humanTorque) {
  const double all = integrateTrapezoid(t, humanTorque);
  return all > 0 ? integrateTrapezoid(t, reserveTorque) / all : 0.0;
}

IntentionDeviation calcIntentionDeviation(const std::vector<double>& t, const std::vector<Vector5>& q,
                                          const std::vector<Vector5>& intended) {
  IntentionDeviation d;
  d.rms = calcRmsDifference(t, q, intended);
  for (std::size_t k = 0; k < q.size(); ++k) d.max = std::max(d.max, (q[k] - intended[k]).cwiseAbs().maxCoeff());
  return d;
}

StressMetrics calcStressMetrics(const std::vector<double>& t, const std::vector<double>& x, double discomfort,
                                double pain) {
  checkSizes(t, x.size());
  std::vector<double> sq(x.size()), above1(x.size()), above2(x.size());
  StressMetrics m;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sq[k] = x[k] * x[k];
    m.peak = std::max(m.peak, x[k]);
    above1[k] = x[k] > discomfort ? 1.0 : 0.0;
    above2[k] = x[k] > pain ? 1.0 : 0.0;
  }
  m.rms = span(t) > 0 ? std::sqrt(integrateTrapezoid(t, sq) / span(t)) : 0.0;
  m.timeAboveDiscomfort = integrateZeroOrderHold(t, above1);
  m.timeAbovePain = integrateZeroOrderHold(t, above2);
  return m;
}


}  // namespace exo::scenarios
