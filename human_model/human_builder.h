#pragma once
/// Adds the human arm (upper arm, forearm, hand; shoulder Gimbal, elbow Pin, pronation Pin) and
/// its actuators (six arm26 muscles, four torque actuators, five reserves, passive joints) to an
/// existing Simbody system. The shoulder centre is the Ground origin (docs/conventions.md); the
/// trunk is not simulated. Gravity is NOT added here: the owner of the system adds one
/// Force::Gravity for everything (HumanOnlySystem does it for the human alone).
///
/// State: muscle and torque-actuator activations are Z variables of the human's force element,
/// so any integrator steps them. The control inputs (HumanControls) are one discrete variable
/// (invalidates Stage::Dynamics), set once per control period (zero-order hold) with
/// HumanHandles::setControls(). A world loop that changes them on an integrator's advanced
/// state must re-initialise that integrator as it does for any discrete-variable change.
#include "core/simbody.h"

#include <array>
#include <memory>

#include "core/types.h"
#include "human_model/arm_forces.h"
#include "human_model/human_params.h"
#include "human_model/muscle_geometry.h"
#include "human_model/muscle_model.h"

namespace exo::human {

class HumanArmForceImpl;

/// What addHumanToSystem() returns: body indices and the accessors the world uses.
class HumanHandles {
 public:
  SimTK::MobilizedBodyIndex upper_arm, forearm, hand;
  SimTK::ForceIndex force;

  const HumanArmModel& model() const { return *m_model; }
  const HumanParams& params() const { return m_model->params; }

  /// Joint angles [rad] / speeds [rad/s], convention order (abduction = -gimbal q1).
  Vector5 getJointAngles(const SimTK::State& s) const;
  void setJointAngles(SimTK::State& s, const Vector5& q) const;
  Vector5 getJointSpeeds(const SimTK::State& s) const;
  void setJointSpeeds(SimTK::State& s, const Vector5& qdot) const;

  /// Zero-order-hold inputs (a discrete variable; invalidates Stage::Dynamics). Values are
  /// clamped to their bounds when used.
  void setControls(SimTK::State& s, const HumanControls& c) const;
  HumanControls getControls(const SimTK::State& s) const;
  /// Activation states (Z variables).
  MuscleVector getMuscleActivations(const SimTK::State& s) const;
  void setMuscleActivations(SimTK::State& s, const MuscleVector& a) const;
  TorqueActuatorVector getTorqueActivations(const SimTK::State& s) const;
  void setTorqueActivations(SimTK::State& s, const TorqueActuatorVector& a) const;

  /// What the force laws read (arm_forces.h): path-body poses and velocities, joint angles and
  /// speeds (Stage::Velocity).
  ArmKinematics getArmKinematics(const SimTK::State& s) const;
  /// The activations, muscles then torque actuators.
  ActivationVector getActivations(const SimTK::State& s) const;
  /// Body poses of ground, upper arm, forearm (Stage::Position).
  BodyPoses getBodyPoses(const SimTK::State& s) const;
  /// Spatial velocities of the same bodies in G (Stage::Velocity).
  std::array<SimTK::SpatialVec, kNumPathBodies> getBodyVelocities(const SimTK::State& s) const;
  /// Musculotendon lengths [m] (Stage::Position) and lengthening speeds [m/s] (Velocity).
  MuscleVector calcMuscleLengths(const SimTK::State& s) const;
  MuscleVector calcMuscleLengtheningSpeeds(const SimTK::State& s) const;
  /// Moment arms r = -dL/dq [m], row = muscle, column = convention joint, by virtual work:
  /// the generalised force of a unit tension along the path (J^T of the segment forces).
  /// Stage::Position.
  MomentArmMatrix calcMomentArms(const SimTK::State& s) const;
  /// Fibre state and force factors of each muscle with the rigid tendon, whatever
  /// HumanParams::tendon (the compliant tendon's depend on the activation: calcMuscleForces)
  /// (Stage::Velocity).
  std::array<MuscleKinematics, kNumMuscles> calcMuscleKinematics(const SimTK::State& s) const;
  /// calcMomentArms and calcMuscleKinematics together, each path computed once (Stage::Velocity).
  void calcMomentArmsAndKinematics(const SimTK::State& s, MomentArmMatrix& r,
                                   std::array<MuscleKinematics, kNumMuscles>& k) const;
  /// Tendon forces at the state's activations (HumanParams::tendon's model), with the
  /// short-range stiffness force of the controls' reference [N] (Stage::Velocity).
  MuscleVector calcMuscleForces(const SimTK::State& s) const;
  /// Passive joint torques (stiffness, damping, limits), convention order (Stage::Velocity).
  Vector5 calcPassiveJointTorques(const SimTK::State& s) const;
  /// Inverse dynamics of the human's own segments with gravity g along -y of G, ignoring every
  /// other force and body: tau = M(q) qdd + C(q, qdot) - G(q), convention order (Stage::Velocity).
  Vector5 calcInverseDynamics(const SimTK::State& s, const Vector5& qdd,
                              double gravity = 9.80665) const;

 private:
  friend HumanHandles addHumanToSystem(SimTK::SimbodyMatterSubsystem&,
                                       SimTK::GeneralForceSubsystem&, const HumanParams&);
  std::shared_ptr<const HumanArmModel> m_model;
  const SimTK::SimbodyMatterSubsystem* m_matter{nullptr};
  const HumanArmForceImpl* m_impl{nullptr};
  /// Indices into the State's q and u of the convention's five coordinates (mobilizer order;
  /// abduction is -q[1]).
  std::array<int, kNumJoints> jointQIndices(const SimTK::State& s) const;
  std::array<int, kNumJoints> jointUIndices(const SimTK::State& s) const;
  /// Generalised force of body forces, convention order.
  Vector5 toJointForces(const SimTK::State& s, const SimTK::Vector_<SimTK::SpatialVec>& F) const;
  /// Adds the path bodies' spatial forces to the system's body-force array.
  void addToSystem(const std::array<SimTK::SpatialVec, kNumPathBodies>& F,
                   SimTK::Vector_<SimTK::SpatialVec>& bodyForces) const;
  friend class HumanArmForceImpl;
};

/// Validates `params` and adds the arm to `matter` (shoulder centre at the Ground origin) and
/// its force element to `forces`.
HumanHandles addHumanToSystem(SimTK::SimbodyMatterSubsystem& matter,
                              SimTK::GeneralForceSubsystem& forces, const HumanParams& params);

/// The human alone with gravity (-9.80665 m/s^2 along y): for tests, the motor controller's
/// internal model and the report.
class HumanOnlySystem {
 public:
  explicit HumanOnlySystem(const HumanParams& params);
  HumanOnlySystem(const HumanOnlySystem&) = delete;  // subsystems refer to m_system
  HumanOnlySystem& operator=(const HumanOnlySystem&) = delete;
  SimTK::MultibodySystem& system() { return m_system; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return m_matter; }
  const HumanHandles& handles() const { return m_handles; }
  /// A fresh default state (zero posture, zero activations and controls).
  SimTK::State makeState() const;

 private:
  SimTK::MultibodySystem m_system;
  SimTK::SimbodyMatterSubsystem m_matter;
  SimTK::GeneralForceSubsystem m_forces;
  SimTK::Force::Gravity m_gravity;
  HumanHandles m_handles;
};

}  // namespace exo::human
