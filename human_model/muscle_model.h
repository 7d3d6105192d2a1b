#pragma once
/// Hill-type muscle: Thelen (2003) curves with a rigid or a compliant tendon, first-order
/// activation dynamics.
/// Thelen DG (2003) Adjustment of muscle mechanics model parameters to simulate dynamic
/// contractions in older adults. J Biomech Eng 125:70-77 (eqs. 1-6); shape constants as in
/// OpenSim's Thelen2003Muscle and arm26 (KshapeActive 0.5, KshapePassive 4, FmaxMuscleStrain
/// 0.6, Af 0.3, Flen 1.8).
///
/// Rigid-tendon formulation (stated simplification): the tendon stays at its slack length, the
/// fibre has constant thickness l0 sin(alpha0), so the fibre length and velocity follow from the
/// musculotendon length and velocity, and the tendon force is linear in activation:
///   F = F0 (a fL(l) fV(v) + fPE(l)) cos(alpha).
/// Max contraction velocity is Vmax l0 (not Thelen's activation-dependent variant), which keeps
/// F linear in a for static optimisation.
///
/// Compliant-tendon formulation (HumanParams::tendon = kCompliant): Thelen's (2003) tendon curve
/// (tendonForceLength, strain fmax_tendon_strain ~3.3 % at F0) in series with the fibre, solved
/// as an equilibrium each time the force is asked for (calcCompliantMuscleKinematics): the fibre
/// length at which the fibre's force along the tendon equals the tendon's force, at the
/// activation and musculotendon length and velocity. No state is added, so the world is no
/// stiffer than with the rigid tendon (the series tendon makes the unit softer).
#include "human_model/human_params.h"

namespace exo::human {

/// Active force-length: exp(-(l-1)^2 / gamma), l = fibre length / l0 (Thelen eq. 4).
double activeForceLength(double lNorm, const MuscleCurveParams& c);
/// Passive force-length: (exp(kPE (l-1)/e0) - 1) / (exp(kPE) - 1) for l > 1, else 0 (eq. 3).
double passiveForceLength(double lNorm, const MuscleCurveParams& c);
/// Force-velocity multiplier at full activation and optimal length, v = fibre velocity /
/// (Vmax l0), positive lengthening. Concentric (v <= 0): (1 + v) / (1 - v/Af), 0 below v = -1;
/// eccentric: (1 + c Flen v) / (1 + c v), c = (2 + 2/Af) / (Flen - 1): the inverse of Thelen's
/// eq. 6 at a fL = 1; tends to Flen for fast lengthening.
double forceVelocity(double vNorm, const MuscleCurveParams& c);
/// Activation derivative (Thelen eq. 1-2): (u - a) / tau, tau = tau_act (0.5 + 1.5 a) when
/// u > a, tau_deact / (0.5 + 1.5 a) otherwise.
double activationDerivative(double excitation, double activation, double tauAct, double tauDeact);

/// Normalised tendon force F_T / F0 of Thelen's (2003) tendon curve at tendon strain e
/// (OpenSim Thelen2003Muscle): 0 for e <= 0; F_toe (e^(k_toe e / e_toe) - 1) / (e^k_toe - 1) in
/// the toe up to e_toe = 0.609 e0 (F_toe = 0.33, k_toe = 3); then linear with slope
/// k_lin = 1.712 / e0; e0 = fmax_tendon_strain (F_T(e0) = 0.99939 F0).
double tendonForceLength(double strain, const MuscleCurveParams& c);
/// The inverse: the tendon strain at normalised tendon force fn >= 0.
double tendonStrainAtForce(double fn, const MuscleCurveParams& c);

/// Fibre kinematics and force factors of one muscle at a musculotendon length and velocity.
/// With a compliant tendon the factors are those of the equilibrium fibre length at one
/// activation a, so a active_factor + passive_force is the tendon force at that a only.
struct MuscleKinematics {
  double fiber_length{0};       ///< [m]
  double norm_fiber_length{0};  ///< / l0
  double norm_fiber_velocity{0};///< / (Vmax l0), positive lengthening
  double cos_pennation{1};
  double active_factor{0};      ///< F0 fL fV cos(alpha): tendon force per unit activation [N]
  double isometric_factor{0};   ///< F0 fL cos(alpha): isometric tendon force per unit activation [N]
  double passive_force{0};      ///< F0 fPE cos(alpha) [N]
  double tendon_strain{0};      ///< (tendon length - lts) / lts; 0 with the rigid tendon [-]
  int iterations{0};            ///< residual evaluations of the compliant equilibrium (0: rigid, or slack)
  /// d(tendon force)/d(activation) at this state [N]: active_factor with the rigid tendon; with
  /// the compliant one the equilibrium's (the fibre shortens as the activation rises).
  double force_activation_slope{0};
};

/// `maxIsometricForce` already includes the subject's strength factor.
MuscleKinematics calcMuscleKinematics(const MuscleParams& m, const MuscleCurveParams& c,
                                      double maxIsometricForce, double mtLength,
                                      double mtVelocity);

/// Compliant tendon: the equilibrium of fibre and tendon at musculotendon length `mtLength` [m],
/// lengthening speed `mtVelocity` [m/s] and activation `activation` in [0, 1]: the fibre length
/// l (constant thickness l0 sin(alpha0), so its projection on the tendon line is x = l cos(alpha))
/// at which F0 (a fL(l) fV(v) + fPE(l)) cos(alpha) = F0 f_T((L - x - lts) / lts).
/// The fibre velocity is the musculotendon velocity's projection, v = v_MT cos(alpha) (the
/// tendon's lengthening rate is neglected in the force-velocity factor; a stated
/// approximation, docs/models.md). Solved by Newton's method on the normalised tendon force f
/// (the fibre at x(f) = L - lts (1 + e(f)), e the tendon curve's inverse), safeguarded by
/// bisection of [0, f_T at the fibre's floor 0.01 l0], started from the rigid-tendon force, to
/// |f - h(x(f))| < 1e-12 (in F0). No warm start: the result is a function of the arguments
/// alone, so every engine and integrator stage gets the same force. When the fibre makes no force
/// at the tendon's slack length (a = 0 below l0) the tendon is slack and the rigid-tendon
/// kinematics are returned; likewise for a musculotendon unit shorter than lts + 0.01 l0.
MuscleKinematics calcCompliantMuscleKinematics(const MuscleParams& m, const MuscleCurveParams& c,
                                               double maxIsometricForce, double mtLength,
                                               double mtVelocity, double activation);

/// The kinematics of HumanParams::tendon's model: calcMuscleKinematics (rigid; `activation` is
/// not used) or calcCompliantMuscleKinematics.
MuscleKinematics calcMuscleKinematics(TendonModel tendon, const MuscleParams& m, const MuscleCurveParams& c,
                                      double maxIsometricForce, double mtLength, double mtVelocity,
                                      double activation);

/// Tendon stiffness dF/dL [N/m] at tendon force `force` [N] of Thelen's (2003) tendon curve
/// (OpenSim Thelen2003Muscle: exponential toe up to 0.609 e0 and 0.33 F0, then linear,
/// e0 = fmax_tendon_strain): (k_toe / e_toe) (F + F0 F_toe / (e^k_toe - 1)) / lts in the toe,
/// F0 k_lin / lts beyond.
double tendonStiffness(const MuscleParams& m, const MuscleCurveParams& c, double maxIsometricForce,
                       double force);
/// Short-range stiffness force [N] along the path of a muscle whose isometric active force is
/// `isometricForce` [N], stretched by `stretch` [m] from its reference length
/// (ShortRangeStiffnessParams), the fibre's stiffness k = gamma F_iso / l0 in series with the
/// tendon's `tendonStiffness` [N/m] (Cui et al. 2008): the fibre takes the share
/// k_t / (k + k_t) of the stretch and yields over delta l0, so
/// F = gamma delta F_iso tanh(stretch k_t / ((k + k_t) delta l0)).
double shortRangeForce(const ShortRangeStiffnessParams& p, double isometricForce, double l0,
                       double stretch, double tendonStiffness);
/// The same law for lumped torque actuator `actuator` (kTorqueActuatorDofs index) producing
/// |tau_act| [N m], turned by dq [rad] from its reference angle:
/// -gamma delta |tau_act| tanh(rho dq / delta) [N m].
double shortRangeTorque(const ShortRangeStiffnessParams& p, int actuator, double actuatorTorque, double dq);

}  // namespace exo::human
