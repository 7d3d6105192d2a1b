#pragma once
/// The human arm in compact recursive algorithms (Eigen, no Simbody): the segments as a serial
/// chain (human_chain.h) and the force laws of arm_forces.h. What the motor controller's internal
/// model runs (a brain does not run a general multibody engine either) and what the world's
/// recursive engine steps (coupling/plant.h). Every quantity equals HumanHandles' on a Simbody
/// system to round-off (tests/human_model/test_arm_dynamics.cpp).
///
/// Data, not code: built once per subject; setConfiguration() computes the kinematics of one
/// (q, q'), which the queries then read (scratch of fixed size: one object, one thread at a time).
#include <array>

#include "core/serial_chain.h"
#include "core/types.h"
#include "human_model/arm_forces.h"

namespace exo::human {

class ArmDynamics {
 public:
  using Chain = SerialChain<kNumJoints>;
  /// The chain's bodies of the segments (0 and 1 are the gimbal's massless links).
  static constexpr int kUpperArmBody = 2, kForearmBody = 3, kHandBody = 4;

  explicit ArmDynamics(const HumanParams& params, const Vector3& gravity_G = Vector3(0, -9.80665, 0));

  const HumanArmModel& model() const { return m_model; }
  const HumanParams& params() const { return m_model.params; }
  const Chain& chain() const { return m_chain; }

  /// The configuration every query below is at: convention joint angles [rad] and speeds [rad/s].
  void setConfiguration(const Vector5& q, const Vector5& qd);
  const ArmKinematics& kinematics() const { return m_k; }
  /// Spatial velocity [omega; v of the origin] in G of chain body `b` (0..4).
  const Eigen::Matrix<double, 6, 1>& bodyVelocity(int b) const { return m_V[static_cast<std::size_t>(b)]; }

  MuscleVector calcMuscleLengths() const;
  MuscleVector calcMuscleLengtheningSpeeds() const;
  /// Moment arms r = -dL/dq [m] (row = muscle) and each muscle's rigid-tendon fibre state, each
  /// path once; optionally the musculotendon lengths [m] and lengthening speeds [m/s] too (what a
  /// compliant tendon's equilibrium needs).
  void calcMomentArmsAndKinematics(MomentArmMatrix& r, std::array<MuscleKinematics, kNumMuscles>& k,
                                   MuscleVector* lengths = nullptr, MuscleVector* speeds = nullptr) const;
  Vector5 calcPassiveJointTorques() const;
  /// Inverse dynamics of the segments alone with gravity: M(q) q'' + C(q, q') q' + G(q) [N m].
  Vector5 calcInverseDynamics(const Vector5& qdd) const;

  /// Converts path-body forces (ArmForces::body) into the chain's body forces, added to `F`.
  static void addPathBodyForces(const std::array<SimTK::SpatialVec, kNumPathBodies>& path, Chain::BodyForces& F);

 private:
  HumanArmModel m_model;
  Chain m_chain;
  Vector5 m_q{Vector5::Zero()}, m_qd{Vector5::Zero()};
  ArmKinematics m_k;
  std::array<Eigen::Matrix<double, 6, 1>, kNumJoints> m_V{};
  mutable PathGeometry m_path;
};

}  // namespace exo::human
