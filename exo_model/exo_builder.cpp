#include "exo_model/exo_builder.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "core/error.h"

namespace exo {

using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

SimTK::Transform toTransform(const Matrix3& R, const Vector3& p) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return Transform(Rotation(m, true), toVec3(p));
}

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
/// docs/architecture.md correction 1 (translation [r sin q0, -r cos q0, 0]). Each T(q) = Rz(q) T(0), so a Pin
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

/// A rotation whose column `col` (0 = x, 2 = z) is the unit vector a: the frame a Slider (x) or a
/// Pin (z) needs to move along or about a. Exact (a signed permutation) when a is a signed
/// coordinate axis.
Matrix3 frameWithAxis(const Vector3& a, int col) {
  int k = 0;
  a.cwiseAbs().minCoeff(&k);  // the coordinate axis least aligned with a
  const Vector3 b = Vector3::Unit(k).cross(a).normalized();
  Matrix3 R;
  R.col(col) = a;
  R.col((col + 1) % 3) = b;
  R.col((col + 2) % 3) = a.cross(b);
  return R;
}

/// What the mass matrix and the Jacobians need of the chain: the link mobilized bodies, each
/// Pin's M frame in its link (the joint axis is z_M, through the M origin) and the link mass
/// properties (about the COM, link axes), all fixed at build time.
struct ExoChain {
  PerExoJoint<SimTK::MobilizedBodyIndex> links;
  PerExoJoint<Transform> X_BM;

  using Links = PerExoJoint<SimTK::MobilizedBodyIndex>;
  using Frames = PerExoJoint<Transform>;

  /// Joint axes a_i (unit) and points p_i on them, in ground: z of a Pin's M frame, x of a
  /// Slider's (`axisColumn`). Stage::Position.
  static void calcAxes(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, std::size_t n,
                       const Links& links, const Frames& X_BM, const PerExoJoint<int>& axisColumn,
                       PerExoJoint<Vec3>& a, PerExoJoint<Vec3>& p, Frames* X_GB = nullptr) {
    for (std::size_t i = 0; i < n; ++i) {
      const Transform& X = matter.getMobilizedBody(links[i]).getBodyTransform(s);
      const Transform X_GM = X * X_BM[i];
      a[i] = X_GM.R().col(axisColumn[i]).asVec3();
      p[i] = X_GM.p();
      if (X_GB) (*X_GB)[i] = X;
    }
  }

  /// Composite rigid-body algorithm about the ground origin (see calcLinkMassMatrix).
  static ExoMatrix calcMassMatrix(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s,
                                  const Links& links, const Frames& X_BM, const PerExoJoint<int>& axisColumn,
                                  const std::vector<LinkInertia>& inertia) {
    const std::size_t n = inertia.size();
    PerExoJoint<Vec3> a, p;
    Frames X;
    calcAxes(matter, s, n, links, X_BM, axisColumn, a, p, &X);
    // Composite spatial inertia of links k..4 about the ground origin, ground axes, kept as
    // (mass m, first moment h = m c, rotational inertia about the origin J): spatial momentum
    // [J w + h x v; m v - h x w] for the spatial velocity [w; v] of the point at the origin.
    double m = 0;
    Vector3 h = Vector3::Zero();
    Matrix3 J = Matrix3::Zero();
    ExoMatrix M(n, n);
    PerExoJoint<Vector3> ae, ve;
    for (std::size_t i = 0; i < n; ++i) {
      const bool prismatic = axisColumn[i] == 0;
      ae[i] = prismatic ? Vector3(Vector3::Zero()) : toVector3(a[i]);
      ve[i] = prismatic ? toVector3(a[i]) : toVector3(p[i]).cross(ae[i]);  // H_i = [a_i; p_i x a_i] | [0; a_i]
    }
    for (int k = static_cast<int>(n) - 1; k >= 0; --k) {
      const std::size_t uk = static_cast<std::size_t>(k);
      const LinkInertia& L = inertia[uk];
      Matrix3 R;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) R(r, q) = X[uk].R().asMat33()(r, q);
      const Vector3 c = toVector3(X[uk].p()) + R * L.com;
      J += R * L.inertiaCom * R.transpose() + L.mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
      h += L.mass * c;
      m += L.mass;
      // Column k against every inboard joint i <= k: M_ik = H_i^T K_k H_k.
      const Vector3 hw = J * ae[uk] + h.cross(ve[uk]);  // angular part of K_k H_k
      const Vector3 hv = m * ve[uk] - h.cross(ae[uk]);  // linear part
      for (int i = 0; i <= k; ++i) {
        const std::size_t ui = static_cast<std::size_t>(i);
        M(i, k) = M(k, i) = ae[ui].dot(hw) + ve[ui].dot(hv);
      }
    }
    return M;
  }
};

/// Everything that acts on the exo's joints in one force element, created after every other
/// force element of the system (so the force arrays it receives already hold all other applied
/// forces):
///  - viscous + smoothed Coulomb friction f = -b q' - Fc tanh(q' / v0);
///  - joint stops with Simbody's MobilityLinearStop law (Hunt-Crossley-like, never sticking):
///    f = min(0, -k x (1 + d q')) above the range (x = q - q_hi > 0), max(0, -k x (1 - d q'))
///    below it (x = q - q_lo < 0), potential 1/2 k x^2;
///  - the reflected rotor inertia D = diag(J_r N^2), added exactly to the exo's diagonal of M with
///    no extra bodies or constraints. The exo's rows of the dynamics are M_e q'' = b with
///    b = f_e - c_e (M is block diagonal between the exo and the human, who share no bodies); with
///    the armature the true accelerations solve (M_e + D) x = b, so this element applies -D x and
///    Simbody's forward dynamics returns exactly x. M_e (composite rigid body) and b (Newton-Euler
///    with the body forces the other elements applied, at q'' = 0) come from the exo's own
///    SerialChain in Eigen (the Pins' frames, the base pose included), not from Simbody's
///    system-wide residual.
/// One element instead of seven (five stops, friction, armature): the force subsystem's cost per
/// element and evaluation is paid once. No allocation per evaluation.
class ExoJointForces : public SimTK::Force::Custom::Implementation {
 public:
  ExoJointForces(const SimTK::SimbodyMatterSubsystem& matter, PerExoJoint<SimTK::MobilizedBodyIndex> links,
                 const ExoParams& p, ExoSerialChain chain, ExoVector armature)
      : m_matter(matter), m_links(links), m_p(p), m_n(static_cast<std::size_t>(p.numJoints())),
        m_chain(std::move(chain)), m_D(std::move(armature)), m_armature(m_D.maxCoeff() > 0) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<Vec3>&, SimTK::Vector& mobilityForces) const override {
    cacheIndices(s);
    const SimTK::Vector& Q = s.getQ();
    const SimTK::Vector& U = s.getU();
    ExoVector q(m_n), u(m_n);
    for (std::size_t i = 0; i < m_n; ++i) {
      q[static_cast<int>(i)] = Q[m_q[i]];
      u[static_cast<int>(i)] = U[m_u[i]];
    }
    const ExoVector f = calcExoJointForces(m_p, q, u);
    for (std::size_t i = 0; i < m_n; ++i) mobilityForces[m_u[i]] += f[static_cast<int>(i)];
    if (!m_armature) return;
    ExoSerialChain::BodyForces F;
    ExoVector tauMob(m_n);
    for (std::size_t i = 0; i < m_n; ++i) {
      const SimTK::SpatialVec& b = bodyForces[m_links[i]];
      F[i] << b[0][0], b[0][1], b[0][2], b[1][0], b[1][1], b[1][2];
      tauMob[static_cast<int>(i)] = mobilityForces[m_u[i]];
    }
    // b = f_e - c_e: the applied generalised forces minus the velocity terms (gravity is among
    // the body forces already).
    const ExoVector b = tauMob - m_chain.calcInverseDynamics(q, u, ExoVector::Zero(q.size()), &F, /*withGravity=*/false);
    ExoMatrix Me = m_chain.calcMassMatrix(q);
    Me.diagonal() += m_D;
    const ExoVector x = Me.ldlt().solve(b);
    for (std::size_t i = 0; i < m_n; ++i) mobilityForces[m_u[i]] -= m_D[static_cast<int>(i)] * x[static_cast<int>(i)];
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    if (!m_p.jointStops && m_p.passive.empty()) return 0;
    cacheIndices(s);
    ExoVector q(m_n);
    for (std::size_t i = 0; i < m_n; ++i) q[static_cast<int>(i)] = s.getQ()[m_q[i]];
    return calcExoStopPotential(m_p, q);
  }

 private:
  /// q and u indices of the Pins (fixed once the system's model is realised).
  void cacheIndices(const SimTK::State& s) const {
    if (m_indexed) return;
    for (std::size_t i = 0; i < m_n; ++i) {
      const auto& mb = m_matter.getMobilizedBody(m_links[i]);
      m_q[i] = mb.getFirstQIndex(s);
      m_u[i] = mb.getFirstUIndex(s);
    }
    m_indexed = true;
  }

  const SimTK::SimbodyMatterSubsystem& m_matter;
  PerExoJoint<SimTK::MobilizedBodyIndex> m_links;
  ExoParams m_p;
  std::size_t m_n;  // joints
  ExoSerialChain m_chain;  // the plant's links, no armature (D is added here)
  ExoVector m_D;
  bool m_armature;
  // Per-system scratch (one system is stepped by one thread at a time).
  mutable bool m_indexed{false};
  mutable PerExoJoint<int> m_q{}, m_u{};
};

}  // namespace

ExoVector calcExoJointForces(const ExoParams& p, const ExoVector& q, const ExoVector& u) {
  ExoVector f = ExoVector::Zero(p.numJoints());
  for (std::size_t i = 0; i < p.links.size(); ++i) {
    const int j = static_cast<int>(i);
    const ActuatorParams& a = p.actuators[i];
    if (p.isPassive(j)) {  // no drive: its own spring, damper and friction (always modelled)
      const PassiveJointParams& pj = p.passive[i];
      f[j] -= pj.stiffness * (q[j] - pj.rest) + pj.damping * u[j] + pj.friction * std::tanh(u[j] / a.coulombVelocity);
    } else if (p.friction) {
      f[j] -= a.viscous * u[j] + a.coulomb * std::tanh(u[j] / a.coulombVelocity);
    }
    if (p.jointStops) {  // Simbody's MobilityLinearStop law (never sticking)
      const JointRange& r = p.limits[i];
      const double k = p.stopStiffness, d = p.stopDissipation;
      if (q[j] > r.upper) f[j] += std::min(0.0, -k * (q[j] - r.upper) * (1 + d * u[j]));
      else if (q[j] < r.lower) f[j] += std::max(0.0, -k * (q[j] - r.lower) * (1 - d * u[j]));
    }
  }
  return f;
}

double calcExoStopPotential(const ExoParams& p, const ExoVector& q) {
  double V = 0;
  for (std::size_t i = 0; i < p.passive.size(); ++i)  // the passive joints' springs
    if (p.passive[i].passive) V += 0.5 * p.passive[i].stiffness * std::pow(q[static_cast<int>(i)] - p.passive[i].rest, 2);
  if (!p.jointStops) return V;
  for (std::size_t i = 0; i < p.links.size(); ++i) {
    const JointRange& r = p.limits[i];
    const double qi = q[static_cast<int>(i)];
    const double x = qi > r.upper ? qi - r.upper : qi < r.lower ? qi - r.lower : 0.0;
    V += 0.5 * p.stopStiffness * x * x;
  }
  return V;
}

ExoBuilder::ExoBuilder(SimTK::SimbodyMatterSubsystem& matter, SimTK::GeneralForceSubsystem& forces,
                       const ExoParams& params, const Transform& X_GB)
    : m_matter(matter), m_params(params), m_actuation(forces, matter) {
  validate(m_params);
  MobilizedBody parent = matter.Ground();
  for (int k = 0; k < numJoints(); ++k) {
    const LinkInertia& L = m_params.links[static_cast<std::size_t>(k)];
    const SimTK::Inertia I_origin =
        toInertia(L.inertiaCom).shiftFromMassCenter(-toVec3(L.com), L.mass);
    SimTK::Body::Rigid body(SimTK::MassProperties(L.mass, toVec3(L.com), I_origin));
    Transform X_PF, X_BM;
    const bool prismatic = m_params.isPrismatic(k);
    if (m_params.preset == KinematicPreset::kSeedDh) {
      X_PF = Transform();
      X_BM = ~seedDhZeroTransform(m_params.seedDh, k);
    } else if (m_params.preset == KinematicPreset::kUrdf) {
      // X_PC(q) = X_PJ M(q) with M about (along) the URDF axis a: a Pin turns about z of F and M,
      // a Slider moves along their x, so F = X_PJ R_a and M = R_a with R_a's z (x) column a.
      const ExoJointGeometry& g = m_params.geometry[static_cast<std::size_t>(k)];
      const Transform R_a = makeTransform(frameWithAxis(g.axis, prismatic ? 0 : 2), Vector3::Zero());
      X_PF = makeTransform(g.R_PJ, g.p_PJ) * R_a;
      X_BM = R_a;
    } else {
      X_PF = anatomicalJointFrame(m_params, k, true);
      X_BM = anatomicalJointFrame(m_params, k, false);
    }
    // A joint offset turns (moves) the inboard frame about (along) its own axis: pose(q) = exact
    // pose(q + offset).
    if (m_params.jointOffset[k] != 0.0)
      X_PF = X_PF * (prismatic ? Transform(Vec3(m_params.jointOffset[k], 0, 0))
                               : Transform(Rotation(m_params.jointOffset[k], SimTK::ZAxis)));
    if (k == 0) X_PF = X_GB * X_PF;
    const std::size_t uk = static_cast<std::size_t>(k);
    if (prismatic) {
      MobilizedBody::Slider slider(parent, X_PF, body, X_BM);
      m_links[uk] = slider.getMobilizedBodyIndex();
      parent = slider;
    } else {
      MobilizedBody::Pin pin(parent, X_PF, body, X_BM);
      m_links[uk] = pin.getMobilizedBodyIndex();
      parent = pin;
    }
    m_X_BM[uk] = X_BM;
    m_axisColumn[uk] = prismatic ? 0 : 2;
  }

  // Friction, joint stops and the reflected inertia are one element, added by addArmature().
}

const MobilizedBody& ExoBuilder::link(int i) const {
  EXO_DEMAND(i >= 0 && i < numJoints(), "link index {}", i);
  return m_matter.getMobilizedBody(m_links[static_cast<std::size_t>(i)]);
}

// Straight from the State's q and u (MobilizedBody::getOneQ/setOneQ build a temporary Vector
// view, an allocation, on every call).
ExoVector ExoBuilder::getQ(const SimTK::State& s) const {
  const SimTK::Vector& Q = s.getQ();
  ExoVector q(numJoints());
  for (int i = 0; i < numJoints(); ++i) q[i] = Q[link(i).getFirstQIndex(s)];
  return q;
}

ExoVector ExoBuilder::getQDot(const SimTK::State& s) const {
  const SimTK::Vector& U = s.getU();
  ExoVector u(numJoints());
  for (int i = 0; i < numJoints(); ++i) u[i] = U[link(i).getFirstUIndex(s)];
  return u;
}

ExoVector ExoBuilder::getQDotDot(const SimTK::State& s) const {
  ExoVector a(numJoints());
  for (int i = 0; i < numJoints(); ++i) a[i] = link(i).getOneUDot(s, SimTK::MobilizerUIndex(0));
  return a;
}

void ExoBuilder::setQ(SimTK::State& s, const ExoVector& q) const {
  PerExoJoint<int> idx{};
  for (int i = 0; i < numJoints(); ++i) idx[static_cast<std::size_t>(i)] = link(i).getFirstQIndex(s);
  SimTK::Vector& Q = s.updQ();  // invalidates Stage::Position, as setOneQ does
  for (int i = 0; i < numJoints(); ++i) Q[idx[static_cast<std::size_t>(i)]] = q[i];
}

void ExoBuilder::setQDot(SimTK::State& s, const ExoVector& qdot) const {
  PerExoJoint<int> idx{};
  for (int i = 0; i < numJoints(); ++i) idx[static_cast<std::size_t>(i)] = link(i).getFirstUIndex(s);
  SimTK::Vector& U = s.updU();  // invalidates Stage::Velocity, as setOneU does
  for (int i = 0; i < numJoints(); ++i) U[idx[static_cast<std::size_t>(i)]] = qdot[i];
}

void ExoBuilder::addArmature(SimTK::GeneralForceSubsystem& forces) const {
  EXO_DEMAND(!m_armatureAdded, "addArmature called twice");
  m_armatureAdded = true;
  ExoVector D(numJoints());
  for (int i = 0; i < numJoints(); ++i) D[i] = m_params.armature(i);
  if (D.maxCoeff() <= 0 && !m_params.friction && !m_params.jointStops && m_params.passive.empty()) return;
  SimTK::Force::Custom(forces, new ExoJointForces(m_matter, m_links, m_params, makeSerialChain(false), D));
}

double ExoBuilder::calcRotorKineticEnergy(const SimTK::State& s) const {
  if (!m_params.reflectedInertia) return 0.0;
  const ExoVector qd = getQDot(s);
  double e = 0;
  for (int i = 0; i < numJoints(); ++i) e += 0.5 * m_params.armature(i) * qd[i] * qd[i];
  return e;
}

void ExoBuilder::setActuatorTorques(SimTK::State& s, const ExoVector& u) const {
  for (int i = 0; i < numJoints(); ++i)
    m_actuation.setOneMobilityForce(s, link(i), SimTK::MobilizerUIndex(0), u[i]);
}

ExoVector ExoBuilder::getActuatorTorques(const SimTK::State& s) const {
  ExoVector u(numJoints());
  for (int i = 0; i < numJoints(); ++i)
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

PerExoJoint<int> ExoBuilder::uIndices(const SimTK::State& s) const {
  PerExoJoint<int> idx{};
  for (int i = 0; i < numJoints(); ++i) idx[static_cast<std::size_t>(i)] = link(i).getFirstUIndex(s);
  return idx;
}

ExoJacobian3 ExoBuilder::calcStationJacobian(const SimTK::State& s, int l, const Vector3& p_L) const {
  return calcFrameJacobian(s, l, p_L).bottomRows<3>();
}

ExoJacobian ExoBuilder::calcFrameJacobian(const SimTK::State& s, int l, const Vector3& p_L) const {
  EXO_DEMAND(l >= 0 && l < numJoints(), "link index {}", l);
  PerExoJoint<Vec3> a, p;
  ExoChain::calcAxes(m_matter, s, static_cast<std::size_t>(numJoints()), m_links, m_X_BM, m_axisColumn, a, p);
  const Vec3 pt = link(l).getBodyTransform(s) * toVec3(p_L);
  ExoJacobian J = ExoJacobian::Zero(6, numJoints());
  for (int c = 0; c <= l; ++c) {
    const std::size_t uc = static_cast<std::size_t>(c);
    if (m_axisColumn[uc] == 0) {  // a slider: [0; a]
      J.col(c) << 0, 0, 0, a[uc][0], a[uc][1], a[uc][2];
      continue;
    }
    const Vec3 v = a[uc] % (pt - p[uc]);
    J.col(c) << a[uc][0], a[uc][1], a[uc][2], v[0], v[1], v[2];
  }
  return J;
}

ExoSerialChain ExoBuilder::makeSerialChain(bool armature) const {
  auto toEigen = [](const SimTK::Rotation& R) {
    Matrix3 m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = R.asMat33()(r, c);
    return m;
  };
  std::vector<RevoluteJointSpec> joints(m_params.links.size());
  for (int k = 0; k < numJoints(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const MobilizedBody& mb = link(k);
    const Transform X_PF = mb.getDefaultInboardFrame();
    const Transform X_MB = ~mb.getDefaultOutboardFrame();
    RevoluteJointSpec& j = joints[uk];
    j.R_PJ = toEigen(X_PF.R());
    j.p_PJ = toVector3(X_PF.p());
    const bool prismatic = m_axisColumn[uk] == 0;  // a Slider moves along x of F and M, a Pin turns about z
    j.kind = prismatic ? ChainJointKind::kPrismatic : ChainJointKind::kRevolute;
    j.axis = prismatic ? Vector3::UnitX() : Vector3::UnitZ();
    j.R_JB = toEigen(X_MB.R());
    j.p_JB = toVector3(X_MB.p());
    j.mass = m_params.links[uk].mass;
    j.com = m_params.links[uk].com;
    j.inertiaCom = m_params.links[uk].inertiaCom;
    j.armature = armature ? m_params.armature(k) : 0.0;
  }
  return ExoSerialChain(joints, m_params.gravity);
}

ExoMatrix ExoBuilder::calcLinkMassMatrix(const SimTK::State& s) const {
  return ExoChain::calcMassMatrix(m_matter, s, m_links, m_X_BM, m_axisColumn, m_params.links);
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
