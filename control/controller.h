#pragma once
/// The controller interface. Every controller reads only an Observation (encoders and load
/// cells, core/observation.h) and its own nominal model; none sees the simulated truth.
#include <memory>
#include <string>
#include <vector>

#include "core/observation.h"
#include "core/types.h"
#include "exo_model/exo_dynamics.h"

namespace exo::control {

/// What a controller is built with.
struct ControllerSetup {
  const ExoDynamics* model{nullptr};       ///< the controller's nominal model (not owned)
  Vector5 torqueLimit{Vector5::Constant(40.0)};  ///< actuator limits |u_i| [N·m]
  double controlPeriod{0.001};             ///< [s]
  double policyPeriod{0.010};              ///< [s] (gain policies)
};

/// Internals a controller exposes for recording and plots (zeros when not applicable).
struct ControllerDiagnostics {
  Vector5 s{Vector5::Zero()};       ///< sliding variable [N·m]
  Vector5 k1{Vector5::Zero()};      ///< reaching-law gains in use
  Vector5 k2{Vector5::Zero()};
  Vector5 k3{Vector5::Zero()};
  Vector5 uEq{Vector5::Zero()};     ///< equivalent control [N·m]
  Vector5 uSw{Vector5::Zero()};     ///< switching control [N·m]
  std::vector<double> estimates;    ///< adaptive parameter estimates (passivity)
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  /// Clears integrators, filters and adaptive state for a new episode.
  virtual void reset() = 0;
  /// One control period: the torque command u [N·m], already within the torque limits.
  virtual Vector5 update(const Observation& obs) = 0;
  virtual const ControllerDiagnostics& diagnostics() const { return m_diag; }

 protected:
  ControllerDiagnostics m_diag;
};

/// Clamp to the actuator limits.
inline Vector5 saturate(const Vector5& u, const Vector5& limit) {
  return u.cwiseMax(-limit).cwiseMin(limit);
}

}  // namespace exo::control
