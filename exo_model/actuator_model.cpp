#include "exo_model/actuator_model.h"

#include <cmath>

#include "core/error.h"

namespace exo {

ExoActuatorModel::ExoActuatorModel(const ExoParams& params, double controlPeriod)
    : m_dynamics(params.actuatorDynamics) {
  EXO_THROW_UNLESS(controlPeriod > 0 && std::isfinite(controlPeriod),
                   "control period must be > 0 s, got {}", controlPeriod);
  for (int i = 0; i < kNumJoints; ++i) {
    const ActuatorParams& a = params.actuators[static_cast<std::size_t>(i)];
    m_limit[i] = a.torqueLimit;
    m_alpha[i] = (m_dynamics && a.bandwidthHz > 0)
                     ? 1.0 - std::exp(-2.0 * 3.14159265358979323846 * a.bandwidthHz * controlPeriod)
                     : 1.0;
    m_delaySteps[static_cast<std::size_t>(i)] =
        m_dynamics ? static_cast<int>(std::lround(a.delay / controlPeriod)) : 0;
  }
  reset();
}

void ExoActuatorModel::reset() {
  m_output.setZero();
  for (int i = 0; i < kNumJoints; ++i)
    m_queue[static_cast<std::size_t>(i)].assign(
        static_cast<std::size_t>(m_delaySteps[static_cast<std::size_t>(i)]), 0.0);
}

Vector5 ExoActuatorModel::saturate(const Vector5& u) const {
  return u.cwiseMax(-m_limit).cwiseMin(m_limit);
}

Vector5 ExoActuatorModel::update(const Vector5& commanded) {
  const Vector5 cmd = saturate(commanded);
  for (int i = 0; i < kNumJoints; ++i) {
    auto& q = m_queue[static_cast<std::size_t>(i)];
    double delayed = cmd[i];
    if (!q.empty()) {
      q.push_back(cmd[i]);
      delayed = q.front();
      q.pop_front();
    }
    m_output[i] += m_alpha[i] * (delayed - m_output[i]);
  }
  return m_output;
}

}  // namespace exo
