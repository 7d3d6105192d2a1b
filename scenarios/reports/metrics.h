#pragma once
/// Metrics of a run (docs/architecture.md "Metrics", the paper's eqs. 49-52), as pure functions of sampled
/// series. Samples are taken at the control instants t_0 < ... < t_N.
///  - State signals (E, cuff forces, joint angles, activations) are integrated with the
///    trapezoidal rule over [t_0, t_N].
///  - Inputs held over a period (zero-order hold: u_k acts on [t_k, t_{k+1})) are integrated
///    exactly, as the left-rectangle sum over k = 0..N-1.
#include <string>
#include <vector>

#include "core/types.h"
#include "coupling/cuff_loads.h"
#include "scenarios/run/run_metrics.h"  // the result structs, and their online accumulators

namespace exo::scenarios {

/// Trapezoidal integral of f over t (same sizes, >= 1 sample; one sample gives 0).
double integrateTrapezoid(const std::vector<double>& t, const std::vector<double>& f);
/// Zero-order-hold integral sum_{k<N} f_k (t_{k+1} - t_k).
double integrateZeroOrderHold(const std::vector<double>& t, const std::vector<double>& f);

ErrorMetrics calcErrorMetrics(const std::vector<double>& t, const std::vector<ExoVector>& E);

/// CE = int u'u dt (eq. 52) of a zero-order-hold torque [N^2 m^2 s].
double calcControlEnergy(const std::vector<double>& t, const std::vector<ExoVector>& u);

/// Chattering index: mean over k = 1..N-1 of sum_i |u_i,k - u_i,k-1| / (t_k - t_k-1), the
/// mean absolute rate of change of the command summed over joints [N·m/s].
double calcChatteringIndex(const std::vector<double>& t, const std::vector<ExoVector>& u);

ForceMetrics calcForceMetrics(const std::vector<double>& t, const std::vector<Vector3>& f);

/// sqrt(1/T int |a - b|^2 dt): RMS of a difference of human postures (joint tracking error [rad]).
double calcRmsDifference(const std::vector<double>& t, const std::vector<Vector5>& a,
                         const std::vector<Vector5>& b);

/// int sum_m a_m^2 dt of the muscle activations given as their per-sample sum of squares [s].
double calcMuscleEffort(const std::vector<double>& t, const std::vector<double>& sumSquares);

/// The human's effort over every actuator, each activation normalised by that actuator's own
/// capacity (muscles: F0, torque actuators: their torque limit, reserves: reserve_max_torque) and
/// squared, integrated over time (trapezoidal) [s]; and its parts.
EffortMetrics calcEffort(const std::vector<double>& t, const std::vector<double>& muscleSq,
                         const std::vector<double>& torqueActuatorSq, const std::vector<double>& reserveSq);

/// Share of the human's joint torque the reserves carried: int sum_j |tau_res,j| dt over
/// int sum_j (|tau_act,j| + |tau_res,j|) dt (trapezoidal; 0 when the human applied none) [-].
double calcReserveShare(const std::vector<double>& t, const std::vector<double>& reserveTorque,
                        const std::vector<double>& humanTorque);

/// The human's deviation from its own intended motion: RMS over time of |q - q_intended|
/// (5-vector norm) and the largest single-joint deviation max_k max_j |q_j - q_intended,j| [rad].
IntentionDeviation calcIntentionDeviation(const std::vector<double>& t, const std::vector<Vector5>& q,
                                          const std::vector<Vector5>& intended);
// Cuff contact stress and the null-space cuff load are computed per instant by the run path
// (coupling/cuff_loads.h); these names keep them at hand for the metrics' users.
using coupling::CuffStress;
using coupling::calcCuffStress;

/// Distribution of a stress over a run against two thresholds: RMS (trapezoidal) and peak [Pa],
/// time above each threshold (left-rectangle sum over the control periods) [s].
StressMetrics calcStressMetrics(const std::vector<double>& t, const std::vector<double>& stress,
                                double discomfort, double pain);

using coupling::calcNullSpaceWrenchNorm;
using coupling::kNullSpaceLengthScale;

}  // namespace exo::scenarios
