#pragma once
/// Discrete-time actuator dynamics, stepped once per control period (zero-order hold): the
/// commanded torque goes through a compute delay, a first-order torque bandwidth and the torque
/// limit before it reaches the joint. Friction and reflected inertia are in the plant (Simbody).
/// A passive joint (ExoParams::isPassive) has no drive: its torque limit is 0, so its command is
/// dropped.
#include <array>

#include "core/delay_line.h"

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
  ExoVector update(const ExoVector& commanded);
  /// Saturation only (what a controller may use to clip its own command).
  ExoVector saturate(const ExoVector& u) const;
  /// The delay in whole control periods.
  int delaySteps(int joint) const { return m_delaySteps[static_cast<std::size_t>(joint)]; }

 private:
  int m_n;  // joints
  ExoVector m_limit;
  ExoVector m_alpha;  // first-order filter gain per step: 1 - exp(-2 pi f dt)
  PerExoJoint<int> m_delaySteps{};
  PerExoJoint<DelayLine<double>> m_queue;
  ExoVector m_output;
  bool m_dynamics{true};
};

}  // namespace exo
