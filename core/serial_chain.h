#pragma once
/// Recursive dynamics of a serial chain of n revolute or prismatic joints, in Eigen only (no
/// Simbody): body poses, inverse dynamics (recursive Newton-Euler), the joint-space mass matrix
/// (composite rigid body), gravity and Coriolis terms, frame Jacobians, body velocities, energies.
/// What an embedded controller runs for its own model (docs/architecture.md "Design decisions"), and what the world's
/// recursive engine steps (coupling/plant.h); Simbody stays the reference (tests compare every
/// quantity with Simbody's to 1e-12).
///
/// Body i hangs from body i-1 (from the base frame for i = 0) by joint i:
///   X_{P B_i}(q_i) = X_{P J_i} M_i(q_i) X_{J_i B_i},
/// M_i(q) = Rot(a_i, q) for a revolute joint (q in rad, its generalised force a torque in N·m)
/// and the translation q a_i for a prismatic one (q in m, its generalised force a force in N
/// along a_i), with J_i the joint frame fixed on the parent P, a_i the unit joint axis in J_i
/// (through the J_i origin) and X_{J_i B_i} the body frame's fixed offset from the moved joint
/// frame (the inverse of a Simbody Pin's outboard frame X_BM with a_i = z, or of a Slider's with
/// a_i = x; identity for the massless intermediate bodies of a gimbal). Base pose X_{G B_-1} and
/// gravity g are in the inertial frame G. Convention of docs/architecture.md correction 4:
/// tau = M(q) q'' + C(q, q') q' + G(q).
///
/// The joint point o_i (every "o_i" below) is the origin of the moved joint frame J_i M_i(q_i):
/// for a revolute joint a point of its axis, fixed on both P and B_i; for a prismatic joint the
/// point of B_i that slides along the axis, q_i a_i from the J_i origin. Where a comment below gives
/// one unit it is the revolute one; a prismatic joint's entries are in m, m/s, m/s^2, N and kg.
///
/// A chain with no prismatic joint runs the revolute-only code of before (the chain picks it at
/// construction: one test per call), so a revolute chain does no extra work for the prismatic
/// case; a chain with a prismatic joint runs a second copy of each recursion in which every
/// joint branches on its kind, cached in JointShape.
///
/// Data, not code (docs/architecture.md "Conventions" "Model vs data"): the specs are fixed at construction; the poses of
/// the last q are cached in mutable scratch of fixed size (no allocation after construction; one
/// object is used by one thread at a time).
///
/// SerialChain<N> has N joints fixed at compile time (the human arm: 5); SerialChain<Eigen::Dynamic,
/// MaxN> takes its joint count n <= MaxN from the specs it is built from (the exo), with vectors of
/// that run-time size and a compile-time maximum (no heap).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <span>

#include "core/error.h"
#include "core/types.h"

namespace exo {

/// How joint i moves body i: a rotation by q_i about the axis (revolute) or a translation by q_i
/// along it (prismatic; q in metres, the joint's generalised force in newtons).
enum class ChainJointKind { kRevolute, kPrismatic };

/// One joint and the rigid body it carries (frames and units above). The name is historical: a
/// spec may be prismatic (`kind`).
struct RevoluteJointSpec {
  ChainJointKind kind{ChainJointKind::kRevolute};
  Eigen::Matrix3d R_PJ{Eigen::Matrix3d::Identity()};  ///< joint frame in the parent body frame
  Eigen::Vector3d p_PJ{Eigen::Vector3d::Zero()};      ///< [m]
  Eigen::Vector3d axis{Eigen::Vector3d::UnitZ()};     ///< unit joint axis in J
  Eigen::Matrix3d R_JB{Eigen::Matrix3d::Identity()};  ///< body frame in the turned joint frame
  Eigen::Vector3d p_JB{Eigen::Vector3d::Zero()};      ///< [m]
  double mass{0};                                     ///< [kg] (0: a massless gimbal link)
  Eigen::Vector3d com{Eigen::Vector3d::Zero()};       ///< centre of mass in B [m]
  Eigen::Matrix3d inertiaCom{Eigen::Matrix3d::Zero()};  ///< about the COM, B axes [kg m^2]
  double armature{0};  ///< reflected rotor inertia added to M_ii and to tau_i (armature q''_i) [kg m^2; kg if prismatic]
};

/// Pose of a chain body B in G.
struct ChainPose {
  Eigen::Matrix3d R{Eigen::Matrix3d::Identity()};  ///< R_GB
  Eigen::Vector3d p{Eigen::Vector3d::Zero()};      ///< origin of B in G [m]
};

template <int N, int MaxN = N>
class SerialChain {
  static_assert(N == Eigen::Dynamic ? MaxN > 0 : N == MaxN, "SerialChain<N> or SerialChain<Dynamic, MaxN>");

 public:
  using VectorN = Eigen::Matrix<double, N, 1, 0, MaxN, 1>;
  using MatrixN = Eigen::Matrix<double, N, N, 0, MaxN, MaxN>;
  using Matrix6N = Eigen::Matrix<double, 6, N, 0, 6, MaxN>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  /// A spatial force on a body: [torque about the body origin; force], both in G [N·m, N]; the
  /// first size() entries are used.
  using BodyForces = std::array<Vector6d, MaxN>;

  using Pose = ChainPose;

  SerialChain() { clearScratch(); }
  /// `joints`: the chain's joints, base to tip (N of them, or 1..MaxN for a run-time size).
  SerialChain(std::span<const RevoluteJointSpec> joints, const Eigen::Vector3d& gravity_G,
              const Eigen::Matrix3d& R_Gbase = Eigen::Matrix3d::Identity(),
              const Eigen::Vector3d& p_Gbase = Eigen::Vector3d::Zero())
      : m_g(gravity_G), m_Rbase(R_Gbase), m_pbase(p_Gbase) {
    if constexpr (N == Eigen::Dynamic) m_n = static_cast<int>(joints.size());
    EXO_DEMAND(static_cast<int>(joints.size()) == size() && size() >= 1 && size() <= MaxN,
               "a serial chain of {} joints (1..{})", joints.size(), MaxN);
    for (std::size_t i = 0; i < joints.size(); ++i) {
      m_j[i] = joints[i], m_shape[i] = shapeOf(m_j[i]);
      m_anyPrismatic = m_anyPrismatic || m_shape[i].prismatic;
    }
    clearScratch();
  }

  /// Number of joints (and bodies).
  int size() const {
    if constexpr (N == Eigen::Dynamic) return m_n;
    else return N;
  }
  std::span<const RevoluteJointSpec> joints() const { return {m_j.data(), static_cast<std::size_t>(size())}; }
  const Eigen::Vector3d& gravity() const { return m_g; }

  /// Pose of body i in G at q.
  const Pose& calcBodyPose(const VectorN& q, int i) const {
    update(q);
    return m_pose[static_cast<std::size_t>(i)];
  }
  /// Position in G of a point fixed on body i, given in B_i [m].
  Eigen::Vector3d calcStation(const VectorN& q, int i, const Eigen::Vector3d& p_B) const {
    const Pose& X = calcBodyPose(q, i);
    return X.p + X.R * p_B;
  }

  /// Spatial Jacobian [omega; v] (6 x N) of the frame at point p_B fixed on body i, about that
  /// point, in G: columns c <= i are [z_c; z_c x (p - o_c)] for a revolute joint c (o_c a point
  /// of its axis) and [0; z_c] for a prismatic one.
  Matrix6N calcFrameJacobian(const VectorN& q, int i, const Eigen::Vector3d& p_B) const {
    return m_anyPrismatic ? mixedFrameJacobian(q, i, p_B) : revoluteFrameJacobian(q, i, p_B);
  }

  /// Spatial velocity [omega; v] of every body in G, v that of the body origin (Simbody's
  /// MobilizedBody::getBodyVelocity): the origin moves with the parent's point at o_i, plus
  /// z_i q'_i for a prismatic joint i, plus omega_i x (p_i - o_i), where omega_i = omega_{i-1} +
  /// z_i q'_i for a revolute joint and omega_{i-1} for a prismatic one.
  void calcBodyVelocities(const VectorN& q, const VectorN& qd, std::array<Vector6d, MaxN>& V) const {
    if (m_anyPrismatic) mixedBodyVelocities(q, qd, V);
    else revoluteBodyVelocities(q, qd, V);
  }

  /// Kinetic energy 1/2 q'^T M q' with the armature [J].
  double calcKineticEnergy(const VectorN& q, const VectorN& qd) const {
    return 0.5 * qd.dot(calcMassMatrix(q) * qd);
  }

  /// Gravitational potential energy -sum_i m_i g . c_i [J] (zero at the G origin).
  double calcGravityPotential(const VectorN& q) const {
    update(q);
    double V = 0;
    for (int i = 0; i < size(); ++i) V -= m_j[static_cast<std::size_t>(i)].mass * m_g.dot(m_c[static_cast<std::size_t>(i)]);
    return V;
  }

  /// Recursive Newton-Euler: M q'' + C q' + G + armature q'' - sum_i J_i^T F_i [N·m; N for a
  /// prismatic joint], with the external spatial forces F_i acting on body i (may be null: none).
  VectorN calcInverseDynamics(const VectorN& q, const VectorN& qd, const VectorN& qdd,
                              const BodyForces* external = nullptr, bool withGravity = true) const {
    return m_anyPrismatic ? mixedInverseDynamics(q, qd, qdd, external, withGravity)
                          : revoluteInverseDynamics(q, qd, qdd, external, withGravity);
  }

  /// G(q): the generalised force that holds the chain still against gravity [N·m; N].
  VectorN calcGravity(const VectorN& q) const {
    return calcInverseDynamics(q, VectorN::Zero(size()), VectorN::Zero(size()));
  }
  /// C(q, q') q' [N·m; N] (no gravity).
  VectorN calcCoriolis(const VectorN& q, const VectorN& qd) const {
    return calcInverseDynamics(q, qd, VectorN::Zero(size()), nullptr, false);
  }

  /// Joint-space mass matrix with the armature on the diagonal [kg m^2, kg m, kg]: composite
  /// rigid-body algorithm about the origin of G, M_ik = H_i^T K_k H_k for i <= k, with the
  /// spatial axis H_i = [z_i; o_i x z_i] of a revolute joint, [0; z_i] of a prismatic one, and
  /// K_k the spatial inertia of bodies k..n-1.
  MatrixN calcMassMatrix(const VectorN& q) const {
    return m_anyPrismatic ? mixedMassMatrix(q) : revoluteMassMatrix(q);
  }

  /// Forward dynamics q'' = M^-1 (tau - C q' - G) [rad/s^2; m/s^2] (tests and simple plants).
  VectorN calcForwardDynamics(const VectorN& q, const VectorN& qd, const VectorN& tau) const {
    return calcMassMatrix(q).ldlt().solve(tau - calcInverseDynamics(q, qd, VectorN::Zero(size())));
  }

 private:
  using V3 = Eigen::Vector3d;

  // A revolute-only chain: the code of before prismatic joints, unchanged.
  Matrix6N revoluteFrameJacobian(const VectorN& q, int i, const Eigen::Vector3d& p_B) const {
    update(q);
    const Eigen::Vector3d p = m_pose[static_cast<std::size_t>(i)].p + m_pose[static_cast<std::size_t>(i)].R * p_B;
    Matrix6N J = Matrix6N::Zero(6, size());
    for (int c = 0; c <= i; ++c) {
      const auto uc = static_cast<std::size_t>(c);
      J.col(c).template head<3>() = m_z[uc];
      J.col(c).template tail<3>() = m_z[uc].cross(p - m_o[uc]);
    }
    return J;
  }

  void revoluteBodyVelocities(const VectorN& q, const VectorN& qd, std::array<Vector6d, MaxN>& V) const {
    update(q);
    V3 w = V3::Zero(), v = V3::Zero(), pPrev = m_pbase;  // the base is fixed
    for (int i = 0; i < size(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const V3 vO = v + w.cross(m_o[ui] - pPrev);
      w += m_z[ui] * qd[i];
      pPrev = m_pose[ui].p;
      v = vO + w.cross(pPrev - m_o[ui]);
      V[ui] << w, v;
    }
  }

  VectorN revoluteInverseDynamics(const VectorN& q, const VectorN& qd, const VectorN& qdd,
                                  const BodyForces* external, bool withGravity) const {
    update(q);
    std::array<V3, MaxN> F, Nc;  // force on each body, torque about its COM
    V3 w = V3::Zero(), dw = V3::Zero();
    V3 aPrev = withGravity ? V3(-m_g) : V3(V3::Zero());  // acceleration of the parent's joint point
    V3 oPrev = m_pbase;
    const int n = size();
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RevoluteJointSpec& s = m_j[ui];
      const V3& z = m_z[ui];
      const V3 d = m_o[ui] - oPrev;
      const V3 aO = aPrev + dw.cross(d) + w.cross(w.cross(d));  // joint point, fixed on the parent
      const V3 wz = z * qd[i];
      dw += z * qdd[i] + w.cross(wz);
      w += wz;
      const V3 r = m_c[ui] - m_o[ui];
      const V3 ac = aO + dw.cross(r) + w.cross(w.cross(r));
      F[ui] = s.mass * ac;
      const Eigen::Matrix3d& I = m_I[ui];
      Nc[ui] = I * dw + w.cross(I * w);
      aPrev = aO;
      oPrev = m_o[ui];
    }
    VectorN tau(n);
    V3 f = V3::Zero(), nt = V3::Zero();  // force and torque about o_{i+1} carried from outboard
    V3 oNext = V3::Zero();
    for (int i = n - 1; i >= 0; --i) {
      const auto ui = static_cast<std::size_t>(i);
      const V3& o = m_o[ui];
      if (i < n - 1) nt += (oNext - o).cross(f);  // shift the outboard load to o_i
      V3 fi = F[ui], ni = Nc[ui] + (m_c[ui] - o).cross(F[ui]);
      if (external) {
        const Vector6d& e = (*external)[ui];
        fi -= e.template tail<3>();
        ni -= e.template head<3>() + (m_pose[ui].p - o).cross(e.template tail<3>());
      }
      f += fi;
      nt += ni;
      tau[i] = m_z[ui].dot(nt) + m_j[ui].armature * qdd[i];
      oNext = o;
    }
    return tau;
  }

  MatrixN revoluteMassMatrix(const VectorN& q) const {
    update(q);
    double m = 0;
    V3 h = V3::Zero();
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    const int n = size();
    std::array<V3, MaxN> v;
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = m_o[static_cast<std::size_t>(i)].cross(m_z[static_cast<std::size_t>(i)]);
    MatrixN M(n, n);
    for (int k = n - 1; k >= 0; --k) {
      const auto uk = static_cast<std::size_t>(k);
      const V3& c = m_c[uk];
      const double mk = m_j[uk].mass;
      J += m_I[uk] + mk * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
      h += mk * c;
      m += mk;
      const V3 hw = J * m_z[uk] + h.cross(v[uk]);  // angular part of K_k H_k
      const V3 hv = m * v[uk] - h.cross(m_z[uk]);  // linear part
      for (int i = 0; i <= k; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        M(i, k) = M(k, i) = m_z[ui].dot(hw) + v[ui].dot(hv);
      }
      M(k, k) += m_j[uk].armature;
    }
    return M;
  }

  void revoluteUpdateKinematics(const VectorN& q) const {
    Eigen::Matrix3d R = m_Rbase;
    Eigen::Vector3d p = m_pbase;
    for (int i = 0; i < size(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RevoluteJointSpec& s = m_j[ui];
      const JointShape& shape = m_shape[ui];
      const Eigen::Matrix3d R_GJ0 = shape.identityPJ ? R : mul(R, s.R_PJ);  // joint frame before turning
      m_o[ui] = p + R * s.p_PJ;
      Eigen::Matrix3d R_GJ;
      if (shape.axis >= 0) {
        // Rot(sign e_k, q): e_a -> c e_a + s e_b and e_b -> -s e_a + c e_b, (k, a, b) cyclic.
        const int k = shape.axis, a = (k + 1) % 3, b = (k + 2) % 3;
        const double c = std::cos(q[i]), sn = shape.sign * std::sin(q[i]);
        m_z[ui] = shape.sign * R_GJ0.col(k);
        R_GJ.col(k) = R_GJ0.col(k);
        R_GJ.col(a) = c * R_GJ0.col(a) + sn * R_GJ0.col(b);
        R_GJ.col(b) = c * R_GJ0.col(b) - sn * R_GJ0.col(a);
      } else {
        m_z[ui] = R_GJ0 * s.axis;
        R_GJ = mul(R_GJ0, rotation(s.axis, q[i]));
      }
      R = shape.identityJB ? R_GJ : mul(R_GJ, s.R_JB);
      p = m_o[ui] + R_GJ * s.p_JB;
      m_pose[ui] = {R, p};
      m_c[ui] = p + R * s.com;
      if (shape.diagonalInertia) {
        if (!shape.zeroInertia) m_I[ui] = mul(R * s.inertiaCom.diagonal().asDiagonal(), R.transpose());
      } else {
        m_I[ui] = mul(mul(R, s.inertiaCom), R.transpose());
      }
    }
  }

  // A chain with a prismatic joint: the same recursions, each joint branching on its kind. Cold
  // and out of line, so that they take nothing from the inlining budget of the revolute code
  // the world steps (docs/performance.md): without this, the revolute functions of a small
  // translation unit ran 8 % more instructions (their 3 x 3 products were no longer inlined).
  // The price: a mixed chain runs about 1.8x the instructions of a revolute chain of its size.
  [[gnu::cold, gnu::noinline]] Matrix6N mixedFrameJacobian(const VectorN& q, int i, const Eigen::Vector3d& p_B) const {
    update(q);
    const Eigen::Vector3d p = m_pose[static_cast<std::size_t>(i)].p + m_pose[static_cast<std::size_t>(i)].R * p_B;
    Matrix6N J = Matrix6N::Zero(6, size());
    for (int c = 0; c <= i; ++c) {
      const auto uc = static_cast<std::size_t>(c);
      if (m_shape[uc].prismatic) {
        J.col(c).template tail<3>() = m_z[uc];
        continue;
      }
      J.col(c).template head<3>() = m_z[uc];
      J.col(c).template tail<3>() = m_z[uc].cross(p - m_o[uc]);
    }
    return J;
  }

  [[gnu::cold, gnu::noinline]] void mixedBodyVelocities(const VectorN& q, const VectorN& qd,
                                                        std::array<Vector6d, MaxN>& V) const {
    update(q);
    V3 w = V3::Zero(), v = V3::Zero(), pPrev = m_pbase;  // the base is fixed
    for (int i = 0; i < size(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      V3 vO = v + w.cross(m_o[ui] - pPrev);  // the parent's point at o_i
      if (m_shape[ui].prismatic) vO += m_z[ui] * qd[i];
      else w += m_z[ui] * qd[i];
      pPrev = m_pose[ui].p;
      v = vO + w.cross(pPrev - m_o[ui]);
      V[ui] << w, v;
    }
  }

  [[gnu::cold, gnu::noinline]] VectorN mixedInverseDynamics(const VectorN& q, const VectorN& qd, const VectorN& qdd,
                                                            const BodyForces* external, bool withGravity) const {
    update(q);
    std::array<V3, MaxN> F, Nc;  // force on each body, torque about its COM
    V3 w = V3::Zero(), dw = V3::Zero();
    V3 aPrev = withGravity ? V3(-m_g) : V3(V3::Zero());  // acceleration of o_{i-1} as a point of body i-1
    V3 oPrev = m_pbase;
    const int n = size();
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RevoluteJointSpec& s = m_j[ui];
      const V3& z = m_z[ui];
      const V3 d = m_o[ui] - oPrev;
      V3 aO = aPrev + dw.cross(d) + w.cross(w.cross(d));  // the parent's point at o_i
      if (m_shape[ui].prismatic) {
        // o_i slides along z on the parent: its relative and Coriolis accelerations; omega and
        // its derivative are the parent's.
        const V3 vz = z * qd[i];
        aO += z * qdd[i] + 2.0 * w.cross(vz);
      } else {
        const V3 wz = z * qd[i];
        dw += z * qdd[i] + w.cross(wz);
        w += wz;
      }
      const V3 r = m_c[ui] - m_o[ui];
      const V3 ac = aO + dw.cross(r) + w.cross(w.cross(r));
      F[ui] = s.mass * ac;
      const Eigen::Matrix3d& I = m_I[ui];
      Nc[ui] = I * dw + w.cross(I * w);
      aPrev = aO;
      oPrev = m_o[ui];
    }
    VectorN tau(n);
    V3 f = V3::Zero(), nt = V3::Zero();  // force and torque about o_{i+1} carried from outboard
    V3 oNext = V3::Zero();
    for (int i = n - 1; i >= 0; --i) {
      const auto ui = static_cast<std::size_t>(i);
      const V3& o = m_o[ui];
      if (i < n - 1) nt += (oNext - o).cross(f);  // shift the outboard load to o_i
      V3 fi = F[ui], ni = Nc[ui] + (m_c[ui] - o).cross(F[ui]);
      if (external) {
        const Vector6d& e = (*external)[ui];
        fi -= e.template tail<3>();
        ni -= e.template head<3>() + (m_pose[ui].p - o).cross(e.template tail<3>());
      }
      f += fi;
      nt += ni;
      // A prismatic joint carries the force along its axis, a revolute one the torque about it.
      tau[i] = (m_shape[ui].prismatic ? m_z[ui].dot(f) : m_z[ui].dot(nt)) + m_j[ui].armature * qdd[i];
      oNext = o;
    }
    return tau;
  }

  [[gnu::cold, gnu::noinline]] MatrixN mixedMassMatrix(const VectorN& q) const {
    update(q);
    double m = 0;
    V3 h = V3::Zero();
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    const int n = size();
    std::array<V3, MaxN> v;  // the linear part of H_i
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (m_shape[ui].prismatic) v[ui] = m_z[ui];
      else v[ui] = m_o[ui].cross(m_z[ui]);
    }
    MatrixN M(n, n);
    for (int k = n - 1; k >= 0; --k) {
      const auto uk = static_cast<std::size_t>(k);
      const V3& c = m_c[uk];
      const double mk = m_j[uk].mass;
      J += m_I[uk] + mk * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
      h += mk * c;
      m += mk;
      // K_k H_k, angular and linear parts; H_k = [0; z_k] for a prismatic joint.
      const bool pk = m_shape[uk].prismatic;
      const V3 hw = pk ? V3(h.cross(m_z[uk])) : V3(J * m_z[uk] + h.cross(v[uk]));
      const V3 hv = pk ? V3(m * m_z[uk]) : V3(m * v[uk] - h.cross(m_z[uk]));
      for (int i = 0; i <= k; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        M(i, k) = M(k, i) = m_shape[ui].prismatic ? v[ui].dot(hv) : m_z[ui].dot(hw) + v[ui].dot(hv);
      }
      M(k, k) += m_j[uk].armature;
    }
    return M;
  }

  static Eigen::Matrix3d rotation(const Eigen::Vector3d& a, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    Eigen::Matrix3d K;
    K << 0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0;
    return c * Eigen::Matrix3d::Identity() + s * K + (1 - c) * a * a.transpose();
  }

  /// A B for 3 x 3 matrices as three column combinations, which the compiler unrolls (Eigen's
  /// lazy 3 x 3 product runs as a loop: a third of update()'s instructions went there).
  static Eigen::Matrix3d mul(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
    Eigen::Matrix3d C;
    for (int j = 0; j < 3; ++j) C.col(j) = A.col(0) * B(0, j) + A.col(1) * B(1, j) + A.col(2) * B(2, j);
    return C;
  }

  void clearScratch() {
    m_lastQ.setConstant(size(), std::nan(""));
    m_o.fill(Eigen::Vector3d::Zero());
    m_z.fill(Eigen::Vector3d::Zero());
    m_c.fill(Eigen::Vector3d::Zero());
    m_I.fill(Eigen::Matrix3d::Zero());
  }

  /// What update() may skip for one joint (found once, at construction): a joint axis that is a
  /// signed coordinate axis of J (every Simbody Pin: z; the shoulder gimbal: x, -y, z) turns two
  /// columns of the joint frame instead of multiplying by a general rotation, and identity joint
  /// or body frames (the gimbal's intermediate links) are not multiplied at all; nor is a
  /// diagonal inertia as a full matrix (zero: the massless gimbal links). The results
  /// equal the general formulas' to round-off (tests/core/test_serial_chain.cpp). `prismatic`
  /// is the joint's kind, read by the mixed-chain functions only.
  struct JointShape {
    int axis{-1};         ///< 0, 1, 2: the joint axis is sign * e_axis of J; -1: a general axis
    double sign{1};
    bool identityPJ{false}, identityJB{false}, diagonalInertia{false}, zeroInertia{false};
    bool prismatic{false};
  };
  static JointShape shapeOf(const RevoluteJointSpec& s) {
    JointShape shape;
    for (int k = 0; k < 3; ++k)
      for (double sign : {1.0, -1.0})
        if (s.axis == sign * Eigen::Vector3d::Unit(k)) shape.axis = k, shape.sign = sign;
    shape.identityPJ = s.R_PJ == Eigen::Matrix3d::Identity();
    shape.identityJB = s.R_JB == Eigen::Matrix3d::Identity();
    shape.diagonalInertia = s.inertiaCom.isDiagonal(0);
    shape.zeroInertia = s.inertiaCom.isZero(0);
    shape.prismatic = s.kind == ChainJointKind::kPrismatic;
    return shape;
  }

  /// Poses, joint axes and points, COMs and inertias in G at q (kept for the last q).
  void update(const VectorN& q) const {
    if (q == m_lastQ) return;
    if (m_anyPrismatic) mixedUpdateKinematics(q);
    else revoluteUpdateKinematics(q);
    m_lastQ = q;
  }

  [[gnu::cold, gnu::noinline]] void mixedUpdateKinematics(const VectorN& q) const {
    Eigen::Matrix3d R = m_Rbase;
    Eigen::Vector3d p = m_pbase;
    for (int i = 0; i < size(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RevoluteJointSpec& s = m_j[ui];
      const JointShape& shape = m_shape[ui];
      const Eigen::Matrix3d R_GJ0 = shape.identityPJ ? R : mul(R, s.R_PJ);  // joint frame before moving
      m_o[ui] = p + R * s.p_PJ;
      Eigen::Matrix3d R_GJ;
      if (shape.prismatic) {
        // Trans(q a): the joint frame keeps its orientation and its origin slides q along z.
        m_z[ui] = shape.axis >= 0 ? V3(shape.sign * R_GJ0.col(shape.axis)) : V3(R_GJ0 * s.axis);
        m_o[ui] += q[i] * m_z[ui];
        R_GJ = R_GJ0;
      } else if (shape.axis >= 0) {
        // Rot(sign e_k, q): e_a -> c e_a + s e_b and e_b -> -s e_a + c e_b, (k, a, b) cyclic.
        const int k = shape.axis, a = (k + 1) % 3, b = (k + 2) % 3;
        const double c = std::cos(q[i]), sn = shape.sign * std::sin(q[i]);
        m_z[ui] = shape.sign * R_GJ0.col(k);
        R_GJ.col(k) = R_GJ0.col(k);
        R_GJ.col(a) = c * R_GJ0.col(a) + sn * R_GJ0.col(b);
        R_GJ.col(b) = c * R_GJ0.col(b) - sn * R_GJ0.col(a);
      } else {
        m_z[ui] = R_GJ0 * s.axis;
        R_GJ = mul(R_GJ0, rotation(s.axis, q[i]));
      }
      R = shape.identityJB ? R_GJ : mul(R_GJ, s.R_JB);
      p = m_o[ui] + R_GJ * s.p_JB;
      m_pose[ui] = {R, p};
      m_c[ui] = p + R * s.com;
      if (shape.diagonalInertia) {
        if (!shape.zeroInertia) m_I[ui] = mul(R * s.inertiaCom.diagonal().asDiagonal(), R.transpose());
      } else {
        m_I[ui] = mul(mul(R, s.inertiaCom), R.transpose());
      }
    }
  }

  int m_n{N == Eigen::Dynamic ? 0 : N};  // used when N is Dynamic
  std::array<RevoluteJointSpec, MaxN> m_j{};
  Eigen::Vector3d m_g{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d m_Rbase{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d m_pbase{Eigen::Vector3d::Zero()};
  std::array<JointShape, MaxN> m_shape{};
  bool m_anyPrismatic{false};  // false: every call runs the revolute*() functions
  // Scratch: kinematics of the last q.
  mutable VectorN m_lastQ;
  mutable std::array<Pose, MaxN> m_pose{};
  mutable std::array<Eigen::Vector3d, MaxN> m_o{}, m_z{}, m_c{};
  mutable std::array<Eigen::Matrix3d, MaxN> m_I{};
};

/// The exo's chain: its joint count is a property of the model.
using ExoSerialChain = SerialChain<Eigen::Dynamic, kMaxExoJoints>;

}  // namespace exo
