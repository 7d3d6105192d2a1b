#pragma once
/// Adds the exoskeleton to a SimTK::MultibodySystem (so coupling/ can put the human in the same
/// system) and answers kinematic queries on a State of that system.
#include "core/simbody.h"

#include <array>
#include <optional>

#include "core/serial_chain.h"
#include "core/types.h"
#include "exo_model/exo_params.h"

namespace exo {

/// The exo's joint friction (viscous + smoothed Coulomb) and joint stops at (q, q') [N m], as
/// params enable them: what ExoBuilder's joint element applies and the recursive engine too.
ExoVector calcExoJointForces(const ExoParams& p, const ExoVector& q, const ExoVector& qd);
/// The joint stops' potential energy 1/2 k x^2 summed over the joints [J].
double calcExoStopPotential(const ExoParams& p, const ExoVector& q);

/// The exo inside a Simbody system. Built once; holds only handles, every query takes the State.
/// The link mobilizers are Pins (revolute joints) and Sliders (prismatic joints of a URDF exo) in
/// joint order. The reflected rotor inertias D = diag(J_r N^2)
/// (the "armature" of MuJoCo and Drake) are added exactly to the exo's diagonal of the mass
/// matrix by a force element that the system owner creates LAST with addArmature() (it solves
/// the exo's rows with M + D using all other applied forces); Simbody's energy then misses the
/// rotors' kinetic energy, which calcRotorKineticEnergy() supplies. The same element applies the
/// joint friction and the joint stops, so addArmature() is required whatever params say.
class ExoBuilder {
 public:
  /// Adds bodies, joints, friction, stops, gravity-free actuator inputs. Gravity itself is a
  /// system-wide force added by whoever owns the system (ExoSystem, coupling::World).
  /// `X_GB`: pose of the exo base (its shoulder centre and axes) in ground; identity = the exo's
  /// shoulder centre on the ground origin. A shifted base models exo-human joint misalignment.
  ExoBuilder(SimTK::SimbodyMatterSubsystem& matter, SimTK::GeneralForceSubsystem& forces,
             const ExoParams& params, const SimTK::Transform& X_GB = SimTK::Transform());

  const ExoParams& params() const { return m_params; }
  int numJoints() const { return m_params.numJoints(); }
  const SimTK::MobilizedBody& link(int i) const;
  const SimTK::SimbodyMatterSubsystem& matter() const { return m_matter; }

  ExoVector getQ(const SimTK::State& s) const;
  ExoVector getQDot(const SimTK::State& s) const;
  /// Sets the joint angles (and the rotors' coupled angles). Invalidates Position.
  void setQ(SimTK::State& s, const ExoVector& q) const;
  void setQDot(SimTK::State& s, const ExoVector& qdot) const;
  /// Joint accelerations; needs Stage::Acceleration.
  ExoVector getQDotDot(const SimTK::State& s) const;

  /// Actuator torque at the joints [N·m] (applied as mobility forces, zero-order hold: it is a
  /// discrete state variable, set between steps).
  void setActuatorTorques(SimTK::State& s, const ExoVector& u) const;
  ExoVector getActuatorTorques(const SimTK::State& s) const;

  /// Pose of link i's frame in ground X_GL. Needs Stage::Position.
  SimTK::Transform getLinkPose(const SimTK::State& s, int i) const;
  /// Position in ground of a point p_L fixed on link i [m].
  Vector3 findStationInGround(const SimTK::State& s, int link, const Vector3& p_L) const;
  /// Position in ground of a named frame (params().frames).
  Vector3 findFrameOrigin(const SimTK::State& s, const std::string& frame) const;
  /// Translational Jacobian d p_G / d q of a point fixed on a link (3 x n, exo joint order): the
  /// lower rows of calcFrameJacobian.
  ExoJacobian3 calcStationJacobian(const SimTK::State& s, int link, const Vector3& p_L) const;
  /// Spatial Jacobian [omega; v] of a frame fixed on a link, about that point (6 x n). Computed
  /// from the joint axes in ground (column i <= link: [a_i; a_i x (p - p_i)]), no system-sized
  /// matrices; Stage::Position.
  ExoJacobian calcFrameJacobian(const SimTK::State& s, int link, const Vector3& p_L) const;
  /// Joint-space mass matrix of the rigid links alone (no reflected inertia), n x n [kg m^2]:
  /// M_ij = H_i^T K_max(i,j) H_j with H_i joint i's spatial axis in ground and K_k the composite
  /// spatial inertia of links k..n-1 about the ground origin (composite rigid-body algorithm).
  /// It is the exo's block of the system's M (the exo shares no bodies). Stage::Position.
  ExoMatrix calcLinkMassMatrix(const SimTK::State& s) const;

  /// Adds the exo's joint element (friction, joint stops, reflected inertia; each as params()
  /// enables it); call once, after every other force element of the system.
  void addArmature(SimTK::GeneralForceSubsystem& forces) const;
  /// 1/2 q'^T D q' [J], the rotors' kinetic energy (not in Simbody's calcKineticEnergy).
  double calcRotorKineticEnergy(const SimTK::State& s) const;

  /// The links as an Eigen serial chain (core/serial_chain.h): the Pins' own inboard and
  /// outboard frames (so the base pose X_GB is included), the link inertias of params(), the
  /// reflected rotor inertias as armature when `armature` and params().reflectedInertia, and
  /// params().gravity. Reads the mobilizers' default frames, no State needed.
  ExoSerialChain makeSerialChain(bool armature) const;

  /// u indices (into the system's mobility vector) of the joints (first numJoints() entries).
  PerExoJoint<int> uIndices(const SimTK::State& s) const;

 private:
  SimTK::SimbodyMatterSubsystem& m_matter;
  ExoParams m_params;
  PerExoJoint<SimTK::MobilizedBodyIndex> m_links;
  PerExoJoint<SimTK::Transform> m_X_BM;  ///< each mobilizer's M frame in its link
  PerExoJoint<int> m_axisColumn{};        ///< the joint axis: z (2) of a Pin's M, x (0) of a Slider's
  mutable bool m_armatureAdded{false};
  SimTK::Force::DiscreteForces m_actuation;
};

/// A system that holds the exo alone (fixed base, gravity): for kinematics, the nominal model's
/// own copy, exo-only replays of the paper and tests.
class ExoSystem {
 public:
  explicit ExoSystem(const ExoParams& params);
  SimTK::MultibodySystem& system() { return m_system; }
  const SimTK::MultibodySystem& system() const { return m_system; }
  SimTK::SimbodyMatterSubsystem& matter() { return m_matter; }
  const ExoBuilder& exo() const { return *m_exo; }
  /// A realised default state (q = 0) to copy from.
  const SimTK::State& defaultState() const { return m_default; }

 private:
  SimTK::MultibodySystem m_system;
  SimTK::SimbodyMatterSubsystem m_matter;
  SimTK::GeneralForceSubsystem m_forces;
  std::optional<ExoBuilder> m_exo;
  SimTK::State m_default;
};

inline SimTK::Vec3 toVec3(const Vector3& v) { return SimTK::Vec3(v[0], v[1], v[2]); }
inline Vector3 toVector3(const SimTK::Vec3& v) { return Vector3(v[0], v[1], v[2]); }
SimTK::Inertia toInertia(const Matrix3& I);
/// The transform with rotation R (a rotation matrix) and origin p.
SimTK::Transform toTransform(const Matrix3& R, const Vector3& p);

}  // namespace exo
