#include "exo_model/actuator_model.h"

#include <cmath>

#include "core/error.h"

namespace exo {

ExoActuatorModel::ExoActuatorModel(const ExoParams& params, double controlPeriod)
    : m_n(params.numJoints()), m_dynamics(params.actuatorDynamics) {
  EXO_THROW_UNLESS(controlPeriod > 0 && std::isfinite(controlPeriod),
                   "control period must be > 0 s, got {}", controlPeriod);
  m_limit.resize(m_n);
  m_alpha.resize(m_n);
  m_output.setZero(m_n);
  for (int i = 0; i < m_n; ++i) {
    const ActuatorParams& a = params.actuators[static_cast<std::size_t>(i)];
    m_limit[i] = params.isPassive(i) ? 0.0 : a.torqueLimit;  // a passive joint has no drive
    m_alpha[i] = (m_dynamics && a.bandwidthHz > 0)
                     ? 1.0 - std::exp(-2.0 * 3.14159265358979323846 * a.bandwidthHz * controlPeriod)
                     : 1.0;
    const int steps = m_dynamics ? static_cast<int>(std::lround(a.delay / controlPeriod)) : 0;
    m_delaySteps[static_cast<std::size_t>(i)] = steps;
    m_queue[static_cast<std::size_t>(i)] = DelayLine<double>(static_cast<std::size_t>(steps), 0.0);
  }
  reset();
}

void ExoActuatorModel::reset() {
  m_output.setZero();
  for (int i = 0; i < m_n; ++i) m_queue[static_cast<std::size_t>(i)].reset(0.0);
}

ExoVector ExoActuatorModel::saturate(const ExoVector& u) const {
  return u.cwiseMax(-m_limit).cwiseMin(m_limit);
}

ExoVector ExoActuatorModel::update(const ExoVector& commanded) {
  const ExoVector cmd = saturate(commanded);
  for (int i = 0; i < m_n; ++i) {
    const double delayed = m_queue[static_cast<std::size_t>(i)].push(cmd[i]);
    m_output[i] += m_alpha[i] * (delayed - m_output[i]);
  }
  return m_output;
}

}  // namespace exo
