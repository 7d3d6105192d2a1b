#include "human_model/human_builder.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace exo::human {

using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::State;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

constexpr int kNumZ = kNumMuscles + kNumTorqueActuators;
// Control vector layout: excitations, torque excitations, reserves, the reference flag, the
// reference lengths and the reference angles.
constexpr int kReserve0 = kNumMuscles + kNumTorqueActuators;
constexpr int kRefFlag = kReserve0 + kNumJoints;
constexpr int kRefLength0 = kRefFlag + 1;
constexpr int kRefAngle0 = kRefLength0 + kNumMuscles;
constexpr int kCoact0 = kRefAngle0 + kNumJoints;
constexpr int kNumControls = kCoact0 + kNumTorqueActuators;

/// Sign of each convention coordinate relative to its mobilizer coordinate (abduction = -q1).
constexpr std::array<double, kNumJoints> kSign = {1, -1, 1, 1, 1};

SimTK::Body::Rigid makeBody(const SegmentParams& s) {
  const Vec3 com(s.com[0], s.com[1], s.com[2]);
  const SimTK::Inertia I_com(Vec3(s.inertia[0], s.inertia[1], s.inertia[2]));
  // MassProperties takes the inertia about the body origin.
  return SimTK::Body::Rigid(SimTK::MassProperties(s.mass, com, I_com.shiftFromMassCenter(com, s.mass)));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The force element: muscles, torque actuators, reserves, passive joints; owns the Z
// (activations) and the control discrete variable.
class HumanArmForceImpl : public SimTK::Force::Custom::Implementation {
 public:
  HumanArmForceImpl(const SimTK::GeneralForceSubsystem& forces, HumanHandles handles)
      : m_forces(forces), m_h(std::move(handles)) {}

  void setHandlesImpl(const HumanArmForceImpl* self) { m_h.m_impl = self; }

  void realizeTopology(State& s) const override {
    m_z0 = m_forces.allocateZ(s, SimTK::Vector(kNumZ, 0.0));
    m_dv = m_forces.allocateDiscreteVariable(
        s, SimTK::Stage::Dynamics, new SimTK::Value<SimTK::Vector>(SimTK::Vector(kNumControls, 0.0)));
  }

  const SimTK::Vector& controls(const State& s) const {
    return SimTK::Value<SimTK::Vector>::downcast(
        s.getDiscreteVariable(m_forces.getMySubsystemIndex(), m_dv));
  }
  SimTK::Vector& updControls(State& s) const {
    return SimTK::Value<SimTK::Vector>::updDowncast(
        s.updDiscreteVariable(m_forces.getMySubsystemIndex(), m_dv));
  }
  double z(const State& s, int i) const { return m_forces.getZ(s)[m_z0 + i]; }
  SimTK::Real& updZ(State& s, int i) const { return m_forces.updZ(s)[m_z0 + i]; }

  void calcForce(const State& s, SimTK::Vector_<SpatialVec>& bodyForces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobilityForces) const override {
    calcArmForces(m_h.model(), m_h.getArmKinematics(s), m_h.getActivations(s), m_h.getControls(s), m_path,
                  m_out);
    m_h.addToSystem(m_out.body, bodyForces);
    const auto u = m_h.jointUIndices(s);
    for (int k = 0; k < kNumJoints; ++k)
      mobilityForces[u[static_cast<std::size_t>(k)]] += kSign[static_cast<std::size_t>(k)] * m_out.joint[k];
  }

  SimTK::Real calcPotentialEnergy(const State&) const override { return 0; }

  void realizeDynamics(const State& s) const override {
    // Activation dynamics; excitations held constant over the control period.
    const ActivationVector da = calcActivationRates(m_h.params(), m_h.getControls(s), m_h.getActivations(s));
    SimTK::Vector& zdot = s.updZDot(m_forces.getMySubsystemIndex());
    for (int i = 0; i < kNumZ; ++i) zdot[m_z0 + i] = da[i];
  }

  HumanHandles& handles() { return m_h; }

 private:
  const SimTK::GeneralForceSubsystem& m_forces;
  HumanHandles m_h;
  mutable SimTK::ZIndex m_z0;
  mutable SimTK::DiscreteVariableIndex m_dv;
  mutable PathGeometry m_path;  ///< scratch of calcForce (one system, one thread at a time)
  mutable ArmForces m_out;
};

// ---------------------------------------------------------------------------------------------

HumanHandles addHumanToSystem(SimTK::SimbodyMatterSubsystem& matter,
                              SimTK::GeneralForceSubsystem& forces, const HumanParams& params) {
  validate(params);
  HumanHandles h;
  h.m_model = std::make_shared<const HumanArmModel>(params);
  h.m_matter = &matter;
  // Shoulder: Gimbal whose F frame has x_F = z_G, y_F = x_G, z_F = y_G; the same rotation for M
  // in the upper arm keeps the segment frame parallel to G at q = 0 (docs/conventions.md).
  const Rotation R_GF(SimTK::Mat33(0, 1, 0,  //
                                   0, 0, 1,  //
                                   1, 0, 0),
                      true);
  MobilizedBody::Gimbal upper(matter.Ground(), Transform(R_GF, Vec3(0)),
                              makeBody(params.upper_arm), Transform(R_GF, Vec3(0)));
  MobilizedBody::Pin fore(upper, Transform(Vec3(0, -params.upper_arm.length, 0)),
                          makeBody(params.forearm), Transform());
  // Pronation about the forearm's +y: a Pin turns about z of F/M, and Rx(-pi/2) maps z to y.
  const Rotation R_y(-SimTK::Pi / 2, SimTK::XAxis);
  MobilizedBody::Pin hand(fore, Transform(R_y, Vec3(0, -params.forearm.length, 0)),
                          makeBody(params.hand), Transform(R_y, Vec3(0)));
  h.upper_arm = upper.getMobilizedBodyIndex();
  h.forearm = fore.getMobilizedBodyIndex();
  h.hand = hand.getMobilizedBodyIndex();

  auto* impl = new HumanArmForceImpl(forces, h);
  impl->setHandlesImpl(impl);
  SimTK::Force::Custom f(forces, impl);
  h.force = f.getForceIndex();
  h.m_impl = impl;
  impl->handles().force = h.force;
  return h;
}

// ---------------------------------------------------------------------------------------------

std::array<int, kNumJoints> HumanHandles::jointQIndices(const State& s) const {
  const int sh = m_matter->getMobilizedBody(upper_arm).getFirstQIndex(s);
  return {sh, sh + 1, sh + 2, m_matter->getMobilizedBody(forearm).getFirstQIndex(s),
          m_matter->getMobilizedBody(hand).getFirstQIndex(s)};
}

std::array<int, kNumJoints> HumanHandles::jointUIndices(const State& s) const {
  const int sh = m_matter->getMobilizedBody(upper_arm).getFirstUIndex(s);
  return {sh, sh + 1, sh + 2, m_matter->getMobilizedBody(forearm).getFirstUIndex(s),
          m_matter->getMobilizedBody(hand).getFirstUIndex(s)};
}

// The joint coordinates read straight from the State's q and u (MobilizedBody::getOneQ builds
// a temporary Vector view, an allocation, on every call).
Vector5 HumanHandles::getJointAngles(const State& s) const {
  const auto i = jointQIndices(s);
  const SimTK::Vector& Q = s.getQ();
  Vector5 q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = kSign[static_cast<std::size_t>(k)] * Q[i[static_cast<std::size_t>(k)]];
  return q;
}

void HumanHandles::setJointAngles(State& s, const Vector5& q) const {
  const auto i = jointQIndices(s);
  SimTK::Vector& Q = s.updQ();  // invalidates Stage::Position, as setOneQ does
  for (int k = 0; k < kNumJoints; ++k) Q[i[static_cast<std::size_t>(k)]] = kSign[static_cast<std::size_t>(k)] * q[k];
}

Vector5 HumanHandles::getJointSpeeds(const State& s) const {
  const auto i = jointUIndices(s);
  const SimTK::Vector& U = s.getU();
  Vector5 u;
  for (int k = 0; k < kNumJoints; ++k) u[k] = kSign[static_cast<std::size_t>(k)] * U[i[static_cast<std::size_t>(k)]];
  return u;
}

void HumanHandles::setJointSpeeds(State& s, const Vector5& u) const {
  const auto i = jointUIndices(s);
  SimTK::Vector& U = s.updU();  // invalidates Stage::Velocity, as setOneU does
  for (int k = 0; k < kNumJoints; ++k) U[i[static_cast<std::size_t>(k)]] = kSign[static_cast<std::size_t>(k)] * u[k];
}

void HumanHandles::setControls(State& s, const HumanControls& c) const {
  SimTK::Vector& v = m_impl->updControls(s);
  for (int i = 0; i < kNumMuscles; ++i) v[i] = c.muscle_excitation[i];
  for (int k = 0; k < kNumTorqueActuators; ++k) v[kNumMuscles + k] = c.torque_excitation[k];
  for (int j = 0; j < kNumJoints; ++j) v[kReserve0 + j] = c.reserve[j];
  v[kRefFlag] = c.has_reference ? 1.0 : 0.0;
  for (int i = 0; i < kNumMuscles; ++i) v[kRefLength0 + i] = c.reference_length[i];
  for (int j = 0; j < kNumJoints; ++j) v[kRefAngle0 + j] = c.reference_angle[j];
  for (int k = 0; k < kNumTorqueActuators; ++k) v[kCoact0 + k] = c.torque_cocontraction[k];
}

HumanControls HumanHandles::getControls(const State& s) const {
  const SimTK::Vector& v = m_impl->controls(s);
  HumanControls c;
  for (int i = 0; i < kNumMuscles; ++i) c.muscle_excitation[i] = v[i];
  for (int k = 0; k < kNumTorqueActuators; ++k) c.torque_excitation[k] = v[kNumMuscles + k];
  for (int j = 0; j < kNumJoints; ++j) c.reserve[j] = v[kReserve0 + j];
  c.has_reference = v[kRefFlag] > 0.5;
  for (int i = 0; i < kNumMuscles; ++i) c.reference_length[i] = v[kRefLength0 + i];
  for (int j = 0; j < kNumJoints; ++j) c.reference_angle[j] = v[kRefAngle0 + j];
  for (int k = 0; k < kNumTorqueActuators; ++k) c.torque_cocontraction[k] = v[kCoact0 + k];
  return c;
}

MuscleVector HumanHandles::getMuscleActivations(const State& s) const {
  MuscleVector a;
  for (int i = 0; i < kNumMuscles; ++i) a[i] = m_impl->z(s, i);
  return a;
}
void HumanHandles::setMuscleActivations(State& s, const MuscleVector& a) const {
  for (int i = 0; i < kNumMuscles; ++i) m_impl->updZ(s, i) = a[i];
}
TorqueActuatorVector HumanHandles::getTorqueActivations(const State& s) const {
  TorqueActuatorVector a;
  for (int k = 0; k < kNumTorqueActuators; ++k) a[k] = m_impl->z(s, kNumMuscles + k);
  return a;
}
void HumanHandles::setTorqueActivations(State& s, const TorqueActuatorVector& a) const {
  for (int k = 0; k < kNumTorqueActuators; ++k) m_impl->updZ(s, kNumMuscles + k) = a[k];
}

BodyPoses HumanHandles::getBodyPoses(const State& s) const {
  BodyPoses X;
  X[kGround] = Transform();
  X[kUpperArm] = m_matter->getMobilizedBody(upper_arm).getBodyTransform(s);
  X[kForearm] = m_matter->getMobilizedBody(forearm).getBodyTransform(s);
  return X;
}

MuscleVector HumanHandles::calcMuscleLengths(const State& s) const {
  const BodyPoses X = getBodyPoses(s);
  MuscleVector L;
  for (int i = 0; i < kNumMuscles; ++i) L[i] = m_model->geometry.calcPath(i, X).length;
  return L;
}

std::array<SpatialVec, kNumPathBodies> HumanHandles::getBodyVelocities(const State& s) const {
  std::array<SpatialVec, kNumPathBodies> V;
  V[kGround] = SpatialVec(Vec3(0), Vec3(0));
  V[kUpperArm] = m_matter->getMobilizedBody(upper_arm).getBodyVelocity(s);
  V[kForearm] = m_matter->getMobilizedBody(forearm).getBodyVelocity(s);
  return V;
}

MuscleVector HumanHandles::calcMuscleLengtheningSpeeds(const State& s) const {
  const BodyPoses X = getBodyPoses(s);
  const auto V = getBodyVelocities(s);
  MuscleVector v;
  for (int i = 0; i < kNumMuscles; ++i)
    v[i] = calcPathLengtheningSpeed(m_model->geometry.calcPath(i, X), X, V);
  return v;
}

void HumanHandles::addToSystem(const std::array<SpatialVec, kNumPathBodies>& F,
                               SimTK::Vector_<SpatialVec>& bodyForces) const {
  bodyForces[upper_arm] += F[kUpperArm];
  bodyForces[forearm] += F[kForearm];
}

ArmKinematics HumanHandles::getArmKinematics(const State& s) const {
  ArmKinematics k;
  k.X = getBodyPoses(s);
  k.V = getBodyVelocities(s);
  k.q = getJointAngles(s);
  k.qd = getJointSpeeds(s);
  return k;
}

ActivationVector HumanHandles::getActivations(const State& s) const {
  ActivationVector a;
  for (int i = 0; i < kNumActivations; ++i) a[i] = m_impl->z(s, i);
  return a;
}

Vector5 HumanHandles::toJointForces(const State& s, const SimTK::Vector_<SpatialVec>& F) const {
  SimTK::Vector f;
  m_matter->multiplyBySystemJacobianTranspose(s, F, f);
  const SimTK::UIndex u0 = m_matter->getMobilizedBody(upper_arm).getFirstUIndex(s);
  const SimTK::UIndex ue = m_matter->getMobilizedBody(forearm).getFirstUIndex(s);
  const SimTK::UIndex up = m_matter->getMobilizedBody(hand).getFirstUIndex(s);
  Vector5 tau;
  for (int k = 0; k < 3; ++k) tau[k] = kSign[static_cast<std::size_t>(k)] * f[u0 + k];
  tau[3] = f[ue];
  tau[4] = f[up];
  return tau;
}

MomentArmMatrix HumanHandles::calcMomentArms(const State& s) const {
  const BodyPoses X = getBodyPoses(s);
  MomentArmMatrix r;
  for (int i = 0; i < kNumMuscles; ++i) {
    std::array<SpatialVec, kNumPathBodies> Fp;
    Fp.fill(SpatialVec(Vec3(0), Vec3(0)));
    addPathForces(X, m_model->geometry.calcPath(i, X), 1.0, Fp);
    SimTK::Vector_<SpatialVec> F(m_matter->getNumBodies(), SpatialVec(Vec3(0), Vec3(0)));
    addToSystem(Fp, F);
    r.row(i) = toJointForces(s, F).transpose();
  }
  return r;
}

std::array<MuscleKinematics, kNumMuscles> HumanHandles::calcMuscleKinematics(const State& s) const {
  const MuscleVector L = calcMuscleLengths(s);
  const MuscleVector v = calcMuscleLengtheningSpeeds(s);
  std::array<MuscleKinematics, kNumMuscles> k;
  for (int i = 0; i < kNumMuscles; ++i)
    k[static_cast<std::size_t>(i)] = human::calcMuscleKinematics(
        params().muscles[static_cast<std::size_t>(i)], params().curves, m_model->max_force[i], L[i],
        v[i]);
  return k;
}

void HumanHandles::calcMomentArmsAndKinematics(const State& s, MomentArmMatrix& r,
                                               std::array<MuscleKinematics, kNumMuscles>& k) const {
  const BodyPoses X = getBodyPoses(s);
  const auto V = getBodyVelocities(s);
  PathGeometry path;
  SimTK::Vector_<SpatialVec> F(m_matter->getNumBodies());
  for (int i = 0; i < kNumMuscles; ++i) {
    m_model->geometry.calcPath(i, X, path);
    std::array<SpatialVec, kNumPathBodies> Fp;
    Fp.fill(SpatialVec(Vec3(0), Vec3(0)));
    addPathForces(X, path, 1.0, Fp);
    F.setToZero();
    addToSystem(Fp, F);
    r.row(i) = toJointForces(s, F).transpose();
    k[static_cast<std::size_t>(i)] = human::calcMuscleKinematics(
        params().muscles[static_cast<std::size_t>(i)], params().curves, m_model->max_force[i],
        path.length, calcPathLengtheningSpeed(path, X, V));
  }
}

MuscleVector HumanHandles::calcMuscleForces(const State& s) const {
  const MuscleVector a = getMuscleActivations(s);
  std::array<MuscleKinematics, kNumMuscles> k = calcMuscleKinematics(s);
  if (params().tendon == TendonModel::kCompliant) {  // the fibre in equilibrium at each activation
    const MuscleVector L = calcMuscleLengths(s), v = calcMuscleLengtheningSpeeds(s);
    for (int i = 0; i < kNumMuscles; ++i)
      k[static_cast<std::size_t>(i)] = calcCompliantMuscleKinematics(
          params().muscles[static_cast<std::size_t>(i)], params().curves, m_model->max_force[i], L[i], v[i],
          std::clamp(a[i], 0.0, 1.0));
  }
  const HumanControls c = getControls(s);
  const ShortRangeStiffnessParams& srs = params().short_range_stiffness;
  const MuscleVector L = c.has_reference && srs.enabled ? calcMuscleLengths(s) : MuscleVector::Zero();
  MuscleVector F;
  for (int i = 0; i < kNumMuscles; ++i) {
    const MuscleKinematics& ki = k[static_cast<std::size_t>(i)];
    const double ai = std::clamp(a[i], 0.0, 1.0);
    F[i] = ai * ki.active_factor + ki.passive_force;
    const MuscleParams& mp = params().muscles[static_cast<std::size_t>(i)];
    if (c.has_reference && srs.enabled)
      F[i] += shortRangeForce(srs, ai * ki.isometric_factor, mp.optimal_fiber_length,
                              L[i] - c.reference_length[i],
                              tendonStiffness(mp, params().curves, m_model->max_force[i], F[i]));
    F[i] = std::max(F[i], 0.0);
  }
  return F;
}

Vector5 HumanHandles::calcPassiveJointTorques(const State& s) const {
  const Vector5 q = getJointAngles(s), qd = getJointSpeeds(s);
  Vector5 tau;
  for (int j = 0; j < kNumJoints; ++j)
    tau[j] = calcPassiveJointTorque(params().joints[static_cast<std::size_t>(j)], q[j], qd[j]);
  return tau;
}

Vector5 HumanHandles::calcInverseDynamics(const State& s, const Vector5& qdd, double g) const {
  SimTK::Vector_<SpatialVec> F(m_matter->getNumBodies(), SpatialVec(Vec3(0), Vec3(0)));
  for (auto idx : {upper_arm, forearm, hand}) {
    const MobilizedBody& b = m_matter->getMobilizedBody(idx);
    const double mass = b.getBodyMass(s);
    m_matter->addInStationForce(s, idx, b.getBodyMassCenterStation(s), Vec3(0, -mass * g, 0), F);
  }
  // udot: zero except the human's mobilities (other bodies of a shared system are ignored by
  // construction: their udot is zero and only the human's rows are read back).
  SimTK::Vector udot(m_matter->getNumMobilities(), 0.0);
  const SimTK::UIndex u0 = m_matter->getMobilizedBody(upper_arm).getFirstUIndex(s);
  for (int k = 0; k < 3; ++k) udot[u0 + k] = kSign[static_cast<std::size_t>(k)] * qdd[k];
  udot[m_matter->getMobilizedBody(forearm).getFirstUIndex(s)] = qdd[3];
  udot[m_matter->getMobilizedBody(hand).getFirstUIndex(s)] = qdd[4];
  SimTK::Vector residual;
  m_matter->calcResidualForceIgnoringConstraints(s, SimTK::Vector(m_matter->getNumMobilities(), 0.0),
                                                 F, udot, residual);
  Vector5 tau;
  for (int k = 0; k < 3; ++k) tau[k] = kSign[static_cast<std::size_t>(k)] * residual[u0 + k];
  tau[3] = residual[m_matter->getMobilizedBody(forearm).getFirstUIndex(s)];
  tau[4] = residual[m_matter->getMobilizedBody(hand).getFirstUIndex(s)];
  return tau;
}

// ---------------------------------------------------------------------------------------------

HumanOnlySystem::HumanOnlySystem(const HumanParams& params)
    : m_matter(m_system),
      m_forces(m_system),
      m_gravity(m_forces, m_matter, -SimTK::YAxis, 9.80665),
      m_handles(addHumanToSystem(m_matter, m_forces, params)) {
  m_system.setUpDirection(SimTK::YAxis);
  m_system.realizeTopology();
}

State HumanOnlySystem::makeState() const {
  State s = m_system.getDefaultState();
  m_system.realizeModel(s);
  return s;
}

}  // namespace exo::human
