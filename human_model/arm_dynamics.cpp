#include "human_model/arm_dynamics.h"

#include "human_model/human_chain.h"

namespace exo::human {

namespace {

SimTK::Transform toTransform(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return SimTK::Transform(SimTK::Rotation(m, true), SimTK::Vec3(p[0], p[1], p[2]));
}

SimTK::SpatialVec toSpatialVec(const Eigen::Matrix<double, 6, 1>& v) {
  return SimTK::SpatialVec(SimTK::Vec3(v[0], v[1], v[2]), SimTK::Vec3(v[3], v[4], v[5]));
}

/// A chain with the same joints and bodies under another gravity vector.
SerialChain<kNumJoints> withGravity(const SerialChain<kNumJoints>& c, const Vector3& g) {
  return SerialChain<kNumJoints>(c.joints(), g);
}

}  // namespace

ArmDynamics::ArmDynamics(const HumanParams& params, const Vector3& gravity_G)
    : m_model(params), m_chain(withGravity(makeHumanChain(params), gravity_G)) {
  m_k.X[kGround] = SimTK::Transform();
  m_k.V[kGround] = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
  setConfiguration(Vector5::Zero(), Vector5::Zero());
}

void ArmDynamics::setConfiguration(const Vector5& q, const Vector5& qd) {
  m_q = q;
  m_qd = qd;
  m_k.q = q;
  m_k.qd = qd;
  m_chain.calcBodyVelocities(q, qd, m_V);
  const auto& U = m_chain.calcBodyPose(q, kUpperArmBody);
  const auto& F = m_chain.calcBodyPose(q, kForearmBody);
  m_k.X[kUpperArm] = toTransform(U.R, U.p);
  m_k.X[kForearm] = toTransform(F.R, F.p);
  m_k.V[kUpperArm] = toSpatialVec(m_V[kUpperArmBody]);
  m_k.V[kForearm] = toSpatialVec(m_V[kForearmBody]);
}

MuscleVector ArmDynamics::calcMuscleLengths() const {
  MuscleVector L;
  for (int i = 0; i < kNumMuscles; ++i) {
    m_model.geometry.calcPath(i, m_k.X, m_path);
    L[i] = m_path.length;
  }
  return L;
}

MuscleVector ArmDynamics::calcMuscleLengtheningSpeeds() const {
  MuscleVector v;
  for (int i = 0; i < kNumMuscles; ++i) {
    m_model.geometry.calcPath(i, m_k.X, m_path);
    v[i] = calcPathLengtheningSpeed(m_path, m_k.X, m_k.V);
  }
  return v;
}

void ArmDynamics::addPathBodyForces(const std::array<SimTK::SpatialVec, kNumPathBodies>& path, Chain::BodyForces& F) {
  const SimTK::SpatialVec& u = path[kUpperArm];
  const SimTK::SpatialVec& f = path[kForearm];
  F[kUpperArmBody] += (Eigen::Matrix<double, 6, 1>() << u[0][0], u[0][1], u[0][2], u[1][0], u[1][1], u[1][2]).finished();
  F[kForearmBody] += (Eigen::Matrix<double, 6, 1>() << f[0][0], f[0][1], f[0][2], f[1][0], f[1][1], f[1][2]).finished();
}

void ArmDynamics::calcMomentArmsAndKinematics(MomentArmMatrix& r, std::array<MuscleKinematics, kNumMuscles>& k,
                                              MuscleVector* lengths, MuscleVector* speeds) const {
  std::array<SimTK::SpatialVec, kNumPathBodies> Fp;
  Chain::BodyForces F;
  for (int i = 0; i < kNumMuscles; ++i) {
    m_model.geometry.calcPath(i, m_k.X, m_path);
    Fp.fill(SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    addPathForces(m_k.X, m_path, 1.0, Fp);
    for (auto& f : F) f.setZero();
    addPathBodyForces(Fp, F);
    // The generalised force of a unit tension, J^T F: minus the static, weightless inverse dynamics.
    r.row(i) = -m_chain.calcInverseDynamics(m_q, Vector5::Zero(), Vector5::Zero(), &F, false).transpose();
    const double v = calcPathLengtheningSpeed(m_path, m_k.X, m_k.V);
    k[static_cast<std::size_t>(i)] = human::calcMuscleKinematics(
        params().muscles[static_cast<std::size_t>(i)], params().curves, m_model.max_force[i], m_path.length, v);
    if (lengths) (*lengths)[i] = m_path.length;
    if (speeds) (*speeds)[i] = v;
  }
}

Vector5 ArmDynamics::calcPassiveJointTorques() const {
  Vector5 tau;
  for (int j = 0; j < kNumJoints; ++j)
    tau[j] = calcPassiveJointTorque(params().joints[static_cast<std::size_t>(j)], m_q[j], m_qd[j]);
  return tau;
}

Vector5 ArmDynamics::calcInverseDynamics(const Vector5& qdd) const {
  return m_chain.calcInverseDynamics(m_q, m_qd, qdd);
}

}  // namespace exo::human
