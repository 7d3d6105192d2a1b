#include "human_model/muscle_model.h"

#include <algorithm>
#include <cmath>

namespace exo::human {

double activeForceLength(double l, const MuscleCurveParams& c) {
  return std::exp(-(l - 1.0) * (l - 1.0) / c.kshape_active);
}

double passiveForceLength(double l, const MuscleCurveParams& c) {
  if (l <= 1.0) return 0.0;
  return (std::exp(c.kshape_passive * (l - 1.0) / c.fmax_muscle_strain) - 1.0) /
         (std::exp(c.kshape_passive) - 1.0);
}

double forceVelocity(double v, const MuscleCurveParams& c) {
  if (v <= -1.0) return 0.0;
  if (v <= 0.0) return (1.0 + v) / (1.0 - v / c.af);
  const double k = (2.0 + 2.0 / c.af) / (c.flen - 1.0);
  return (1.0 + k * c.flen * v) / (1.0 + k * v);
}

double activationDerivative(double u, double a, double tauAct, double tauDeact) {
  const double ac = std::clamp(a, 0.0, 1.0);
  const double tau = u > a ? tauAct * (0.5 + 1.5 * ac) : tauDeact / (0.5 + 1.5 * ac);
  return (u - a) / tau;
}

MuscleKinematics calcMuscleKinematics(const MuscleParams& m, const MuscleCurveParams& c,
                                      double f0, double mtLength, double mtVelocity) {
  MuscleKinematics k;
  const double l0 = m.optimal_fiber_length;
  const double w = l0 * std::sin(m.pennation_at_optimal);  // constant fibre thickness
  // Fibre projection on the tendon line; kept >= 1% of l0 so a very short musculotendon unit
  // (beyond the physiological range) gives a tiny force instead of a singular one.
  const double along = std::max(mtLength - m.tendon_slack_length, 0.01 * l0);
  k.fiber_length = std::sqrt(w * w + along * along);
  k.cos_pennation = along / k.fiber_length;
  k.norm_fiber_length = k.fiber_length / l0;
  k.norm_fiber_velocity = mtVelocity * k.cos_pennation / (m.max_contraction_velocity * l0);
  const double fl = activeForceLength(k.norm_fiber_length, c);
  const double fv = forceVelocity(k.norm_fiber_velocity, c);
  k.active_factor = f0 * fl * fv * k.cos_pennation;
  k.isometric_factor = f0 * fl * k.cos_pennation;
  k.passive_force = f0 * passiveForceLength(k.norm_fiber_length, c) * k.cos_pennation;
  k.force_activation_slope = k.active_factor;
  return k;
}

namespace {
constexpr double kToe = 3.0, kFToe = 0.33, kEToeFraction = 0.609, kLinearSlope = 1.712;  // Thelen 2003 / OpenSim Thelen2003Muscle

// d fV / d v of forceVelocity.
double forceVelocitySlope(double v, const MuscleCurveParams& c) {
  if (v <= -1.0) return 0.0;
  if (v <= 0.0) {
    const double d = 1.0 - v / c.af;
    return (1.0 + 1.0 / c.af) / (d * d);
  }
  const double k = (2.0 + 2.0 / c.af) / (c.flen - 1.0);
  const double d = 1.0 + k * v;
  return k * (c.flen - 1.0) / (d * d);
}

}  // namespace

double tendonForceLength(double e, const MuscleCurveParams& c) {
  if (e <= 0.0) return 0.0;
  const double eToe = kEToeFraction * c.fmax_tendon_strain;
  if (e <= eToe) return kFToe / (std::exp(kToe) - 1.0) * (std::exp(kToe * e / eToe) - 1.0);
  return kLinearSlope / c.fmax_tendon_strain * (e - eToe) + kFToe;
}

double tendonStrainAtForce(double fn, const MuscleCurveParams& c) {
  if (fn <= 0.0) return 0.0;
  const double eToe = kEToeFraction * c.fmax_tendon_strain;
  // std::log, not log1p: cheaper in glibc (perf of the equilibrium), and the strain needs
  // absolute, not relative, accuracy.
  if (fn <= kFToe) return eToe / kToe * std::log(1.0 + fn * (std::exp(kToe) - 1.0) / kFToe);
  return eToe + (fn - kFToe) * c.fmax_tendon_strain / kLinearSlope;
}

MuscleKinematics calcCompliantMuscleKinematics(const MuscleParams& m, const MuscleCurveParams& c, double f0,
                                               double mtLength, double mtVelocity, double activation) {
  const double a = std::clamp(activation, 0.0, 1.0);
  const double l0 = m.optimal_fiber_length, lts = m.tendon_slack_length;
  const double w = l0 * std::sin(m.pennation_at_optimal);
  const double vScale = mtVelocity / (m.max_contraction_velocity * l0);
  const double xMin = 0.01 * l0;             // the rigid model's floor of the fibre's projection
  const double xMax = mtLength - lts;        // the fibre's projection with the tendon at slack
  if (xMax <= xMin) return calcMuscleKinematics(m, c, f0, mtLength, mtVelocity);  // as rigid
  const double ePE1 = std::exp(c.kshape_passive) - 1.0;
  // The fibre's force along the tendon at projection x (normalised by F0), and its slope.
  struct Fibre {
    double h, dh, l, cosA, fl, fv, fpe;
  };
  auto fibre = [&](double x) {
    Fibre f;
    f.l = std::sqrt(w * w + x * x);
    f.cosA = x / f.l;
    const double lam = f.l / l0, v = vScale * f.cosA;
    f.fl = activeForceLength(lam, c);
    f.fv = forceVelocity(v, c);
    const double ePE = lam > 1.0 ? std::exp(c.kshape_passive * (lam - 1.0) / c.fmax_muscle_strain) : 1.0;
    f.fpe = (ePE - 1.0) / ePE1;  // passiveForceLength
    const double dfl = -2.0 * (lam - 1.0) / c.kshape_active * f.fl;
    const double dfpe = lam > 1.0 ? c.kshape_passive / c.fmax_muscle_strain * ePE / ePE1 : 0.0;
    const double dcos = w * w / (f.l * f.l * f.l);  // d cos(alpha) / dx
    const double dlam = f.cosA / l0;                 // d lambda / dx
    const double force = a * f.fl * f.fv + f.fpe;
    f.h = force * f.cosA;
    f.dh = ((a * dfl * f.fv + dfpe) * dlam + a * f.fl * forceVelocitySlope(v, c) * vScale * dcos) * f.cosA +
           force * dcos;
    return f;
  };
  // Solved for the normalised tendon force f: the tendon's strain e(f) (tendonStrainAtForce, the
  // curve inverted exactly) puts the fibre at x(f) = xMax - lts e(f), and the residual
  // g(f) = f - h(x(f)) is nearly linear in f (the toe's exponential is inverted, not linearised):
  // 2-4 evaluations from the rigid tendon's force over the tests' domain. g(0) = -h(xMax) < 0.
  Fibre fx = fibre(xMax);
  double x = xMax, tendonSlope = 0;  // d f_T / d e at the solution
  int it = 0;
  if (fx.h > 0.0) {  // else no fibre force at the slack length: the tendon stays slack, as rigid
    const double eToe = kEToeFraction * c.fmax_tendon_strain;
    double lo = 0.0, hi = tendonForceLength((xMax - xMin) / lts, c);  // the fibre at its floor
    double f = std::min(fx.h, hi);
    for (; it < 60; ++it) {
      x = xMax - lts * tendonStrainAtForce(f, c);
      fx = fibre(x);
      tendonSlope = f <= kFToe ? kToe / eToe * (f + kFToe / (std::exp(kToe) - 1.0)) : kLinearSlope / c.fmax_tendon_strain;
      const double g = f - fx.h;
      if (std::abs(g) < 1e-12) break;  // [F0]
      if (g < 0) lo = f; else hi = f;
      const double dg = 1.0 + fx.dh * lts / tendonSlope;  // dx/df = -lts / f_T'(e)
      double fn = dg > 0 ? f - g / dg : 0.5 * (lo + hi);
      if (!(fn > lo && fn < hi)) fn = 0.5 * (lo + hi);  // Newton left the bracket: bisect
      if (std::abs(fn - f) < 1e-15 || hi - lo < 1e-15) break;  // at round-off
      f = fn;
    }
    ++it;
  }
  MuscleKinematics k;
  k.fiber_length = fx.l;
  k.cos_pennation = fx.cosA;
  k.norm_fiber_length = fx.l / l0;
  k.norm_fiber_velocity = vScale * fx.cosA;
  k.active_factor = f0 * fx.fl * fx.fv * fx.cosA;
  k.isometric_factor = f0 * fx.fl * fx.cosA;
  k.passive_force = f0 * fx.fpe * fx.cosA;
  k.tendon_strain = (mtLength - x - lts) / lts;
  k.iterations = it;
  // dF/da at the equilibrium (implicit function theorem on f_T(x) = h(x, a), k_t = f_T' / lts
  // the tendon's and h_x the fibre's stiffness along the tendon): dF/da = h_a k_t / (k_t + h_x),
  // h_a = fL fV cos(alpha), the two springs in series. At a slack tendon the fibre's own factor.
  const double kt = tendonSlope / lts;
  k.force_activation_slope = it > 0 && kt + fx.dh > 0 ? f0 * fx.fl * fx.fv * fx.cosA * kt / (kt + fx.dh) : k.active_factor;
  return k;
}

MuscleKinematics calcMuscleKinematics(TendonModel tendon, const MuscleParams& m, const MuscleCurveParams& c,
                                      double f0, double mtLength, double mtVelocity, double activation) {
  return tendon == TendonModel::kRigid ? calcMuscleKinematics(m, c, f0, mtLength, mtVelocity)
                                       : calcCompliantMuscleKinematics(m, c, f0, mtLength, mtVelocity, activation);
}

double tendonStiffness(const MuscleParams& m, const MuscleCurveParams& c, double f0, double force) {
  const double eToe = 0.609 * c.fmax_tendon_strain;
  const double fn = std::max(force, 0.0) / f0;
  const double dfde = fn <= kFToe ? kToe / eToe * (fn + kFToe / (std::exp(kToe) - 1))
                                  : 1.712 / c.fmax_tendon_strain;
  return f0 * dfde / m.tendon_slack_length;
}

double shortRangeForce(const ShortRangeStiffnessParams& p, double isometricForce, double l0,
                       double stretch, double tendonStiffness) {
  if (!p.enabled || isometricForce <= 0) return 0.0;
  const double d = p.elastic_range;
  const double k = p.gamma * isometricForce / l0;
  const double share = tendonStiffness / (k + tendonStiffness);  // of the stretch, in the fibre
  return p.gamma * d * isometricForce * std::tanh(stretch * share / (d * l0));
}

double shortRangeTorque(const ShortRangeStiffnessParams& p, int actuator, double actuatorTorque, double dq) {
  if (!p.enabled) return 0.0;
  const double d = p.elastic_range;
  const double rho = p.lumped_moment_arm_ratio[static_cast<std::size_t>(actuator)];
  return -p.gamma * d * std::abs(actuatorTorque) * std::tanh(rho * dq / d);
}

}  // namespace exo::human
