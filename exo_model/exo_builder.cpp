#include "exo_model/exo_builder.h"

#include <Eigen/Cholesky>

#include "core/error.h"

namespace exo {

using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

SimTK::Inertia toInertia(const Matrix3& I) {
  return SimTK::Inertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
}

namespace {

Transform makeTransform(const Matrix3& R, const Vector3& p) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return Transform(Rotation(m, true), toVec3(p));
}

/// X_{k,k+1}(q = 0) of the seed-dh chain: eqs. 3-7 at zero joint angle, eq. 3 with the fix of
/// DESIGN.md item 1 (translation [r sin q0, -r cos q0, 0]). Each T(q) = Rz(q) T(0), so a Pin
/// about z of DH frame k with outboard frame M = T(0)^-1 in link k's body reproduces it.
Transform seedDhZeroTransform(const SeedDhLengths& d, int k) {
  Matrix3 R;
  Vector3 p;
  switch (k) {
    case 0: R << 1, 0, 0, 0, 0, -1, 0, 1, 0; p << 0, -d.r, 0; break;          // eq. 3 (fixed)
    case 1: R.setIdentity(); p << d.scap, 0, 0; break;                          // eq. 4
    case 2: R << 0, 0, 1, -1, 0, 0, 0, -1, 0; p << d.link, 0, 0; break;         // eq. 5
    case 3: R << 0, 0, -1, 0, 1, 0, 1, 0, 0; p << -d.unit, 0, 0; break;         // eq. 6
    default: R.setIdentity(); p << 0, 0, -d.fullarm; break;                     // eq. 7
  }
  return makeTransform(R, p);
}

/// Joint-axis frames of the anatomical chain (docs/conventions.md). A Pin turns about z of its
/// F and M frames; these rotations put that z on the anatomical axis, with F = M so every link
/// frame is parallel to ground at the zero posture.
Transform anatomicalJointFrame(const ExoParams& p, int k, bool inboard) {
  const Rotation zToMinusX(-SimTK::Pi / 2, SimTK::YAxis);  // z -> -x
  const Rotation zToPlusY(-SimTK::Pi / 2, SimTK::XAxis);   // z -> +y
  switch (k) {
    case 0: return Transform();                             // flexion about +z at the shoulder
    case 1: return Transform(zToMinusX);                    // abduction about -x
    case 2: return Transform(zToPlusY);                     // internal rotation about +y
    case 3: return inboard ? Transform(Vec3(0, -p.upperArmLength, 0)) : Transform();  // elbow +z
    default: return Transform(zToPlusY);                    // pronation about +y of the forearm
  }
}

/// Viscous + smoothed Coulomb friction on the five joints: f = -b qdot - Fc tanh(qdot / v0).
class JointFriction : public SimTK::Force::Custom::Implementation {
 public:
  JointFriction(const SimTK::SimbodyMatterSubsystem& matter,
                std::array<SimTK::MobilizedBodyIndex, kNumJoints> links,
                std::array<ActuatorParams, kNumJoints> act)
      : m_matter(matter), m_links(links), m_act(act) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<Vec3>&, SimTK::Vector& mobilityForces) const override {
    for (int i = 0; i < kNumJoints; ++i) {
      const auto& mb = m_matter.getMobilizedBody(m_links[static_cast<std::size_t>(i)]);
      const ActuatorParams& a = m_act[static_cast<std::size_t>(i)];
      const double u = mb.getOneU(s, SimTK::MobilizerUIndex(0));
      mb.applyOneMobilityForce(
          s, SimTK::MobilizerUIndex(0),
          -a.viscous * u - a.coulomb * std::tanh(u / a.coulombVelocity), mobilityForces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

 private:
  const SimTK::SimbodyMatterSubsystem& m_matter;
  std::array<SimTK::MobilizedBodyIndex, kNumJoints> m_links;
  std::array<ActuatorParams, kNumJoints> m_act;
};

/// Reflected rotor inertia D = diag(J_r N^2) added exactly to the exo's diagonal of M, with no
/// extra bodies or constraints. Created after every other force element of the system, so the
/// force arrays it receives already hold all other applied forces f. The exo's rows of the
/// dynamics are then M_e q'' = b with b = f_e - c_e (Simbody's residual at q'' = 0; M is block
/// diagonal between the exo and the human, who share no bodies). With the armature the true
/// accelerations solve (M_e + D) x = b, so this element applies -D x and Simbody's forward
/// dynamics returns exactly x.
class ArmatureForce : public SimTK::Force::Custom::Implementation {
 public:
  ArmatureForce(const SimTK::SimbodyMatterSubsystem& matter,
                std::array<SimTK::MobilizedBodyIndex, kNumJoints> links, Vector5 armature)
      : m_matter(matter), m_links(links), m_D(std::move(armature)) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<Vec3>&, SimTK::Vector& mobilityForces) const override {
    std::array<int, kNumJoints> idx{};
    for (int i = 0; i < kNumJoints; ++i)
      idx[static_cast<std::size_t>(i)] = m_matter.getMobilizedBody(m_links[static_cast<std::size_t>(i)]).getFirstUIndex(s);
    SimTK::Vector zero(m_matter.getNumMobilities(), 0.0), residual;
    m_matter.calcResidualForceIgnoringConstraints(s, mobilityForces, bodyForces, zero, residual);
    Vector5 b;
    Matrix5 Me;
    SimTK::Vector e(m_matter.getNumMobilities(), 0.0), Mcol;
    for (int c = 0; c < kNumJoints; ++c) {
      b[c] = -residual[idx[static_cast<std::size_t>(c)]];
      e[idx[static_cast<std::size_t>(c)]] = 1.0;
      m_matter.multiplyByM(s, e, Mcol);
      e[idx[static_cast<std::size_t>(c)]] = 0.0;
      for (int r = 0; r < kNumJoints; ++r) Me(r, c) = Mcol[idx[static_cast<std::size_t>(r)]];
    }
    Me.diagonal() += m_D;
    const Vector5 x = Me.ldlt().solve(b);
    for (int i = 0; i < kNumJoints; ++i) mobilityForces[idx[static_cast<std::size_t>(i)]] -= m_D[i] * x[i];
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

 private:
  const SimTK::SimbodyMatterSubsystem& m_matter;
  std::array<SimTK::MobilizedBodyIndex, kNumJoints> m_links;
  Vector5 m_D;
};

}  // namespace

ExoBuilder::ExoBuilder(SimTK::SimbodyMatterSubsystem& matter, SimTK::GeneralForceSubsystem& forces,
                       const ExoParams& params, const Transform& X_GB)
    : m_matter(matter), m_params(params), m_actuation(forces, matter) {
  validate(m_params);
  MobilizedBody parent = matter.Ground();
  for (int k = 0; k < kNumJoints; ++k) {
    const LinkInertia& L = m_params.links[static_cast<std::size_t>(k)];
    const SimTK::Inertia I_origin =
        toInertia(L.inertiaCom).shiftFromMassCenter(-toVec3(L.com), L.mass);
    SimTK::Body::Rigid body(SimTK::MassProperties(L.mass, toVec3(L.com), I_origin));
    Transform X_PF, X_BM;
    if (m_params.preset == KinematicPreset::kSeedDh) {
      X_PF = Transform();
      X_BM = ~seedDhZeroTransform(m_params.seedDh, k);
    } else {
      X_PF = anatomicalJointFrame(m_params, k, true);
      X_BM = anatomicalJointFrame(m_params, k, false);
    }
    if (k == 0) X_PF = X_GB * X_PF;
    MobilizedBody::Pin pin(parent, X_PF, body, X_BM);
    m_links[static_cast<std::size_t>(k)] = pin.getMobilizedBodyIndex();
    parent = pin;
  }

  for (int k = 0; k < kNumJoints; ++k) {
    const auto& link = matter.getMobilizedBody(m_links[static_cast<std::size_t>(k)]);
    if (m_params.jointStops) {
      const JointRange& r = m_params.limits[static_cast<std::size_t>(k)];
      SimTK::Force::MobilityLinearStop(forces, link, SimTK::MobilizerQIndex(0),
                                       m_params.stopStiffness, m_params.stopDissipation, r.lower,
                                       r.upper);
    }
  }
  if (m_params.friction) {
    SimTK::Force::Custom(forces, new JointFriction(matter, m_links, m_params.actuators));
  }
}

const MobilizedBody& ExoBuilder::link(int i) const {
  EXO_DEMAND(i >= 0 && i < kNumJoints, "link index {}", i);
  return m_matter.getMobilizedBody(m_links[static_cast<std::size_t>(i)]);
}

Vector5 ExoBuilder::getQ(const SimTK::State& s) const {
  Vector5 q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = link(i).getOneQ(s, SimTK::MobilizerQIndex(0));
  return q;
}

Vector5 ExoBuilder::getQDot(const SimTK::State& s) const {
  Vector5 u;
  for (int i = 0; i < kNumJoints; ++i) u[i] = link(i).getOneU(s, SimTK::MobilizerUIndex(0));
  return u;
}

Vector5 ExoBuilder::getQDotDot(const SimTK::State& s) const {
  Vector5 a;
  for (int i = 0; i < kNumJoints; ++i) a[i] = link(i).getOneUDot(s, SimTK::MobilizerUIndex(0));
  return a;
}

void ExoBuilder::setQ(SimTK::State& s, const Vector5& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    link(i).setOneQ(s, SimTK::MobilizerQIndex(0), q[i]);
  }
}

void ExoBuilder::setQDot(SimTK::State& s, const Vector5& qdot) const {
  for (int i = 0; i < kNumJoints; ++i) {
    link(i).setOneU(s, SimTK::MobilizerUIndex(0), qdot[i]);
  }
}

void ExoBuilder::addArmature(SimTK::GeneralForceSubsystem& forces) const {
  EXO_DEMAND(!m_armatureAdded, "addArmature called twice");
  m_armatureAdded = true;
  if (!m_params.reflectedInertia) return;
  Vector5 D;
  for (int i = 0; i < kNumJoints; ++i) D[i] = m_params.actuators[static_cast<std::size_t>(i)].reflectedInertia();
  if (D.maxCoeff() <= 0) return;
  SimTK::Force::Custom(forces, new ArmatureForce(m_matter, m_links, D));
}

double ExoBuilder::calcRotorKineticEnergy(const SimTK::State& s) const {
  if (!m_params.reflectedInertia) return 0.0;
  const Vector5 qd = getQDot(s);
  double e = 0;
  for (int i = 0; i < kNumJoints; ++i)
    e += 0.5 * m_params.actuators[static_cast<std::size_t>(i)].reflectedInertia() * qd[i] * qd[i];
  return e;
}

void ExoBuilder::setActuatorTorques(SimTK::State& s, const Vector5& u) const {
  for (int i = 0; i < kNumJoints; ++i)
    m_actuation.setOneMobilityForce(s, link(i), SimTK::MobilizerUIndex(0), u[i]);
}

Vector5 ExoBuilder::getActuatorTorques(const SimTK::State& s) const {
  Vector5 u;
  for (int i = 0; i < kNumJoints; ++i)
    u[i] = m_actuation.getOneMobilityForce(s, link(i), SimTK::MobilizerUIndex(0));
  return u;
}

Transform ExoBuilder::getLinkPose(const SimTK::State& s, int i) const {
  return link(i).getBodyTransform(s);
}

Vector3 ExoBuilder::findStationInGround(const SimTK::State& s, int l, const Vector3& p_L) const {
  return toVector3(link(l).findStationLocationInGround(s, toVec3(p_L)));
}

Vector3 ExoBuilder::findFrameOrigin(const SimTK::State& s, const std::string& frame) const {
  const int f = m_params.findFrame(frame);
  EXO_THROW_UNLESS(f >= 0, "exo has no frame '{}'", frame);
  const ExoFrameSpec& spec = m_params.frames[static_cast<std::size_t>(f)];
  return findStationInGround(s, spec.link, spec.p_L);
}

std::array<int, kNumJoints> ExoBuilder::uIndices(const SimTK::State& s) const {
  std::array<int, kNumJoints> idx{};
  for (int i = 0; i < kNumJoints; ++i) idx[static_cast<std::size_t>(i)] = link(i).getFirstUIndex(s);
  return idx;
}

Matrix35 ExoBuilder::calcStationJacobian(const SimTK::State& s, int l, const Vector3& p_L) const {
  SimTK::Matrix JS;
  m_matter.calcStationJacobian(s, link(l).getMobilizedBodyIndex(), toVec3(p_L), JS);
  const auto idx = uIndices(s);
  Matrix35 J;
  for (int c = 0; c < kNumJoints; ++c)
    for (int r = 0; r < 3; ++r) J(r, c) = JS(r, idx[static_cast<std::size_t>(c)]);
  return J;
}

Matrix65 ExoBuilder::calcFrameJacobian(const SimTK::State& s, int l, const Vector3& p_L) const {
  SimTK::Matrix JF;
  m_matter.calcFrameJacobian(s, link(l).getMobilizedBodyIndex(), toVec3(p_L), JF);
  const auto idx = uIndices(s);
  Matrix65 J;
  for (int c = 0; c < kNumJoints; ++c)
    for (int r = 0; r < 6; ++r) J(r, c) = JF(r, idx[static_cast<std::size_t>(c)]);
  return J;
}

ExoSystem::ExoSystem(const ExoParams& params) : m_matter(m_system), m_forces(m_system) {
  m_exo.emplace(m_matter, m_forces, params);
  const Vector3& g = params.gravity;
  SimTK::Force::Gravity(m_forces, m_matter, Vec3(g[0], g[1], g[2]));
  m_exo->addArmature(m_forces);  // last force element: it needs all the others
  m_system.realizeTopology();
  m_default = m_system.getDefaultState();
  m_system.realize(m_default, SimTK::Stage::Position);
}

}  // namespace exo
