#pragma once
#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "coupling/world.h"
#include "human_model/human_params.h"

namespace exo::test {

/// The default subject with an exo adjusted to it (aligned: same lengths, same joint centres).
inline coupling::WorldParams alignedWorld(const Vector5& posture) {
  coupling::WorldParams p;
  p.human = human::makeSubject("male50");
  p.exo = makeExoParams(KinematicPreset::kAnatomical, p.human.upper_arm.length, p.human.forearm.length);
  p.strapPosture = posture;
  return p;
}

/// Noise-free, instantaneous sensors (the `ideal` preset), and the sensor layer on the plant's
/// own kinematics (the default when sensorKinematics is empty).
inline void idealSensors(coupling::WorldParams& p) { p.sensors = coupling::idealSensors(); }

inline Vector5 neutralPosture() {
  Vector5 q;
  q << 0.5, 0.3, 0.0, 1.57, 0.0;
  return q;
}

inline Vector5 randomPosture(Rng& rng) {
  Vector5 q = neutralPosture();
  for (int i = 0; i < 5; ++i) q[i] += sampleUniform(rng, -0.25, 0.25);
  return q;
}

/// dy/dt from the Simbody system at the world's current state (its state() with every input
/// applied), in the plant's layout: [q_e, q_h, u_e, u_h, z], human in convention coordinates.
inline coupling::RecursivePlant::Y simbodyDerivative(const coupling::World& w, const ExoVector& exoTorque) {
  using coupling::RecursivePlant;
  using Y = RecursivePlant::Y;
  SimTK::State s = w.state();
  w.exo().setActuatorTorques(s, exoTorque);
  w.system().realize(s, SimTK::Stage::Acceleration);
  const auto& matter = w.exo().matter();
  const Vector5 sign(1, -1, 1, 1, 1);
  const std::array<int, 5> hu = {matter.getMobilizedBody(w.human().upper_arm).getFirstUIndex(s),
                                 matter.getMobilizedBody(w.human().upper_arm).getFirstUIndex(s) + 1,
                                 matter.getMobilizedBody(w.human().upper_arm).getFirstUIndex(s) + 2,
                                 matter.getMobilizedBody(w.human().forearm).getFirstUIndex(s),
                                 matter.getMobilizedBody(w.human().hand).getFirstUIndex(s)};
  const RecursivePlant::Layout L = RecursivePlant::layoutFor(w.numExoJoints());
  Y d = Y::Zero(L.size);
  d.segment(L.qExo, w.numExoJoints()) = w.exo().getQDot(s);
  d.segment<5>(L.qHuman) = w.human().getJointSpeeds(s);
  d.segment(L.uExo, w.numExoJoints()) = w.exo().getQDotDot(s);
  for (int j = 0; j < 5; ++j) d[L.uHuman + j] = sign[j] * s.getUDot()[hu[static_cast<std::size_t>(j)]];
  EXO_DEMAND(s.getNZ() == human::kNumActivations, "unexpected z");
  for (int i = 0; i < human::kNumActivations; ++i) d[L.z + i] = s.getZDot()[i];
  return d;
}

/// Steps a world in closed loop, `periods` control periods: the controller on the world's
/// observation, the human's motor control on the truth, `beforeStep(t)` (loads), then the step;
/// returns the truth of every period (stops at the first failed step, which it reports).
template <class Ctrl, class Human, class BeforeStep>
std::vector<coupling::TruthSnapshot> stepClosedLoop(coupling::World& w, Ctrl& ctrl, Human& human, int periods,
                                                    BeforeStep beforeStep) {
  std::vector<coupling::TruthSnapshot> out;
  for (int k = 0; k < periods; ++k) {
    const double t = w.time();
    w.setExoCommand(ctrl.update(w.observe()));
    const coupling::TruthSnapshot& tr = w.truth();
    w.setHumanControls(human.update({t, tr.humanQ, tr.humanQDot, tr.activations, tr.torqueActivations}));
    beforeStep(t);
    const coupling::StepStatus st = w.step();
    EXPECT_EQ(st, coupling::StepStatus::kOk) << w.statusMessage();
    if (st != coupling::StepStatus::kOk) break;
    out.push_back(w.truth());
  }
  return out;
}

}  // namespace exo::test
