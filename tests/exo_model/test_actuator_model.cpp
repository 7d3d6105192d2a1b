#include <gtest/gtest.h>

#include <cmath>

#include "exo_model/actuator_model.h"

namespace exo {
namespace {

TEST(ExoActuator, StepResponseIsDelayedFirstOrderAndSaturated) {
  ExoParams p = makeExoParams(KinematicPreset::kAnatomical);
  for (auto& a : p.actuators) {
    a.delay = 0.003;
    a.bandwidthHz = 20.0;
    a.torqueLimit = 5.0;
  }
  const double dt = 0.001;
  ExoActuatorModel act(p, dt);
  EXPECT_EQ(act.delaySteps(0), 3);
  Vector5 cmd = Vector5::Constant(2.0);
  cmd[4] = 100.0;  // beyond the 5 N·m limit
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * 20.0 * dt);
  for (int k = 1; k <= 50; ++k) {
    const Vector5 out = act.update(cmd);
    // Independent: after the 3-step delay, y_k = 1 - (1 - alpha)^(k - 3) of the target.
    const double frac = k <= 3 ? 0.0 : 1.0 - std::pow(1.0 - alpha, k - 3);
    EXPECT_NEAR(out[0], 2.0 * frac, 1e-12) << k;
    EXPECT_NEAR(out[4], 5.0 * frac, 1e-12) << k;
  }
  act.reset();
  EXPECT_EQ(act.update(cmd)[0], 0.0);
}

TEST(ExoActuator, DynamicsOffPassesTheSaturatedCommandThrough) {
  ExoParams p = makeExoParams(KinematicPreset::kAnatomical);
  p.actuatorDynamics = false;
  ExoActuatorModel act(p, 0.001);
  Vector5 cmd;
  cmd << 1, -2, 100, -100, 3;
  const Vector5 out = act.update(cmd);
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[2], p.actuators[2].torqueLimit);
  EXPECT_EQ(out[3], -p.actuators[3].torqueLimit);
}

}  // namespace
}  // namespace exo
