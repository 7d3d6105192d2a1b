// Straps against independent computations: zero force when aligned at rest, Newton's third law
// from the body forces the elements apply, and tau_int from the load cells against the
// generalised force those body forces produce on the exo's mobilities (Simbody's J^T).
#include <gtest/gtest.h>

#include "world_test_util.h"

namespace exo::coupling {
namespace {

using test::alignedWorld;
using test::idealSensors;
using test::randomPosture;

TEST(Strap, ForceIsZeroWhenHumanAndExoAreAlignedAtRest) {
  Rng rng = makeRng(7);
  World w(alignedWorld(test::neutralPosture()));
  for (int n = 0; n < 10; ++n) {
    const Vector5 q = randomPosture(rng);  // aligned at any posture, not only the strap-on one
    w.reset(q, Vector5::Zero());
    for (const CuffWrench& c : w.truth().cuffs) {
      EXPECT_LT(c.force_G.norm(), 1e-9);
      EXPECT_LT(c.torque_G.norm(), 1e-9);
    }
  }
}

TEST(Strap, ExponentialAndFreePlayCuffsGiveNoNaNAtZeroDeflection) {
  WorldParams p = alignedWorld(test::neutralPosture());
  p.straps[0].model = StrapModel::kExponential;
  p.straps[1].freePlay = 0.005;
  World w(p);
  w.reset(test::neutralPosture(), Vector5::Zero());
  for (const CuffWrench& c : w.truth().cuffs) {
    EXPECT_TRUE(c.w_C.allFinite());
    EXPECT_LT(c.force_G.norm(), 1e-9);  // round-off of coinciding frames only
  }
}

TEST(Strap, EachCuffAxisForceIsMinusTheGradientOfItsDocumentedPotential) {
  // strap.h: v_i = 1/2 k_i d_i^2 (linear) or k_i x0^2 (e^(d_i/x0) - 1 - d_i/x0) (exponential),
  // d_i = max(|x_i| - play, 0). The force law at zero velocity against -dv_i/dx_i by central
  // differences of those formulas (written here), over a grid of deflections on both sides of
  // the free play, and the tangent stiffness at rest equal to k_i for both models.
  for (StrapModel model : {StrapModel::kLinear, StrapModel::kExponential}) {
    for (double play : {0.0, 0.004}) {
      StrapParams sp;
      sp.model = model;
      sp.freePlay = play;
      sp.exponentialScale = 0.008;
      const auto potential = [&](int i, double x) {
        const double d = std::max(std::abs(x) - play, 0.0), k = sp.stiffness[i], x0 = sp.exponentialScale;
        return model == StrapModel::kLinear ? 0.5 * k * d * d : k * x0 * x0 * (std::exp(d / x0) - 1 - d / x0);
      };
      for (double x = -0.03; x <= 0.0301; x += 0.0015) {
        const Vector3 f = calcCuffForceLaw(sp, Vector3(x, -0.7 * x, 0.4 * x), Vector3::Zero());
        for (int i = 0; i < 3; ++i) {
          const double xi = std::array<double, 3>{x, -0.7 * x, 0.4 * x}[static_cast<std::size_t>(i)];
          if (std::abs(std::abs(xi) - play) < 1e-4) continue;  // the kink of the free play
          const double h = 1e-6, g = (potential(i, xi + h) - potential(i, xi - h)) / (2 * h);
          EXPECT_NEAR(f[i], -g, 1e-6 * std::max(1.0, std::abs(g))) << static_cast<int>(model) << " play " << play << " x " << xi << " axis " << i;
        }
      }
      // Beyond the play the spring acts; at rest its tangent stiffness is k.
      const double d = 1e-7;
      for (int i = 0; i < 3; ++i) {
        Vector3 xp = Vector3::Zero(), xm = Vector3::Zero();
        xp[i] = play + 2 * d;
        xm[i] = play + d;
        const double kt = -(calcCuffForceLaw(sp, xp, Vector3::Zero())[i] - calcCuffForceLaw(sp, xm, Vector3::Zero())[i]) / d;
        EXPECT_NEAR(kt, sp.stiffness[i], 1e-3 * sp.stiffness[i]) << static_cast<int>(model) << " play " << play << " axis " << i;
      }
    }
  }
}

/// A random misaligned state: exo and human differ by a few centimetres and degrees, and move.
void randomState(World& w, Rng& rng) {
  const Vector5 qe = randomPosture(rng);
  Vector5 qh = qe, ve, vh;
  for (int i = 0; i < 5; ++i) {
    qh[i] += sampleUniform(rng, -0.05, 0.05);
    ve[i] = sampleUniform(rng, -1, 1);
    vh[i] = sampleUniform(rng, -1, 1);
  }
  w.reset(qe, ve, qh, vh);
}

TEST(Strap, NewtonsThirdLawAtRandomStates) {
  Rng rng = makeRng(8);
  for (StrapModel model : {StrapModel::kLinear, StrapModel::kExponential}) {
    WorldParams p = alignedWorld(test::neutralPosture());
    p.straps[0].stiffness = Vector3(2000, 3500, 4500);  // anisotropic cuff
    for (auto& s : p.straps) s.model = model;
    World w(p);
    for (int n = 0; n < 10; ++n) {
      randomState(w, rng);
      const SimTK::State& s = w.state();
      w.system().realize(s, SimTK::Stage::Velocity);
      for (const Strap& st : w.straps()) {
        SimTK::Vector_<SimTK::SpatialVec> F(w.exo().matter().getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
        st.addBodyForces(s, F);
        const int e = st.exoBody().getMobilizedBodyIndex(), h = st.humanBody().getMobilizedBodyIndex();
        // Equal and opposite forces.
        EXPECT_LT((F[e][1] + F[h][1]).norm(), 1e-9 * std::max(1.0, F[e][1].norm()));
        EXPECT_GT(F[e][1].norm(), 1.0);  // a real deflection: the check is not vacuous
        // No net moment about the ground origin (moments at body origins + origin x force).
        const SimTK::Vec3 Me = F[e][0] + st.exoBody().getBodyOriginLocation(s) % F[e][1];
        const SimTK::Vec3 Mh = F[h][0] + st.humanBody().getBodyOriginLocation(s) % F[h][1];
        EXPECT_LT((Me + Mh).norm(), 1e-9 * std::max(1.0, Me.norm()));
      }
    }
  }
}

TEST(Strap, LoadCellTorqueEqualsTheGeneralisedForceOnTheExoMobilities) {
  Rng rng = makeRng(9);
  WorldParams p = alignedWorld(test::neutralPosture());
  idealSensors(p);
  World w(p);
  for (int n = 0; n < 10; ++n) {
    randomState(w, rng);
    const Observation obs = w.observe();
    const SimTK::State& s = w.state();
    const auto& matter = w.exo().matter();
    SimTK::Vector_<SimTK::SpatialVec> F(matter.getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    for (const Strap& st : w.straps()) st.addBodyForces(s, F);
    // Only the exo's share: zero the human bodies' entries.
    for (SimTK::MobilizedBodyIndex b : {w.human().upper_arm, w.human().forearm, w.human().hand})
      F[b] = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    SimTK::Vector f;
    matter.multiplyBySystemJacobianTranspose(s, F, f);
    const auto idx = w.exo().uIndices(s);
    Vector5 tau;
    for (int i = 0; i < 5; ++i) tau[i] = f[idx[static_cast<std::size_t>(i)]];
    EXPECT_GT(tau.norm(), 0.1);
    EXPECT_LT((obs.tauInt - tau).cwiseAbs().maxCoeff(), 1e-9) << obs.tauInt.transpose() << " vs " << tau.transpose();
    EXPECT_LT((w.truth().tauInt - tau).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Cuff validation against published measurements (docs/sensors_actuators_cuffs.md, "Cuffs").
// Schiebl et al., Sensors 2025 (doi:10.3390/s25154605), subject-group linear regressions of an
// upper-arm cuff on 21 subjects [N/mm], (+, -) loading per axis: disto-proximal 2.4 / 2.1,
// latero-medial 3.5 / 2.8, caudo-cranial 3.2 / 4.2; rotational [N m/deg]: about the arm axis
// 0.03 / 0.04, latero-medial 0.22 / 0.20, caudo-cranial 0.18 / 0.19.
TEST(Strap, DefaultCuffStiffnessIsTheMeasuredMedianOfSchieblEtAl2025) {
  const double deg = M_PI / 180;
  const Vector3 paper(0.5 * (3.2 + 4.2) * 1e3, 0.5 * (2.4 + 2.1) * 1e3, 0.5 * (3.5 + 2.8) * 1e3);  // x, y, z [N/m]
  const Vector3 paperRot(0.5 * (0.18 + 0.19) / deg, 0.5 * (0.03 + 0.04) / deg, 0.5 * (0.22 + 0.20) / deg);
  for (const StrapParams& sp : defaultStraps()) {
    if (sp.name == "handle") continue;  // a grasped handle, not a cuff (no measurement: assumption)
    const double h = 1e-3;  // 1 mm, the linear range of the regressions
    for (int i = 0; i < 3; ++i) {
      Vector3 x = Vector3::Zero();
      x[i] = h;
      const double k = -(calcCuffForceLaw(sp, x, Vector3::Zero())[i] - calcCuffForceLaw(sp, -x, Vector3::Zero())[i]) / (2 * h);
      EXPECT_GE(k, 2100.0) << sp.name << " axis " << i;  // the paper's 2.1-4.5 kN/m range
      EXPECT_LE(k, 4500.0) << sp.name << " axis " << i;
      EXPECT_NEAR(k, paper[i], 0.02 * paper[i]) << sp.name << " axis " << i;
      EXPECT_NEAR(sp.rotationalStiffness[i], paperRot[i], 0.03 * paperRot[i]) << sp.name << " axis " << i;
    }
  }
}

/// Work the cuff absorbs over one cycle of a sinusoidal deflection, over the work put in while
/// loading it (the first quarter), integrated numerically through the force law.
double lossPerLoadingWork(const StrapParams& sp, int axis, double frequency) {
  const double X = 0.005, w = 2 * M_PI * frequency, T = 1 / frequency;
  const int n = 40000;
  double loss = 0, loading = 0;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * T / n;  // midpoint rule
    Vector3 x = Vector3::Zero(), v = Vector3::Zero();
    x[axis] = X * std::sin(w * t);
    v[axis] = X * w * std::cos(w * t);
    const double power = -calcCuffForceLaw(sp, x, v)[axis] * v[axis];  // what the loader puts in
    loss += power * T / n;
    if (t < T / 4) loading += power * T / n;
  }
  return loss / loading;
}

TEST(Strap, DefaultCuffLosesAQuarterOfTheLoadingWorkPerCycleAsMeasuredAtExoInterfaces) {
  // Yandell et al., J NeuroEng Rehabil 2017 (doi:10.1186/s12984-017-0247-9): an exosuit-human
  // interface absorbed ~55% of the device's power while loading and returned most of it; about
  // 75% of the device's work per stride reached the joint, i.e. about 25% was lost, at a stride
  // frequency of about 1 Hz. The cuff's viscous damping c = 7 ms x k reproduces that at 1 Hz;
  // analytically the loss over the loading work is 2 pi w tau / (1 + pi w tau / 2).
  const StrapParams sp = defaultStraps()[0];
  for (int axis = 0; axis < 3; ++axis) {
    const double tau = sp.damping[axis] / sp.stiffness[axis];
    const double wt = 2 * M_PI * 1.0 * tau;
    const double numeric = lossPerLoadingWork(sp, axis, 1.0);
    EXPECT_NEAR(numeric, 2 * M_PI * wt / (1 + M_PI * wt / 2), 1e-4) << axis;
    EXPECT_GT(numeric, 0.15) << axis;
    EXPECT_LT(numeric, 0.35) << axis;
    std::printf("cuff axis %d: tau %.4f s, energy lost per cycle / loading work at 0.5, 1, 2 Hz: %.3f %.3f %.3f\n",
                axis, tau, lossPerLoadingWork(sp, axis, 0.5), numeric, lossPerLoadingWork(sp, axis, 2.0));
  }
}

}  // namespace
}  // namespace exo::coupling
