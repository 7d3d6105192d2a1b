// Times the MJCF of `exozero bench mjcf` (the main job's world: paper scenario 1) in MuJoCo
// (bench/world_vs_mujoco.sh compiles this against Debian's libmujoco-dev in a temporary
// directory; it is not part of the CMake build), judged at the metric level as exozero is.
//
// Per 1 ms control period (zero-order hold): mj_fwdPosition + mj_fwdVelocity at the control
// instant (strap forces -> the true interaction torque E on the exo's joints, qfrc_bias; the
// cuff forces are recorded), the itsmc law on the exo (ideal sensing: E, q, q' exact), a PD +
// bias-compensation torque on the human's five joints holding q(0), constant excitation on the
// 6 muscles, paper scenario 1's F_e(t) = [sin t step(t-2), 0.1 cos t step(t-1), 0.2 sin t step(t)]
// N on the hand at the wrist centre; then the step(s). Exo and human start aligned at q(0), q'(0)
// (numeric "initial"). Straps, exo joint friction and the human's passive joints are applied in
// mjcb_passive from the model's custom numerics, as exozero models them.
//
// Usage: world_mujoco MODEL.xml SECONDS REPS -> one line per configuration:
//   name cpu_us_per_period cpu_realtime_factor metric_error error_rad
// metric_error: the largest relative difference of ISE = int E'E dt and of each cuff's RMS force
// against the reference (RK4 at 0.05 ms); error_rad: max |q - q_ref| at the end (10 joints).
#include <mujoco/mujoco.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Strap {
  int exoSite, humSite, exoBody, humBody;
  double k, c, kr, cr;
};

const mjModel* gModel = nullptr;
std::vector<Strap> gStraps;
double gFriction[15], gPassive[15], gNeutral[5], gItsmc[28], gLimit[5], gInitial[10];
int gExoDof[5], gHumDof[5];
std::vector<double> gStrapQfrc;  // strap generalised forces of the last passive evaluation
double gCuffForce[3];             // |F| of each strap at the last passive evaluation [N]
int gHandBody = -1;

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const double* numeric(const mjModel* m, const char* name, int n) {
  const int id = mj_name2id(m, mjOBJ_NUMERIC, name);
  if (id < 0 || m->numeric_size[id] < n) {
    std::fprintf(stderr, "missing numeric %s\n", name);
    std::exit(1);
  }
  return m->numeric_data + m->numeric_adr[id];
}

/// Rotation vector of R (row-major 3x3).
void rotationVector(const double R[9], double out[3]) {
  const double c = std::clamp((R[0] + R[4] + R[8] - 1) / 2, -1.0, 1.0);
  const double th = std::acos(c);
  const double v[3] = {R[7] - R[5], R[2] - R[6], R[3] - R[1]};
  const double s = std::sin(th);
  const double f = s > 1e-9 ? th / (2 * s) : 0.5;  // small angles: theta ~ vee(R - R^T) / 2
  for (int i = 0; i < 3; ++i) out[i] = f * v[i];
}

void passive(const mjModel* m, mjData* d) {
  // Exo joint friction: -b q' - Fc tanh(q'/v0); human passive joints: -k (q - rest) - c q'.
  for (int i = 0; i < 5; ++i) {
    const double v = d->qvel[gExoDof[i]];
    d->qfrc_passive[gExoDof[i]] += -gFriction[i] * v - gFriction[5 + i] * std::tanh(v / gFriction[10 + i]);
    const int h = gHumDof[i];
    d->qfrc_passive[h] += -gPassive[i] * (d->qpos[m->jnt_qposadr[m->dof_jntid[h]]] - gPassive[5 + i]) -
                          gPassive[10 + i] * d->qvel[h];
  }
  // Straps: p = x_E - x_H; F = -k p - c (v_E - v_H) on the exo at x_E, -F on the human at x_H;
  // torque T = -k_r theta - c_r (w_E - w_H) - p x F on the exo, -(T + p x F) on the human.
  std::fill(gStrapQfrc.begin(), gStrapQfrc.end(), 0.0);
  for (std::size_t si = 0; si < gStraps.size(); ++si) {
    const Strap& s = gStraps[si];
    const double* xe = d->site_xpos + 3 * s.exoSite;
    const double* xh = d->site_xpos + 3 * s.humSite;
    double ve[6], vh[6];
    mj_objectVelocity(m, d, mjOBJ_SITE, s.exoSite, ve, 0);
    mj_objectVelocity(m, d, mjOBJ_SITE, s.humSite, vh, 0);
    double p[3], F[3], T[3], R[9], th[3];
    for (int i = 0; i < 3; ++i) p[i] = xe[i] - xh[i];
    for (int i = 0; i < 3; ++i) F[i] = -s.k * p[i] - s.c * (ve[3 + i] - vh[3 + i]);
    gCuffForce[si] = std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    // R_GC R_GH^T
    const double* Re = d->site_xmat + 9 * s.exoSite;
    const double* Rh = d->site_xmat + 9 * s.humSite;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        R[3 * r + c] = 0;
        for (int k = 0; k < 3; ++k) R[3 * r + c] += Re[3 * r + k] * Rh[3 * c + k];
      }
    rotationVector(R, th);
    double pxF[3];
    mju_cross(pxF, p, F);
    for (int i = 0; i < 3; ++i) T[i] = -s.kr * th[i] - s.cr * (ve[i] - vh[i]) - pxF[i];
    double Fh[3], Th[3];
    for (int i = 0; i < 3; ++i) Fh[i] = -F[i], Th[i] = -(T[i] + pxF[i]);
    mj_applyFT(m, d, F, T, xe, s.exoBody, gStrapQfrc.data());
    mj_applyFT(m, d, Fh, Th, xh, s.humBody, gStrapQfrc.data());
  }
  for (int i = 0; i < m->nv; ++i) d->qfrc_passive[i] += gStrapQfrc[i];
}

struct Controller {
  double I1[5]{}, I2[5]{};
  void control(const mjModel* m, mjData* d, double dt) {
    mj_fwdPosition(m, d);
    mj_fwdVelocity(m, d);  // straps (passive) and qfrc_bias at the control instant
    const double a1 = gItsmc[0], a2 = gItsmc[1], gamma = gItsmc[2];
    for (int i = 0; i < 5; ++i) {  // per joint: s0, K1, K2, K3, phi
      const double s0 = gItsmc[3 + i], K1 = gItsmc[8 + i], K2 = gItsmc[13 + i], K3 = gItsmc[18 + i],
                   phi = gItsmc[23 + i];
      const double E = gStrapQfrc[gExoDof[i]];
      const double sg = (E > 0) - (E < 0);
      I1[i] += E * dt;
      I2[i] += std::pow(std::abs(E), gamma) * sg * dt;
      const double sv = E + a1 * I1[i] + a2 * I2[i];
      const double ss = (sv > 0) - (sv < 0), as = std::abs(sv);
      const double usw = K1 * std::clamp(sv / phi, -1.0, 1.0) + s0 * (std::pow(K3, as / s0) - 1) * ss +
                         K2 * std::sqrt(as) * ss;
      const double u = d->qfrc_bias[gExoDof[i]] + a1 * I1[i] + a2 * I2[i] + usw;
      d->ctrl[i] = std::clamp(u, -gLimit[i], gLimit[i]);
    }
    // Human: bias + M_ii (wn^2 e + 2 wn e'), wn = 2 pi 1.5 Hz (the same bandwidth on every joint as
    // exozero's motor control, whatever the joint's inertia).
    double M[100];
    mj_fullM(m, M, d->qM);
    const double wn = 2 * M_PI * 1.5;
    const double t = d->time;
    for (int i = 0; i < 5; ++i) {
      const double qd = gNeutral[i], vd = 0;
      const int h = gHumDof[i];
      const double q = d->qpos[m->jnt_qposadr[m->dof_jntid[h]]];
      const double Mii = M[h * m->nv + h];
      d->ctrl[5 + i] = d->qfrc_bias[h] + Mii * (wn * wn * (qd - q) + 2 * wn * (vd - d->qvel[h]));
    }
    for (int i = 10; i < m->nu; ++i) d->ctrl[i] = 0.05;
    // Paper scenario 1's F_e(t) on the hand at its body origin (the wrist centre), ground frame.
    const double F[3] = {std::sin(t) * (t >= 2), 0.1 * std::cos(t) * (t >= 1), 0.2 * std::sin(t) * (t >= 0)};
    const double T0[3] = {0, 0, 0};
    mju_zero(d->qfrc_applied, m->nv);
    mj_applyFT(m, d, F, T0, d->xpos + 3 * gHandBody, gHandBody, d->qfrc_applied);
  }
};

struct Result {
  double usPerPeriod{0}, finalQ[10]{};
  double ise{0}, cuffRms[3]{};  ///< the comparison metrics (trapezoidal over the control instants)
};

Result run(const mjModel* m0, int integrator, double h, double T, bool timeIt) {
  mjModel* m = mj_copyModel(nullptr, m0);
  m->opt.integrator = integrator;
  m->opt.timestep = h;
  mjData* d = mj_makeData(m);
  for (int i = 0; i < 5; ++i) {
    d->qpos[m->jnt_qposadr[m->dof_jntid[gExoDof[i]]]] = gInitial[i];
    d->qpos[m->jnt_qposadr[m->dof_jntid[gHumDof[i]]]] = gInitial[i];
    d->qvel[gExoDof[i]] = gInitial[5 + i];
    d->qvel[gHumDof[i]] = gInitial[5 + i];
  }
  gModel = m;
  Controller ctl;
  const double period = 1e-3;
  const int sub = std::max(1, static_cast<int>(std::lround(period / h)));
  const long periods = std::lround(T / period);
  Result r;
  double prevE = 0, prevF[3] = {0, 0, 0};
  const double c0 = cpuSeconds();
  for (long k = 0; k <= periods; ++k) {
    ctl.control(m, d, period);  // strap forces at the instant t_k in gStrapQfrc, gCuffForce
    double E2 = 0;
    for (int i = 0; i < 5; ++i) E2 += gStrapQfrc[gExoDof[i]] * gStrapQfrc[gExoDof[i]];
    if (k > 0) {
      r.ise += 0.5 * (E2 + prevE) * period;
      for (int c = 0; c < 3; ++c) r.cuffRms[c] += 0.5 * (gCuffForce[c] * gCuffForce[c] + prevF[c]) * period;
    }
    prevE = E2;
    for (int c = 0; c < 3; ++c) prevF[c] = gCuffForce[c] * gCuffForce[c];
    if (k == periods) break;
    for (int j = 0; j < sub; ++j) mj_step(m, d);
  }
  for (double& c : r.cuffRms) c = std::sqrt(c / T);
  const double cpu = cpuSeconds() - c0;
  r.usPerPeriod = timeIt ? 1e6 * cpu / static_cast<double>(periods) : 0;
  for (int i = 0; i < 5; ++i) {
    r.finalQ[i] = d->qpos[m->jnt_qposadr[m->dof_jntid[gExoDof[i]]]];
    r.finalQ[5 + i] = d->qpos[m->jnt_qposadr[m->dof_jntid[gHumDof[i]]]];
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: world_mujoco MODEL.xml SECONDS REPS\n");
    return 2;
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(argv[1], nullptr, err, sizeof err);
  if (!m) {
    std::fprintf(stderr, "MJCF: %s\n", err);
    return 1;
  }
  const double T = std::atof(argv[2]);
  const int reps = std::max(1, std::atoi(argv[3]));
  const char* joints[5] = {"shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion", "pronation"};
  for (int i = 0; i < 5; ++i) {
    gExoDof[i] = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, ("exo_" + std::string(joints[i])).c_str())];
    gHumDof[i] = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, ("human_" + std::string(joints[i])).c_str())];
  }
  std::memcpy(gFriction, numeric(m, "exo_friction", 15), sizeof gFriction);
  std::memcpy(gPassive, numeric(m, "human_passive", 15), sizeof gPassive);
  std::memcpy(gNeutral, numeric(m, "neutral", 5), sizeof gNeutral);
  std::memcpy(gItsmc, numeric(m, "itsmc", 28), sizeof gItsmc);
  std::memcpy(gLimit, numeric(m, "exo_torque_limit", 5), sizeof gLimit);
  std::memcpy(gInitial, numeric(m, "initial", 10), sizeof gInitial);
  gHandBody = mj_name2id(m, mjOBJ_BODY, "human_hand");
  for (const char* c : {"upper_arm", "forearm", "handle"}) {
    Strap s{};
    s.exoSite = mj_name2id(m, mjOBJ_SITE, ("exo_" + std::string(c)).c_str());
    s.humSite = mj_name2id(m, mjOBJ_SITE, ("hum_" + std::string(c)).c_str());
    s.exoBody = m->site_bodyid[s.exoSite];
    s.humBody = m->site_bodyid[s.humSite];
    const double* k = numeric(m, ("strap_" + std::string(c)).c_str(), 4);
    s.k = k[0], s.c = k[1], s.kr = k[2], s.cr = k[3];
    gStraps.push_back(s);
  }
  gStrapQfrc.assign(static_cast<std::size_t>(m->nv), 0.0);
  mjcb_passive = passive;

  const Result ref = run(m, mjINT_RK4, 5e-5, T, false);
  std::printf("# MuJoCo %s, nq=%d nu=%d ntendon=%d, %g s per run, best of %d (process CPU time); reference RK4 "
              "h=0.05 ms: ISE %.6g, cuff RMS %.6g %.6g %.6g\n",
              mj_versionString(), m->nq, m->nu, m->ntendon, T, reps, ref.ise, ref.cuffRms[0], ref.cuffRms[1],
              ref.cuffRms[2]);
  struct Config {
    const char* name;
    int integrator;
    double h;
  };
  for (const Config c : {Config{"mujoco-rk4-1ms", mjINT_RK4, 1e-3}, Config{"mujoco-euler-1ms", mjINT_EULER, 1e-3},
                         Config{"mujoco-euler-0.5ms", mjINT_EULER, 5e-4}, Config{"mujoco-euler-0.25ms", mjINT_EULER, 2.5e-4}}) {
    double best = 1e300;
    Result r;
    for (int k = 0; k < reps; ++k) {
      r = run(m, c.integrator, c.h, T, true);
      best = std::min(best, r.usPerPeriod);
    }
    double err = 0, metric = std::abs(r.ise - ref.ise) / ref.ise;
    for (int i = 0; i < 10; ++i) err = std::max(err, std::abs(r.finalQ[i] - ref.finalQ[i]));
    for (int i = 0; i < 3; ++i) metric = std::max(metric, std::abs(r.cuffRms[i] - ref.cuffRms[i]) / ref.cuffRms[i]);
    std::printf("%s %.3f %.2f %.3e %.3e\n", c.name, best, 1e3 / best, metric, err);
  }
  mj_deleteModel(m);
  return 0;
}
