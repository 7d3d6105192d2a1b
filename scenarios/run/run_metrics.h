#pragma once
/// The metrics of a run accumulated online, one sample at a time, so that no run needs its
/// whole time series in memory (docs/outputs.md "Streaming"). Each accumulator performs the
/// same floating-point operations, in the same order, as the batch function of
/// scenarios/reports/metrics.h it stands for, so its result is that function's to the last bit
/// (tests/scenarios/test_streaming.cpp checks it over recorded runs).
#include <limits>
#include <optional>
#include <vector>

#include "core/types.h"
#include "coupling/coupling_params.h"
#include "coupling/faults.h"
#include "exo_model/exo_params.h"
#include "scenarios/run/recorder.h"

namespace exo::scenarios {

struct ErrorMetrics {
  double ise{0};   ///< int E'E dt (eq. 49) [N^2 m^2 s]
  double itse{0};  ///< int t E'E dt (eq. 50) [N^2 m^2 s^2]
  double acm{0};   ///< eq. 51 as written with x_d = 0: RMS(|E|) = sqrt(ISE / T) [N·m]
};

struct ForceMetrics {
  double ise{0};   ///< int |f|^2 dt [N^2 s]
  double rms{0};   ///< sqrt(ISE / T) [N]
  double peak{0};  ///< max |f| [N]
};

/// The human's effort over every actuator (scenarios/reports/metrics.h calcEffort) [s].
struct EffortMetrics {
  double total{0}, muscles{0}, torque_actuators{0}, reserves{0};  ///< [s]
};

/// RMS over time of |q - q_intended| and the largest single-joint deviation [rad].
struct IntentionDeviation {
  double rms{0}, max{0};
};

/// RMS (trapezoidal) and peak of a stress [Pa], time above two thresholds [s].
struct StressMetrics {
  double rms{0}, peak{0};
  double timeAboveDiscomfort{0}, timeAbovePain{0};
};

/// sum_{k=1..c} a_k b_k with the rounding the batch integrals write out
/// (scenarios/reports/metrics.cpp productSum: integrateTrapezoid, integrateZeroOrderHold): the
/// products rounded and added in order, except the last c mod kBatchTail terms, added as fused
/// multiply-adds (what GCC 12 made of the plain loop under -march=native, so today's numbers did
/// not move). Both sides spell it out, so they agree to the last bit on every build;
/// tests/scenarios/test_streaming.cpp checks it.
class BatchProductSum {
 public:
  static constexpr long kBatchTail = 4;
  void add(double a, double b);
  double value() const;
  long count() const { return m_count; }

 private:
  double m_sum{0};
  double m_a[kBatchTail - 1]{}, m_b[kBatchTail - 1]{};  ///< the last terms, not yet added (oldest first)
  long m_pending{0}, m_count{0};
};

/// integrateTrapezoid, online: sum_k (0.5 (f_k + f_k-1)) (t_k - t_k-1).
class TrapezoidSum {
 public:
  void add(double t, double f) {
    if (m_n++ > 0) m_sum.add((f + m_f) * 0.5, t - m_t);
    else m_t0 = t;
    m_t = t;
    m_f = f;
  }
  double value() const { return m_sum.value(); }
  double span() const { return m_n > 0 ? m_t - m_t0 : 0.0; }  ///< t_N - t_0 [s]
  long count() const { return m_n; }

 private:
  BatchProductSum m_sum;
  double m_t{0}, m_f{0}, m_t0{0};
  long m_n{0};
};

/// integrateZeroOrderHold, online: sum_k f_k-1 (t_k - t_k-1).
class ZeroOrderHoldSum {
 public:
  void add(double t, double f) {
    if (m_n++ > 0) m_sum.add(m_f, t - m_t);
    m_t = t;
    m_f = f;
  }
  double value() const { return m_sum.value(); }

 private:
  BatchProductSum m_sum;
  double m_t{0}, m_f{0};
  long m_n{0};
};

/// sqrt(TrapezoidSum / span), 0 over an empty span (the batch RMS functions' convention).
double rmsOf(const TrapezoidSum& s);

/// calcErrorMetrics online: int E'E dt and int t E'E dt.
class ErrorAccumulator {
 public:
  void add(double t, const ExoVector& e);
  ErrorMetrics result() const;

 private:
  TrapezoidSum m_ise, m_itse;
};

/// calcChatteringIndex online: the mean over k = 1..N-1 of sum_i |u_k - u_k-1| / dt.
class ChatteringAccumulator {
 public:
  void add(double t, const ExoVector& u);
  double result() const;

 private:
  ExoVector m_u1, m_u2;  ///< u_k-1, u_k-2
  double m_t1{0}, m_t2{0}, m_sum{0};
  long m_n{0}, m_terms{0};
};

/// calcForceMetrics online: int |f|^2 dt and max |f|.
class ForceAccumulator {
 public:
  void add(double t, const Vector3& f);
  ForceMetrics result() const;

 private:
  TrapezoidSum m_ise;
  double m_peak{0};
};

/// calcStressMetrics online.
class StressAccumulator {
 public:
  StressAccumulator(double discomfort, double pain) : m_discomfort(discomfort), m_pain(pain) {}
  void add(double t, double x);
  StressMetrics result() const;

 private:
  double m_discomfort, m_pain;
  TrapezoidSum m_sq;
  ZeroOrderHoldSum m_above1, m_above2;
  double m_peak{0};
};

/// calcRmsDifference online: sqrt(1/T int |a - b|^2 dt).
class RmsDifferenceAccumulator {
 public:
  void add(double t, const Vector5& a, const Vector5& b);
  double result() const { return rmsOf(m_sq); }

 private:
  TrapezoidSum m_sq;
};

/// The windowed metrics of one injected fault (scenarios/reports/fault_metrics.h): over
/// [at, at + kFaultWindow] the cuff forces, interaction torque, stresses, range and intention;
/// the largest cuff force at the trace's instants.
inline constexpr double kFaultWindow = 0.5;      ///< [s] (issue 27: 0.5 s)
inline constexpr double kFaultTraceBefore = 0.1;  ///< the trace starts this long before the onset [s]
inline constexpr double kFaultTraceStep = 0.005;  ///< [s]

struct FaultWindow {
  double at{0};
  long n{0};  ///< samples in the window
  double peakF{0}, sumF2{0}, peakT{0}, sumT2{0}, peakP{0}, peakS{0}, dev{0};
  bool range{false};
  /// The trace: instants k (sample indices) and the largest cuff force there; NaN where the
  /// run has no such sample.
  std::vector<long> traceK;
  std::vector<double> trace;
};

/// Every metric of summary.json that needs the samples, accumulated online.
class RunMetrics {
 public:
  RunMetrics() = default;
  RunMetrics(const RunLayout& layout, const coupling::ComfortThresholds& comfort, bool withHuman,
             const std::vector<coupling::FaultSpec>& faults, const std::vector<JointRange>& exoRanges);
  void add(const RunSample& s);

  long samples() const { return m_n; }
  double span() const { return m_n > 0 ? m_tLast - m_tFirst : 0.0; }  ///< t_N - t_0 [s]
  ErrorMetrics error() const { return m_error.result(); }              ///< of tau_int true
  ErrorMetrics measuredError() const { return m_measured.result(); }   ///< of tau_int measured
  double controlEnergy() const { return m_ce.value(); }
  double chattering() const { return m_chattering.result(); }
  EffortMetrics effort() const;
  double trackingError() const { return m_tracking.result(); }  ///< RMS |q_human - q_intended|
  IntentionDeviation intentionDeviation() const { return {m_tracking.result(), m_intentionMax}; }
  double reserveShare() const;
  /// Per cuff (layout order); empty without cuffs.
  const std::vector<ForceAccumulator>& cuffForces() const { return m_cuffForce; }
  const std::vector<StressAccumulator>& cuffPressures() const { return m_pressure; }
  const std::vector<StressAccumulator>& cuffShears() const { return m_shear; }
  ForceMetrics nullSpaceForce() const { return m_nullSpace.result(); }
  const std::vector<FaultWindow>& faultWindows() const { return m_faults; }

 private:
  void addFaults(const RunSample& s);

  long m_n{0};
  double m_tFirst{0}, m_tLast{0};
  bool m_withHuman{true};
  ErrorAccumulator m_error, m_measured;
  ZeroOrderHoldSum m_ce;
  ChatteringAccumulator m_chattering;
  TrapezoidSum m_muscles, m_torqueActuators, m_reserves, m_reserveTorque, m_humanTorque;
  RmsDifferenceAccumulator m_tracking;
  double m_intentionMax{0};
  std::vector<ForceAccumulator> m_cuffForce;
  std::vector<StressAccumulator> m_pressure, m_shear;
  ForceAccumulator m_nullSpace;
  std::vector<FaultWindow> m_faults;
  std::vector<JointRange> m_ranges;
  double m_maxCuffForce0{0};  ///< of sample 0 (the trace's instants are known from sample 1 on)
};

}  // namespace exo::scenarios
