// The recursive engine (coupling/plant.h) against the Simbody system of the same World: the
// state derivative at random states (postures over the ranges and past the exo's stops, speeds,
// activations, controls with a short-range reference, actuator torques, external loads on the
// exo and the human, misaligned exo, sampled subjects) to 1e-10 relative; trajectories of both
// engines under the same inputs to 1e-9; the engine choice and its errors.
#include <gtest/gtest.h>

#include "control/registry.h"
#include "human_model/motor_control.h"
#include "human_model/population.h"
#include "world_test_util.h"

namespace exo::coupling {
namespace {

using Y = RecursivePlant::Y;

WorldParams recursiveWorld(const human::HumanParams& subject, Rng& rng) {
  WorldParams p;
  p.human = subject;
  p.exo = makeExoParams(KinematicPreset::kAnatomical, subject.upper_arm.length, subject.forearm.length);
  p.strapPosture = test::randomPosture(rng);
  p.exoShoulderOffset = Vector3(sampleUniform(rng, -0.01, 0.01), sampleUniform(rng, -0.01, 0.01), 0.0);
  p.integrator = {IntegratorKind::kMidpoint, 1e-3, Dynamics::kRecursive};
  p.loads.push_back(resolveLoadSite(p.exo, "human_hand", Vector3(0.01, -0.08, 0.02)));
  p.loads.push_back(resolveLoadSite(p.exo, "human_upper_arm", Vector3(0.0, -0.1, 0.0)));
  ExternalLoadSite sensed = resolveLoadSite(p.exo, "exo_link3", Vector3(0.02, -0.1, 0.01));
  sensed.sensed = true;
  p.loads.push_back(sensed);
  return p;
}

double checkDerivatives(const human::HumanParams& subject, std::uint64_t seed, int samples) {
  Rng rng = makeRng(seed);
  World w(recursiveWorld(subject, rng));
  EXPECT_EQ(w.dynamics(), Dynamics::kRecursive);
  double worst = 0;
  for (int n = 0; n < samples; ++n) {
    Vector5 qe = test::randomPosture(rng), qh = test::randomPosture(rng), ue, uh, u;
    if (n % 4 == 3) qe[n % 5] = w.params().exo.limits[static_cast<std::size_t>(n % 5)].upper + 0.02;  // into a stop
    human::MuscleVector a;
    human::TorqueActuatorVector ta;
    human::HumanControls c;
    for (int j = 0; j < 5; ++j) {
      ue[j] = sampleUniform(rng, -2, 2);
      uh[j] = ue[j] + sampleUniform(rng, -0.3, 0.3);
      u[j] = sampleUniform(rng, -10, 10);
      c.reserve[j] = sampleUniform(rng, -0.2, 0.2);
      c.reference_angle[j] = qh[j] + sampleUniform(rng, -0.02, 0.02);
    }
    for (int i = 0; i < human::kNumMuscles; ++i) {
      a[i] = sampleUniform(rng, 0, 0.5);
      c.muscle_excitation[i] = sampleUniform(rng, 0, 1);
    }
    for (int k = 0; k < human::kNumTorqueActuators; ++k) {
      ta[k] = sampleUniform(rng, -0.5, 0.5);
      c.torque_excitation[k] = sampleUniform(rng, -1, 1);
    }
    c.has_reference = n % 2 == 0;
    qh += Vector5::Constant(0.01);  // the cuffs deflected
    w.reset(qe, ue, qh, uh, a, ta);
    c.reference_length = w.human().calcMuscleLengths(w.state()) + human::MuscleVector::Constant(0.003);
    w.setHumanControls(c);
    std::array<Vector3, 3> F;
    for (std::size_t site = 0; site < 3; ++site) {
      F[site] = Vector3(sampleUniform(rng, -20, 20), sampleUniform(rng, -20, 20), sampleUniform(rng, -20, 20));
      w.setExternalForce(static_cast<int>(site), F[site]);
    }
    // A copy of the world's engine, at its state, with the same inputs (the world hands inputs
    // to its engine when it steps).
    RecursivePlant plant = *w.plant();
    plant.setExoTorque(u);
    plant.setHumanControls(c);
    for (std::size_t site = 0; site < 3; ++site) plant.setLoadForce(site, F[site]);
    Y ydot;
    plant.calcDerivative(plant.y(), ydot);
    const Y ref = test::simbodyDerivative(w, u);
    const double e = (ydot - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-10) << subject.name << " sample " << n << "\nplant   " << ydot.transpose() << "\nsimbody " << ref.transpose();
  }
  return worst;
}

TEST(RecursivePlant, DerivativeEqualsSimbodysOverRandomStates) {
  for (const char* name : {"male50", "female05", "male95", "spastic_elbow"})
    std::printf("%s: largest relative difference of dy/dt %.2e\n", name, checkDerivatives(human::makeSubject(name), 5, 40));
  const human::PopulationSampler sampler(3);
  for (std::uint64_t i = 0; i < 3; ++i) checkDerivatives(sampler.sample(i), 40 + i, 20);
  // With compliant tendons (the fibre-tendon equilibrium in both engines' force law).
  for (const char* name : {"male50", "female05"}) {
    human::HumanParams h = human::makeSubject(name);
    h.tendon = human::TendonModel::kCompliant;
    std::printf("%s, compliant tendons: largest relative difference of dy/dt %.2e\n", name, checkDerivatives(h, 50, 20));
  }
}


/// The default-like world (itsmc, the human holding against a load on the hand, a sensed load on
/// the exo) stepped by one engine; returns the truth of every period.
std::vector<TruthSnapshot> runEngine(Dynamics dynamics, IntegratorKind kind, int periods) {
  WorldParams p = test::alignedWorld(test::neutralPosture());
  p.integrator = {kind, 1e-3, dynamics};
  test::idealSensors(p);  // quantised sensors would turn round-off into whole LSB steps
  p.loads.push_back(resolveLoadSite(p.exo, "human_hand", Vector3(0, -0.08, 0)));
  ExternalLoadSite sensed = resolveLoadSite(p.exo, "exo_link4", Vector3(0.0, -0.05, 0.0));
  sensed.sensed = true;
  p.loads.push_back(sensed);
  World w(p);
  EXPECT_EQ(w.dynamics(), dynamics);
  auto ctrl = control::buildController({"itsmc", {}, {}}, p.exo, p.controlPeriod, 0.01);
  human::MotorController human(p.human, human::IntendedMotion(test::neutralPosture()).reach(test::neutralPosture() + Vector5::Constant(0.1), 1.0));
  human::MotorController* hp = &human;
  w.reset(test::neutralPosture(), Vector5::Zero(), std::nullopt, std::nullopt,
          hp->holdingSolution(test::neutralPosture()).muscle_activation);
  return test::stepClosedLoop(w, ctrl->controller(), human, periods, [&](double t) {
    w.setExternalForce(0, Vector3(3 * std::sin(7 * t), 2 * std::cos(5 * t), 1.0));
    w.setExternalForce(1, Vector3(0.0, 5 * std::sin(3 * t), 0.0));
  });
}

TEST(RecursivePlant, TrajectoryMatchesTheSimbodyEngineStepForStep) {
  // The same scheme on both engines: differences are round-off along 1.5 s of closed-loop motion
  // (a reach, itsmc, the motor control, loads on the hand and on the exo, off their body origins).
  // This caught a held-load difference: Simbody holds a load's wrench with the moment arm of the
  // period's start, and so does the recursive engine now (it had recomputed the arm at every
  // evaluation: 2.5e-5 rad apart after 0.6 s).
  for (IntegratorKind kind : {IntegratorKind::kMidpoint, IntegratorKind::kHeun}) {
    const auto a = runEngine(Dynamics::kRecursive, kind, 1500), b = runEngine(Dynamics::kSimbody, kind, 1500);
    ASSERT_EQ(a.size(), b.size());
    double dq = 0, dtau = 0, dcell = 0, dke = 0, dv = 0, vmax = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].cuffVelocityG.size(), b[k].cuffVelocityG.size());
      for (std::size_t c = 0; c < a[k].cuffVelocityG.size(); ++c) {
        dv = std::max(dv, (a[k].cuffVelocityG[c] - b[k].cuffVelocityG[c]).cwiseAbs().maxCoeff());
        vmax = std::max(vmax, b[k].cuffVelocityG[c].cwiseAbs().minCoeff());
      }
      dq = std::max({dq, (a[k].exoQ - b[k].exoQ).cwiseAbs().maxCoeff(), (a[k].humanQ - b[k].humanQ).cwiseAbs().maxCoeff(),
                     (a[k].activations - b[k].activations).cwiseAbs().maxCoeff()});
      dtau = std::max(dtau, (a[k].tauInt - b[k].tauInt).cwiseAbs().maxCoeff());
      for (std::size_t c = 0; c < a[k].loadCells.size(); ++c)
        dcell = std::max(dcell, (a[k].loadCells[c] - b[k].loadCells[c]).cwiseAbs().maxCoeff());
      dke = std::max(dke, std::abs(a[k].kineticEnergy - b[k].kineticEnergy));
      ASSERT_EQ(a[k].t, b[k].t);
    }
    std::printf("%s: max |dq| %.2e rad, |d tau_int| %.2e N m, |d load cell| %.2e, |d KE| %.2e J, |d cuff velocity| %.2e m/s\n",
                toString(kind), dq, dtau, dcell, dke, dv);
    EXPECT_LT(dq, 1e-9);
    EXPECT_LT(dtau, 1e-7);
    EXPECT_LT(dcell, 1e-7);
    EXPECT_LT(dke, 1e-9);
    // The cuffs' velocities (the apparent-impedance and cuff-power series), every axis of which
    // moves during the reach (vmax: the largest smallest-axis speed).
    EXPECT_LT(dv, 1e-9);  // measured 2.9e-11 m/s
    EXPECT_GT(vmax, 1e-3);
  }
}

TEST(World, ALoadAtAnExoFrameActsAtThatFramesOriginPlusTheGivenPoint) {
  // "exo_handle" and "exo_end_effector" name frames on a link; the given point is an offset from
  // the frame's origin in link axes, so the site is on the frame's link at p_L + point.
  for (KinematicPreset preset : {KinematicPreset::kAnatomical, KinematicPreset::kSeedDh}) {
    const ExoParams exo = makeExoParams(preset, 0.3, 0.27);
    for (const char* name : {"exo_handle", "exo_end_effector"}) {
      const int f = exo.findFrame(std::string(name) == "exo_handle" && exo.findFrame("handle") >= 0 ? "handle" : "end_effector");
      ASSERT_GE(f, 0) << name;
      const ExoFrameSpec& spec = exo.frames[static_cast<std::size_t>(f)];
      for (const Vector3& point : {Vector3(0.01, -0.02, 0.03), Vector3(-0.05, 0.0, 0.004)}) {
        const ExternalLoadSite site = resolveLoadSite(exo, name, point);
        EXPECT_EQ(site.body, LoadBody::kExoLink);
        EXPECT_EQ(site.exoLink, spec.link) << name;
        for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(site.point[k], spec.p_L[k] + point[k]) << name << " axis " << k;
      }
    }
  }
}

/// The aligned world, ideal sensors, with or without its straps, and three sensed load sites on
/// the named exo links at distinct points; kSiteForces are the forces the tests put on them.
const std::array<Vector3, 3> kSiteForces = {Vector3(4, -7, 2), Vector3(-3, 1, 9), Vector3(6, 5, -8)};
WorldParams sensedSitesWorld(Dynamics d, bool withStraps, const std::array<const char*, 3>& links) {
  WorldParams p = test::alignedWorld(test::neutralPosture());
  p.integrator = {IntegratorKind::kMidpoint, 1e-3, d};
  test::idealSensors(p);
  if (!withStraps) p.straps.clear();
  const std::array<Vector3, 3> points = {Vector3(0.03, -0.1, 0.02), Vector3(-0.02, -0.12, 0.0), Vector3(0.0, -0.05, 0.03)};
  for (std::size_t j = 0; j < 3; ++j) {
    ExternalLoadSite site = resolveLoadSite(p.exo, links[j], points[j]);
    site.sensed = true;
    p.loads.push_back(site);
  }
  return p;
}

TEST(World, SensedLoadsEnterTheTrueInteractionTorqueAsJacobianTransposeTimesForce) {
  // No straps, three sensed sites: the true tau_int is sum_j J_j^T F_j with J_j the site point's
  // Jacobian by central differences of its position in ground (Simbody's kinematics), both engines.
  for (Dynamics d : {Dynamics::kRecursive, Dynamics::kSimbody}) {
    const WorldParams p = sensedSitesWorld(d, false, {"exo_link1", "exo_link3", "exo_link4"});
    World w(p);
    w.reset(test::neutralPosture(), Vector5::Zero());
    for (std::size_t j = 0; j < 3; ++j) w.setExternalForce(static_cast<int>(j), kSiteForces[j]);
    ASSERT_EQ(w.step(), StepStatus::kOk);
    const SimTK::State& s = w.state();
    const Vector5 q = w.exo().getQ(s);
    Vector5 expected = Vector5::Zero();
    const double h = 1e-6;
    for (int i = 0; i < 5; ++i) {
      SimTK::State sp = s, sm = s;
      Vector5 qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      w.exo().setQ(sp, qp);
      w.exo().setQ(sm, qm);
      w.system().realize(sp, SimTK::Stage::Position);
      w.system().realize(sm, SimTK::Stage::Position);
      for (std::size_t j = 0; j < 3; ++j) {
        const auto& body = w.exo().link(p.loads[j].exoLink);
        const SimTK::Vec3 pt(p.loads[j].point[0], p.loads[j].point[1], p.loads[j].point[2]);
        const SimTK::Vec3 dp = (body.findStationLocationInGround(sp, pt) - body.findStationLocationInGround(sm, pt)) / (2 * h);
        expected[i] += dp[0] * kSiteForces[j][0] + dp[1] * kSiteForces[j][1] + dp[2] * kSiteForces[j][2];
      }
    }
    EXPECT_LT((w.truth().tauInt - expected).cwiseAbs().maxCoeff(), 1e-7) << toString(d) << "\n"
                                                                         << w.truth().tauInt.transpose() << "\n" << expected.transpose();
    EXPECT_GT(expected.cwiseAbs().maxCoeff(), 0.5);
  }
}

TEST(World, EverySensedLoadSiteReadsItsOwnForceInItsLinkFrame) {
  // Three sensed sites on three exo links after the straps' load cells, distinct forces: each
  // virtual load cell reads [0; R_GL^T F] of its own site (R_GL from the Simbody state), both
  // engines, and the straps' cells keep their own readings (equal to a world without the loads).
  for (Dynamics d : {Dynamics::kRecursive, Dynamics::kSimbody}) {
    const WorldParams p = sensedSitesWorld(d, true, {"exo_link2", "exo_link3", "exo_link4"});
    World w(p);
    w.reset(test::neutralPosture(), Vector5::Zero());
    const std::size_t nStraps = w.straps().size();
    ASSERT_GT(nStraps, 0u);
    for (std::size_t j = 0; j < 3; ++j) w.setExternalForce(static_cast<int>(j), kSiteForces[j]);
    ASSERT_EQ(w.step(), StepStatus::kOk);
    const TruthSnapshot& tr = w.truth();
    ASSERT_EQ(tr.loadCells.size(), nStraps + 3);
    const SimTK::State& s = w.state();
    for (std::size_t j = 0; j < 3; ++j) {
      const int link = p.loads[j].exoLink;
      const SimTK::Vec3 f = ~w.exo().link(link).getBodyRotation(s) * SimTK::Vec3(kSiteForces[j][0], kSiteForces[j][1], kSiteForces[j][2]);
      const Vector6& cell = tr.loadCells[nStraps + j];
      EXPECT_LT(cell.head<3>().norm(), 1e-15) << toString(d) << " site " << j;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(cell[3 + k], f[k], 1e-12) << toString(d) << " site " << j << " axis " << k;
    }
    // The straps' cells: as in the same world whose loads are zero, to what 1 ms of the loads
    // moves the exo (a few micrometres against ~3 kN/m: <0.1 N), far below the site forces.
    World w0(p);
    w0.reset(test::neutralPosture(), Vector5::Zero());
    ASSERT_EQ(w0.step(), StepStatus::kOk);
    for (std::size_t c = 0; c < nStraps; ++c)
      EXPECT_LT((tr.loadCells[c] - w0.truth().loadCells[c]).cwiseAbs().maxCoeff(), 0.1) << toString(d) << " strap " << c;
  }
}

TEST(RecursivePlant, EngineFollowsTheIntegratorUnlessChosen) {
  EXPECT_EQ(resolveDynamics({IntegratorKind::kMidpoint, 1e-3, std::nullopt}), Dynamics::kRecursive);
  EXPECT_EQ(resolveDynamics({IntegratorKind::kHeun, 1e-3, std::nullopt}), Dynamics::kRecursive);
  EXPECT_EQ(resolveDynamics({IntegratorKind::kRungeKuttaMerson, 1e-5, std::nullopt}), Dynamics::kSimbody);
  EXPECT_EQ(resolveDynamics({IntegratorKind::kMidpoint, 1e-3, Dynamics::kSimbody}), Dynamics::kSimbody);
  try {
    resolveDynamics({IntegratorKind::kCvodeBdf, 1e-6, Dynamics::kRecursive});
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("heun or midpoint only, got integrator cvode-bdf"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseDynamics("simbody"), Dynamics::kSimbody);
  EXPECT_THROW(parseDynamics("mujoco"), std::exception);
}

TEST(RecursivePlant, StateOfTheRecursiveEngineIsReadableAsASimbodyState) {
  // Queries that need a Simbody state (exports, energies) see the recursive engine's state.
  const auto run = [](Dynamics d) {
    WorldParams p = test::alignedWorld(test::neutralPosture());
    p.integrator = {IntegratorKind::kMidpoint, 1e-3, d};
    World w(p);
    Vector5 v;
    v << 0.3, -0.2, 0.1, 0.4, -0.3;
    w.reset(test::neutralPosture(), v);
    for (int k = 0; k < 200; ++k) EXPECT_EQ(w.step(), StepStatus::kOk);
    return std::tuple{w.calcEnergy(), w.calcKineticEnergy(), w.truth().kineticEnergy, w.exo().getQ(w.state()),
                      w.human().getJointSpeeds(w.state())};
  };
  const auto [e1, k1, kt1, q1, v1] = run(Dynamics::kRecursive);
  const auto [e2, k2, kt2, q2, v2] = run(Dynamics::kSimbody);
  EXPECT_NEAR(e1, e2, 1e-10);
  EXPECT_NEAR(k1, k2, 1e-10);
  EXPECT_NEAR(kt1, k1, 1e-12);  // the engine's own kinetic energy equals Simbody's on its state
  EXPECT_LT((q1 - q2).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_LT((v1 - v2).cwiseAbs().maxCoeff(), 1e-10);
}

}  // namespace
}  // namespace exo::coupling
