#pragma once
/// Discrete-time actuator dynamics, stepped once per control period (zero-order hold): the
/// commanded torque goes through a compute delay, a first-order torque bandwidth and the torque
/// limit before it reaches the joint. Friction and reflected inertia are in the plant (Simbody).
#include <array>
#include <deque>

#include "core/types.h"
#include "exo_model/exo_params.h"

namespace exo {

class ExoActuatorModel {
 public:
  /// `controlPeriod` [s]: the step at which update() is called.
  ExoActuatorModel(const ExoParams& params, double controlPeriod);

  /// Back to rest: zero torque, empty delay line.
  void reset();
  /// Takes the command for this control period, returns the torque applied during it [N·m].
  Vector5 update(const Vector5& commanded);
  /// Saturation only (what a controller may use to clip its own command).
  Vector5 saturate(const Vector5& u) const;
  /// The delay in whole control periods.
  int delaySteps(int joint) const { return m_delaySteps[static_cast<std::size_t>(joint)]; }

 private:
  Vector5 m_limit;
  Vector5 m_alpha;  // first-order filter gain per step: 1 - exp(-2 pi f dt)
  std::array<int, kNumJoints> m_delaySteps{};
  std::array<std::deque<double>, kNumJoints> m_queue;
  Vector5 m_output{Vector5::Zero()};
  bool m_dynamics{true};
};

}  // namespace exo
