#pragma once
/// The environment interface PPO trains against. learning/ knows nothing of exoskeletons:
/// scenarios/ binds the world to this interface (docs/architecture.md "The libraries").
///
/// One step() is one policy period: the action (already through the bounded action map) is held
/// for the whole period, and the environment returns the next observation frame. Randomness
/// comes from the Rng the trainer passes in (the worker's own stream), so a run is reproducible.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace exo::learning {

struct StepResult {
  Eigen::VectorXd observation;  ///< the next frame o_{t+1} (after a terminal step: the last one)
  double reward{0.0};
  bool terminated{false};  ///< the episode ended for good: no bootstrap
  bool truncated{false};   ///< time limit: the return is bootstrapped with V(last window)
  /// A non-finite or diverging state (a status, not an exception, docs/architecture.md "Conventions"): the episode is
  /// ended as terminated and its frame is not used; the reward is kept when finite, else 0.
  bool diverged{false};
  /// s_{t+1}, the quantity the eq. 37 Lyapunov terms are evaluated on; empty if none.
  Eigen::VectorXd lyapunovState;
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual int observationDim() const = 0;
  virtual int actionDim() const = 0;
  /// Starts an episode; returns the first frame.
  virtual Eigen::VectorXd reset(Rng& rng) = 0;
  virtual StepResult step(const Eigen::VectorXd& action, Rng& rng) = 0;
  /// Serialised episode state for checkpoints; "" means unsupported (then a resumed run starts
  /// fresh episodes and is not bit-identical to an uninterrupted one).
  virtual std::string saveState() const { return {}; }
  virtual void loadState(const std::string& state) {
    (void)state;
    EXO_THROW("this environment cannot restore a saved state");
  }
};

/// Makes the environment of worker `globalWorkerIndex` (rank * workers + worker).
using EnvironmentFactory = std::function<std::unique_ptr<Environment>(int globalWorkerIndex)>;

}  // namespace exo::learning
