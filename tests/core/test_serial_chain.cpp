// The Eigen serial chain against closed-form dynamics: a pendulum and the planar two-link arm
// (Spong, Hutchinson & Vidyasagar, eq. 7.87), the mass matrix against the kinetic energy, and
// the recursive Newton-Euler pass against the composite-body mass matrix. Random chains of
// revolute and prismatic joints against Simbody (Pin and Slider mobilizers built here), finite
// differences and the power balance. The 5-DOF exo and the human arm are checked against
// Simbody in tests/exo_model and tests/human_model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <vector>

#include "core/rng.h"
#include "core/serial_chain.h"
#include "core/simbody.h"

namespace exo {
namespace {

const Eigen::Vector3d kG(0, -9.81, 0);

/// A planar chain in the x-y plane turning about z: link i of length l_i along its own x, COM at
/// lc_i, mass m_i, inertia I_i about z at the COM (the textbook two-link arm for N = 2).
template <int N>
SerialChain<N> planarChain(const std::array<double, N>& l, const std::array<double, N>& lc,
                           const std::array<double, N>& m, const std::array<double, N>& I) {
  std::array<RevoluteJointSpec, N> j;
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    j[ui].p_PJ = i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(l[ui - 1], 0, 0);
    j[ui].mass = m[ui];
    j[ui].com = Eigen::Vector3d(lc[ui], 0, 0);
    j[ui].inertiaCom = Eigen::Vector3d(I[ui], I[ui], I[ui]).asDiagonal();
  }
  return SerialChain<N>(j, kG);
}

TEST(SerialChain, PendulumMatchesClosedForm) {
  // tau = (I + m lc^2) q'' + m g lc cos q  (q = 0: the link horizontal along +x, g along -y).
  const double m = 1.7, lc = 0.31, I = 0.02;
  const auto chain = planarChain<1>({0.5}, {lc}, {m}, {I});
  Rng rng = makeRng(3);
  for (int n = 0; n < 20; ++n) {
    Eigen::Matrix<double, 1, 1> q, qd, qdd;
    q << sampleUniform(rng, -3, 3);
    qd << sampleUniform(rng, -5, 5);
    qdd << sampleUniform(rng, -20, 20);
    const double expected = (I + m * lc * lc) * qdd[0] + m * 9.81 * lc * std::cos(q[0]);
    EXPECT_NEAR(chain.calcInverseDynamics(q, qd, qdd)[0], expected, 1e-13);
    EXPECT_NEAR(chain.calcMassMatrix(q)(0, 0), I + m * lc * lc, 1e-15);
  }
}

TEST(SerialChain, TwoLinkArmMatchesTextbookEquations) {
  const double l1 = 0.4, lc1 = 0.2, lc2 = 0.15, m1 = 2.0, m2 = 1.2, I1 = 0.03, I2 = 0.01;
  const auto chain = planarChain<2>({l1, 0.3}, {lc1, lc2}, {m1, m2}, {I1, I2});
  Rng rng = makeRng(5);
  for (int n = 0; n < 50; ++n) {
    Eigen::Vector2d q, qd, qdd;
    for (int i = 0; i < 2; ++i) {
      q[i] = sampleUniform(rng, -3, 3);
      qd[i] = sampleUniform(rng, -4, 4);
      qdd[i] = sampleUniform(rng, -10, 10);
    }
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I1 + I2;
    M(0, 1) = M(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    M(1, 1) = m2 * lc2 * lc2 + I2;
    const double h = -m2 * l1 * lc2 * s2;
    const Eigen::Vector2d C(h * qd[1] * qd[1] + 2 * h * qd[0] * qd[1], -h * qd[0] * qd[0]);
    const Eigen::Vector2d G((m1 * lc1 + m2 * l1) * 9.81 * std::cos(q[0]) + m2 * lc2 * 9.81 * std::cos(q[0] + q[1]),
                            m2 * lc2 * 9.81 * std::cos(q[0] + q[1]));
    EXPECT_LT((chain.calcMassMatrix(q) - M).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((chain.calcCoriolis(q, qd) - C).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((chain.calcGravity(q) - G).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((chain.calcInverseDynamics(q, qd, qdd) - (M * qdd + C + G)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

/// A general 3-D chain: skew axes, offsets, full inertias, an armature.
SerialChain<4> randomChain(Rng& rng) {
  std::array<RevoluteJointSpec, 4> j;
  auto rv = [&](double s) { return Eigen::Vector3d(sampleUniform(rng, -s, s), sampleUniform(rng, -s, s), sampleUniform(rng, -s, s)); };
  for (auto& s : j) {
    s.R_PJ = Eigen::AngleAxisd(sampleUniform(rng, -3, 3), rv(1).normalized()).toRotationMatrix();
    s.p_PJ = rv(0.3);
    s.axis = rv(1).normalized();
    s.R_JB = Eigen::AngleAxisd(sampleUniform(rng, -3, 3), rv(1).normalized()).toRotationMatrix();
    s.p_JB = rv(0.1);
    s.mass = sampleUniform(rng, 0.2, 3);
    s.com = rv(0.2);
    const Eigen::Matrix3d A = Eigen::Matrix3d::Random();
    s.inertiaCom = 0.01 * (A * A.transpose() + Eigen::Matrix3d::Identity());
    s.armature = sampleUniform(rng, 0, 0.05);
  }
  return SerialChain<4>(j, Eigen::Vector3d(0.3, -9.8, 0.1), Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                        Eigen::Vector3d(0.1, 0.2, -0.3));
}

TEST(SerialChain, BodyPosesAndStationsAreTheProductOfTheJointTransforms) {
  // X_GB_i = X_base prod_k ([R_PJ, p_PJ] [Rot(axis, q_k), 0] [R_JB, p_JB]) with Eigen's own
  // Isometry3d and AngleAxis, and a station p_B of body i at X_GB_i p_B: random chains (general
  // axes and every offset non-zero) and chains on signed coordinate axes (the specialised path).
  Rng rng = makeRng(23);
  for (int variant = 0; variant < 2; ++variant) {
    auto chain = randomChain(rng);
    if (variant == 1) {
      std::array<RevoluteJointSpec, 4> j;
      std::copy(chain.joints().begin(), chain.joints().end(), j.begin());
      for (std::size_t i = 0; i < j.size(); ++i) j[i].axis = (i % 2 ? -1.0 : 1.0) * Eigen::Vector3d::Unit(static_cast<int>(i % 3));
      chain = SerialChain<4>(j, chain.gravity(), Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                             Eigen::Vector3d(0.1, 0.2, -0.3));
    }
    const auto& joints = chain.joints();
    for (int n = 0; n < 20; ++n) {
      Eigen::Vector4d q;
      for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3);
      Eigen::Isometry3d X = Eigen::Translation3d(0.1, 0.2, -0.3) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX());
      for (int i = 0; i < 4; ++i) {
        const RevoluteJointSpec& s = joints[static_cast<std::size_t>(i)];
        Eigen::Isometry3d PJ = Eigen::Isometry3d::Identity(), JB = Eigen::Isometry3d::Identity();
        PJ.linear() = s.R_PJ;
        PJ.translation() = s.p_PJ;
        JB.linear() = s.R_JB;
        JB.translation() = s.p_JB;
        X = X * PJ * Eigen::AngleAxisd(q[i], s.axis) * JB;
        const auto pose = chain.calcBodyPose(q, i);
        EXPECT_LT((pose.R - X.linear()).cwiseAbs().maxCoeff(), 1e-14) << "variant " << variant << " body " << i;
        EXPECT_LT((pose.p - X.translation()).cwiseAbs().maxCoeff(), 1e-14) << "variant " << variant << " body " << i;
        const Eigen::Vector3d pB(0.05, -0.02, 0.11);
        EXPECT_LT((chain.calcStation(q, i, pB) - X * pB).cwiseAbs().maxCoeff(), 1e-14) << "variant " << variant << " body " << i;
      }
    }
  }
}

TEST(SerialChain, NewtonEulerAgreesWithTheCompositeBodyMassMatrix) {
  Rng rng = makeRng(11);
  const auto chain = randomChain(rng);
  for (int n = 0; n < 30; ++n) {
    Eigen::Vector4d q, qd;
    for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3);
    const Eigen::Matrix4d M = chain.calcMassMatrix(q);
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_GT(M.ldlt().vectorD().minCoeff(), 0.0);
    const Eigen::Vector4d bias = chain.calcInverseDynamics(q, qd, Eigen::Vector4d::Zero());
    for (int c = 0; c < 4; ++c)  // ID is affine in q'': column c of M = ID(e_c) - ID(0)
      EXPECT_LT((chain.calcInverseDynamics(q, qd, Eigen::Vector4d::Unit(c)) - bias - M.col(c)).cwiseAbs().maxCoeff(),
                1e-13);
    EXPECT_LT((bias - chain.calcGravity(q) - chain.calcCoriolis(q, qd)).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(SerialChain, VelocityTermsAreTheChristoffelFormOfTheMassMatrix) {
  // Lagrange: c_i(q, q') = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q'_j q'_k, with dM/dq by central
  // differences (h = 1e-5) of the composite-body mass matrix, which never sees a velocity: an
  // independent check of every velocity term of the Newton-Euler pass (gyroscopic ones included).
  Rng rng = makeRng(17);
  const auto chain = randomChain(rng);
  const double h = 1e-5;
  double worst = 0;
  for (int n = 0; n < 20; ++n) {
    Eigen::Vector4d q, qd;
    for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3);
    std::array<Eigen::Matrix4d, 4> dM;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector4d e = h * Eigen::Vector4d::Unit(k);
      dM[static_cast<std::size_t>(k)] = (chain.calcMassMatrix(q + e) - chain.calcMassMatrix(q - e)) / (2 * h);
    }
    Eigen::Vector4d c = Eigen::Vector4d::Zero();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          c[i] += (dM[static_cast<std::size_t>(k)](i, j) - 0.5 * dM[static_cast<std::size_t>(i)](j, k)) * qd[j] * qd[k];
    const Eigen::Vector4d got = chain.calcCoriolis(q, qd);
    const double e = (got - c).cwiseAbs().maxCoeff() / std::max(1.0, c.cwiseAbs().maxCoeff());
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-8) << "sample " << n << "\n" << got.transpose() << "\n" << c.transpose();  // measured 2.9e-10
  }
  std::printf("largest relative difference from the Christoffel form: %.2e\n", worst);
}

TEST(SerialChain, KineticEnergyIsHalfQdotMQdot) {
  // 1/2 q'^T M q' against the sum over bodies of 1/2 m |v_c|^2 + 1/2 w^T I w, with v_c and w
  // from the frame Jacobians (the armature excluded).
  Rng rng = makeRng(13);
  auto chain = randomChain(rng);
  std::array<RevoluteJointSpec, 4> j;
  std::copy(chain.joints().begin(), chain.joints().end(), j.begin());
  for (auto& s : j) s.armature = 0;
  chain = SerialChain<4>(j, chain.gravity());
  for (int n = 0; n < 20; ++n) {
    Eigen::Vector4d q, qd;
    for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3);
    double T = 0;
    for (int b = 0; b < 4; ++b) {
      const auto& s = j[static_cast<std::size_t>(b)];
      const Eigen::Matrix<double, 6, 1> V = chain.calcFrameJacobian(q, b, s.com) * qd;
      const Eigen::Matrix3d R = chain.calcBodyPose(q, b).R;
      T += 0.5 * s.mass * V.tail<3>().squaredNorm() + 0.5 * V.head<3>().dot(R * s.inertiaCom * R.transpose() * V.head<3>());
    }
    EXPECT_NEAR(0.5 * qd.dot(chain.calcMassMatrix(q) * qd), T, 1e-13 * std::max(1.0, T));
  }
}

TEST(SerialChain, ExternalForceEntersAsJacobianTranspose) {
  Rng rng = makeRng(17);
  const auto chain = randomChain(rng);
  Eigen::Vector4d q, qd, qdd;
  for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3), qdd[i] = sampleUniform(rng, -3, 3);
  SerialChain<4>::BodyForces F;
  Eigen::Vector4d expected = chain.calcInverseDynamics(q, qd, qdd);
  for (int b = 0; b < 4; ++b) {
    F[static_cast<std::size_t>(b)] = Eigen::Matrix<double, 6, 1>::Random();
    expected -= chain.calcFrameJacobian(q, b, Eigen::Vector3d::Zero()).transpose() * F[static_cast<std::size_t>(b)];
  }
  EXPECT_LT((chain.calcInverseDynamics(q, qd, qdd, &F) - expected).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(SerialChain, BodyVelocitiesAreTheOriginFrameJacobianTimesQdot) {
  // Independent: J(q) of the frame at each body origin (axis cross products) times q'.
  Rng rng = makeRng(19);
  const auto chain = randomChain(rng);
  for (int n = 0; n < 20; ++n) {
    Eigen::Vector4d q, qd;
    for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3);
    std::array<Eigen::Matrix<double, 6, 1>, 4> V;
    chain.calcBodyVelocities(q, qd, V);
    for (int b = 0; b < 4; ++b)
      EXPECT_LT((V[static_cast<std::size_t>(b)] - chain.calcFrameJacobian(q, b, Eigen::Vector3d::Zero()) * qd)
                    .cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(SerialChain, GravityTorqueIsTheGradientOfTheGravityPotential) {
  // G(q) = dV/dq by central differences (step 1e-6: truncation ~1e-12, round-off ~1e-10).
  Rng rng = makeRng(23);
  const auto chain = randomChain(rng);
  for (int n = 0; n < 10; ++n) {
    Eigen::Vector4d q;
    for (int i = 0; i < 4; ++i) q[i] = sampleUniform(rng, -3, 3);
    const Eigen::Vector4d G = chain.calcGravity(q);
    for (int i = 0; i < 4; ++i) {
      const double h = 1e-6;
      const Eigen::Vector4d e = h * Eigen::Vector4d::Unit(i);
      const double dV = (chain.calcGravityPotential(q + e) - chain.calcGravityPotential(q - e)) / (2 * h);
      EXPECT_NEAR(G[i], dV, 1e-8) << "joint " << i;
    }
  }
}

TEST(SerialChain, CoordinateAxesAndIdentityFramesGiveTheGeneralFormulasResults) {
  // The fast paths of the pose update (an axis +-e_k, identity joint or body frames, diagonal or
  // zero inertias) against the same chain written with general axes: every joint conjugated by
  // a random rotation Q (R_PJ Q, axis Q^T a, Q^T R_JB, Q^T p_JB) has the same body poses, but
  // takes the general path. The mass matrix is also checked against the kinetic energy from
  // the frame Jacobians and R I R^T formed here.
  Rng rng = makeRng(29);
  auto rv = [&](double s) { return Eigen::Vector3d(sampleUniform(rng, -s, s), sampleUniform(rng, -s, s), sampleUniform(rng, -s, s)); };
  auto rot = [&] { return Eigen::AngleAxisd(sampleUniform(rng, -3, 3), rv(1).normalized()).toRotationMatrix(); };
  std::array<RevoluteJointSpec, 6> fast;
  for (int i = 0; i < 6; ++i) {
    RevoluteJointSpec& s = fast[static_cast<std::size_t>(i)];
    s.axis = (i % 2 ? -1.0 : 1.0) * Eigen::Vector3d::Unit(i / 2);  // +x, -x, +y, -y, +z, -z
    if (i % 3 != 0) s.R_PJ = rot();
    if (i % 2 != 0) s.R_JB = rot();
    s.p_PJ = rv(0.3);
    s.p_JB = rv(0.1);
    if (i == 1) continue;  // a massless link
    s.mass = sampleUniform(rng, 0.2, 3);
    s.com = rv(0.2);
    const Eigen::Matrix3d A = Eigen::Matrix3d::Random();
    s.inertiaCom = i % 2 ? Eigen::Matrix3d(0.01 * (A * A.transpose() + Eigen::Matrix3d::Identity()))
                         : Eigen::Matrix3d(rv(0.02).cwiseAbs().asDiagonal()) + 0.01 * Eigen::Matrix3d::Identity();
    s.armature = sampleUniform(rng, 0, 0.05);
  }
  std::array<RevoluteJointSpec, 6> general = fast;
  for (auto& s : general) {
    const Eigen::Matrix3d Q = rot();
    s.R_PJ = s.R_PJ * Q;
    s.axis = Q.transpose() * s.axis;
    s.R_JB = Q.transpose() * s.R_JB;
    s.p_JB = Q.transpose() * s.p_JB;
  }
  const Eigen::Vector3d g(0.3, -9.8, 0.1);
  const SerialChain<6> a(fast, g), b(general, g);
  using V6 = Eigen::Matrix<double, 6, 1>;
  for (int n = 0; n < 30; ++n) {
    V6 q, qd, qdd;
    for (int i = 0; i < 6; ++i) q[i] = sampleUniform(rng, -3, 3), qd[i] = sampleUniform(rng, -3, 3), qdd[i] = sampleUniform(rng, -9, 9);
    for (int k = 0; k < 6; ++k) {
      EXPECT_LT((a.calcBodyPose(q, k).R - b.calcBodyPose(q, k).R).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((a.calcBodyPose(q, k).p - b.calcBodyPose(q, k).p).cwiseAbs().maxCoeff(), 1e-14);
    }
    EXPECT_LT((a.calcFrameJacobian(q, 5, fast[5].com) - b.calcFrameJacobian(q, 5, fast[5].com)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((a.calcMassMatrix(q) - b.calcMassMatrix(q)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((a.calcInverseDynamics(q, qd, qdd) - b.calcInverseDynamics(q, qd, qdd)).cwiseAbs().maxCoeff(), 1e-12);
    double T = 0;
    for (int k = 0; k < 6; ++k) {
      const auto& s = fast[static_cast<std::size_t>(k)];
      const V6 V = a.calcFrameJacobian(q, k, s.com) * qd;
      const Eigen::Matrix3d R = a.calcBodyPose(q, k).R;
      T += 0.5 * s.mass * V.tail<3>().squaredNorm() + 0.5 * V.head<3>().dot(R * s.inertiaCom * R.transpose() * V.head<3>()) +
           0.5 * s.armature * qd[k] * qd[k];
    }
    EXPECT_NEAR(a.calcKineticEnergy(q, qd), T, 1e-13 * std::max(1.0, T));
  }
}

// ---- Prismatic joints: random chains of both kinds against Simbody, finite differences and
// the power balance.

/// A random exo-sized chain: n joints, each revolute or prismatic (at least one prismatic), with
/// a general axis or a signed coordinate axis (the fast path), random or identity joint and body
/// frames, masses 0.2..3 kg, physical inertias (R diag(b+c, a+c, a+b) R^T: Simbody accepts them)
/// and armatures, a random base pose and gravity.
struct MixedChain {
  std::vector<RevoluteJointSpec> joints;
  Eigen::Matrix3d R_Gbase;
  Eigen::Vector3d p_Gbase, g;
  ExoSerialChain chain() const { return ExoSerialChain(joints, g, R_Gbase, p_Gbase); }
};

MixedChain makeMixedChain(Rng& rng, int n) {
  auto rv = [&](double s) { return Eigen::Vector3d(sampleUniform(rng, -s, s), sampleUniform(rng, -s, s), sampleUniform(rng, -s, s)); };
  auto rot = [&] { return Eigen::AngleAxisd(sampleUniform(rng, -3, 3), rv(1).normalized()).toRotationMatrix(); };
  auto coin = [&] { return sampleUniform(rng, 0, 1) < 0.5; };
  MixedChain c;
  c.joints.resize(static_cast<std::size_t>(n));
  bool anyPrismatic = false;
  for (RevoluteJointSpec& s : c.joints) {
    s.kind = coin() ? ChainJointKind::kPrismatic : ChainJointKind::kRevolute;
    anyPrismatic = anyPrismatic || s.kind == ChainJointKind::kPrismatic;
    const int axis = static_cast<int>(sampleUniform(rng, 0, 2.999));
    s.axis = coin() ? Eigen::Vector3d(rv(1).normalized()) : Eigen::Vector3d((coin() ? 1.0 : -1.0) * Eigen::Vector3d::Unit(axis));
    if (coin()) s.R_PJ = rot();
    if (coin()) s.R_JB = rot();
    s.p_PJ = rv(0.3);
    s.p_JB = rv(0.1);
    s.mass = sampleUniform(rng, 0.2, 3);
    s.com = rv(0.2);
    const Eigen::Vector3d second = 0.01 * rv(1).cwiseAbs() + Eigen::Vector3d::Constant(1e-3);
    const Eigen::Matrix3d R = rot();
    const Eigen::Vector3d moments(second[1] + second[2], second[0] + second[2], second[0] + second[1]);
    s.inertiaCom = R * moments.asDiagonal() * R.transpose();
    s.inertiaCom = (0.5 * (s.inertiaCom + s.inertiaCom.transpose())).eval();
    s.armature = sampleUniform(rng, 0, 0.05);
  }
  if (!anyPrismatic) c.joints[static_cast<std::size_t>(sampleUniform(rng, 0, n - 1e-9))].kind = ChainJointKind::kPrismatic;
  c.R_Gbase = rot();
  c.p_Gbase = rv(0.3);
  c.g = Eigen::Vector3d(0, -9.81, 0) + rv(1);
  return c;
}

/// Random q (revolute +-3 rad, prismatic +-0.5 m), or a vector uniform in +-scale.
ExoVector randomQ(Rng& rng, const MixedChain& c) {
  ExoVector q(static_cast<int>(c.joints.size()));
  for (int i = 0; i < q.size(); ++i)
    q[i] = c.joints[static_cast<std::size_t>(i)].kind == ChainJointKind::kPrismatic ? sampleUniform(rng, -0.5, 0.5)
                                                                                    : sampleUniform(rng, -3, 3);
  return q;
}
ExoVector randomVector(Rng& rng, int n, double scale) {
  ExoVector v(n);
  for (int i = 0; i < n; ++i) v[i] = sampleUniform(rng, -scale, scale);
  return v;
}

SimTK::Vec3 toVec3(const Eigen::Vector3d& v) { return SimTK::Vec3(v[0], v[1], v[2]); }
Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
SimTK::Rotation toRotation(const Eigen::Matrix3d& R) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) m(r, k) = R(r, k);
  return SimTK::Rotation(m, true);  // already orthonormal: taken as is
}
Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) m(r, k) = R.asMat33()(r, k);
  return m;
}

/// The same chain in Simbody, built from the specs alone: joint i is a Pin (a turn about the
/// common z of its F and M frames) or a Slider (a translation along their common x), with F the
/// joint frame J_i turned so that that axis is a_i and M the same frame on the body
/// (X_BM = X_JB^-1 R_JF); gravity is a Force::UniformGravity.
class SimbodyChain {
 public:
  explicit SimbodyChain(const MixedChain& c) {
    SimTK::MobilizedBody parent = m_matter.Ground();
    for (std::size_t i = 0; i < c.joints.size(); ++i) {
      const RevoluteJointSpec& s = c.joints[i];
      const bool slider = s.kind == ChainJointKind::kPrismatic;
      const SimTK::Transform X_JF(SimTK::Rotation(SimTK::UnitVec3(toVec3(s.axis)), SimTK::CoordinateAxis(slider ? 0 : 2)));
      SimTK::Transform X_PJ(toRotation(s.R_PJ), toVec3(s.p_PJ));
      if (i == 0) X_PJ = SimTK::Transform(toRotation(c.R_Gbase), toVec3(c.p_Gbase)) * X_PJ;
      const SimTK::Transform X_JB(toRotation(s.R_JB), toVec3(s.p_JB));
      const Eigen::Matrix3d& I = s.inertiaCom;
      const SimTK::Inertia I_Bo = SimTK::Inertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)) +
                                  SimTK::Inertia(toVec3(s.com), s.mass);
      const SimTK::Body::Rigid body(SimTK::MassProperties(s.mass, toVec3(s.com), I_Bo));
      if (slider) parent = SimTK::MobilizedBody::Slider(parent, X_PJ * X_JF, body, ~X_JB * X_JF);
      else parent = SimTK::MobilizedBody::Pin(parent, X_PJ * X_JF, body, ~X_JB * X_JF);
      m_bodies.push_back(parent);
    }
    SimTK::Force::UniformGravity(m_forces, m_matter, toVec3(c.g));
    m_state = m_system.realizeTopology();
  }

  /// Sets q and q' (u = q' for Pins and Sliders) and realizes to Dynamics.
  void set(const ExoVector& q, const ExoVector& qd) {
    for (std::size_t i = 0; i < m_bodies.size(); ++i) {
      m_bodies[i].setOneQ(m_state, 0, q[static_cast<int>(i)]);
      m_bodies[i].setOneU(m_state, 0, qd[static_cast<int>(i)]);
    }
    m_system.realize(m_state, SimTK::Stage::Dynamics);
  }
  const SimTK::MobilizedBody& body(int i) const { return m_bodies[static_cast<std::size_t>(i)]; }
  const SimTK::State& state() const { return m_state; }

  Eigen::MatrixXd calcFrameJacobian(int i, const Eigen::Vector3d& p_B) const {
    SimTK::Matrix J;
    m_matter.calcFrameJacobian(m_state, body(i).getMobilizedBodyIndex(), toVec3(p_B), J);
    return toEigen(J);
  }
  Eigen::MatrixXd calcMassMatrix() const {
    SimTK::Matrix M;
    m_matter.calcM(m_state, M);
    return toEigen(M);
  }
  /// M q'' + C q' - J^T (gravity + F): Simbody's residual with gravity's and F's body forces applied.
  ExoVector calcInverseDynamics(const ExoVector& qdd, const ExoSerialChain::BodyForces* external) const {
    SimTK::Vector_<SimTK::SpatialVec> F = m_system.getRigidBodyForces(m_state, SimTK::Stage::Dynamics);
    SimTK::Vector udot(static_cast<int>(m_bodies.size()));
    for (std::size_t i = 0; i < m_bodies.size(); ++i) {
      m_bodies[i].updOneFromUPartition(m_state, 0, udot) = qdd[static_cast<int>(i)];
      if (!external) continue;
      const Eigen::Matrix<double, 6, 1>& e = (*external)[i];
      F[m_bodies[i].getMobilizedBodyIndex()] += SimTK::SpatialVec(toVec3(e.head<3>()), toVec3(e.tail<3>()));
    }
    SimTK::Vector residual;
    m_matter.calcResidualForceIgnoringConstraints(m_state, SimTK::Vector(udot.size(), 0.0), F, udot, residual);
    ExoVector tau(udot.size());
    for (std::size_t i = 0; i < m_bodies.size(); ++i)
      tau[static_cast<int>(i)] = m_bodies[i].getOneFromUPartition(m_state, 0, residual);
    return tau;
  }

 private:
  static Eigen::MatrixXd toEigen(const SimTK::Matrix& A) {
    Eigen::MatrixXd m(A.nrow(), A.ncol());
    for (int r = 0; r < A.nrow(); ++r)
      for (int k = 0; k < A.ncol(); ++k) m(r, k) = A(r, k);
    return m;
  }

  SimTK::MultibodySystem m_system;
  SimTK::SimbodyMatterSubsystem m_matter{m_system};
  SimTK::GeneralForceSubsystem m_forces{m_system};
  std::vector<SimTK::MobilizedBody> m_bodies;
  SimTK::State m_state;
};

/// max |a - b| / max(1, max |b|).
double relativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

constexpr int kMixedChains = 40;  // sizes 1..8, five chains of each

TEST(SerialChain, PrismaticJointCarriesWeightAndInertiaAlongItsAxis) {
  // One slider on a tilted axis a (in G): tau = (m + armature) q'' - m g . a, M = m + armature,
  // the body translated by q a without turning; for the run-time size and SerialChain<1>.
  RevoluteJointSpec s;
  s.kind = ChainJointKind::kPrismatic;
  s.axis = Eigen::Vector3d(1, 2, -2) / 3;
  s.p_PJ = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.mass = 1.3;
  s.com = Eigen::Vector3d(0.05, -0.1, 0.2);
  s.inertiaCom = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();
  s.armature = 0.4;
  const Eigen::Vector3d g(0.5, -9.81, 0.2);
  const ExoSerialChain chain(std::span<const RevoluteJointSpec>(&s, 1), g);
  const SerialChain<1> fixed(std::span<const RevoluteJointSpec>(&s, 1), g);
  Rng rng = makeRng(41);
  for (int n = 0; n < 20; ++n) {
    const ExoVector q = randomVector(rng, 1, 0.5), qd = randomVector(rng, 1, 3), qdd = randomVector(rng, 1, 9);
    const double expected = (s.mass + s.armature) * qdd[0] - s.mass * g.dot(s.axis);
    EXPECT_NEAR(chain.calcInverseDynamics(q, qd, qdd)[0], expected, 1e-14);
    EXPECT_NEAR(fixed.calcInverseDynamics(Eigen::Matrix<double, 1, 1>(q[0]), Eigen::Matrix<double, 1, 1>(qd[0]),
                                          Eigen::Matrix<double, 1, 1>(qdd[0]))[0], expected, 1e-14);
    EXPECT_NEAR(chain.calcMassMatrix(q)(0, 0), s.mass + s.armature, 1e-15);
    EXPECT_LT((chain.calcBodyPose(q, 0).p - (s.p_PJ + q[0] * s.axis)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_TRUE(chain.calcBodyPose(q, 0).R == Eigen::Matrix3d::Identity());
  }
}

TEST(SerialChain, PrismaticChainPosesAndJacobiansMatchTheJointProductAndFiniteDifferences) {
  // Poses against X_base prod_k X_PJ M_k(q_k) X_JB with Eigen's Isometry3d (M_k an AngleAxis or
  // a Translation), and the Jacobian of a station against central differences of the chain's
  // own poses (h = 1e-6: truncation ~1e-13, round-off ~1e-10): the linear part from the
  // station, the angular from R(q + h e_c) R(q - h e_c)^T = I + 2h [omega_c]x + O(h^2).
  Rng rng = makeRng(43);
  double worstFk = 0, worstFd = 0;
  for (int k = 0; k < kMixedChains; ++k) {
    const MixedChain c = makeMixedChain(rng, 1 + k % kMaxExoJoints);
    const ExoSerialChain chain = c.chain();
    const int n = chain.size();
    for (int sample = 0; sample < 5; ++sample) {
      const ExoVector q = randomQ(rng, c);
      Eigen::Isometry3d X = Eigen::Translation3d(c.p_Gbase) * Eigen::Isometry3d(c.R_Gbase);
      for (int i = 0; i < n; ++i) {
        const RevoluteJointSpec& s = c.joints[static_cast<std::size_t>(i)];
        Eigen::Isometry3d PJ = Eigen::Isometry3d::Identity(), JB = Eigen::Isometry3d::Identity(), Jq = Eigen::Isometry3d::Identity();
        PJ.linear() = s.R_PJ;
        PJ.translation() = s.p_PJ;
        JB.linear() = s.R_JB;
        JB.translation() = s.p_JB;
        if (s.kind == ChainJointKind::kPrismatic) Jq.translation() = q[i] * s.axis;
        else Jq.linear() = Eigen::AngleAxisd(q[i], s.axis).toRotationMatrix();
        X = X * PJ * Jq * JB;
        const ChainPose& pose = chain.calcBodyPose(q, i);
        worstFk = std::max({worstFk, (pose.R - X.linear()).cwiseAbs().maxCoeff(), (pose.p - X.translation()).cwiseAbs().maxCoeff()});
      }
      const int b = n - 1 - sample % n;
      const Eigen::Vector3d pB(0.05, -0.02, 0.11);
      const auto J = chain.calcFrameJacobian(q, b, pB);
      const double h = 1e-6;
      for (int col = 0; col < n; ++col) {
        ExoVector qp = q, qm = q;
        qp[col] += h;
        qm[col] -= h;
        const Eigen::Vector3d v = (chain.calcStation(qp, b, pB) - chain.calcStation(qm, b, pB)) / (2 * h);
        const Eigen::Matrix3d Rp = chain.calcBodyPose(qp, b).R;  // a copy: the pose is the chain's scratch
        const Eigen::Matrix3d D = Rp * chain.calcBodyPose(qm, b).R.transpose();
        const Eigen::Vector3d w = Eigen::Vector3d(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1)) / (4 * h);
        worstFd = std::max({worstFd, (J.col(col).head<3>() - w).cwiseAbs().maxCoeff(),
                            (J.col(col).tail<3>() - v).cwiseAbs().maxCoeff()});
      }
    }
  }
  EXPECT_LT(worstFk, 1e-13);  // measured 5.6e-16
  EXPECT_LT(worstFd, 1e-8);   // measured 2.4e-10
  std::printf("poses vs the joint product %.2e, Jacobian vs central differences %.2e\n", worstFk, worstFd);
}

TEST(SerialChain, PrismaticChainKinematicsMatchSimbodyPinsAndSliders) {
  // Body poses, each body's frame Jacobian at a station and the body velocities (origin) against
  // Simbody's, to 1e-12 (relative to max(1, |Simbody's value|)).
  Rng rng = makeRng(47);
  double worst = 0;
  for (int k = 0; k < kMixedChains; ++k) {
    const MixedChain c = makeMixedChain(rng, 1 + k % kMaxExoJoints);
    const ExoSerialChain chain = c.chain();
    SimbodyChain sb(c);
    const int n = chain.size();
    for (int sample = 0; sample < 5; ++sample) {
      const ExoVector q = randomQ(rng, c), qd = randomVector(rng, n, 3);
      sb.set(q, qd);
      std::array<Eigen::Matrix<double, 6, 1>, kMaxExoJoints> V;
      chain.calcBodyVelocities(q, qd, V);
      for (int i = 0; i < n; ++i) {
        const SimTK::Transform& X = sb.body(i).getBodyTransform(sb.state());
        const SimTK::SpatialVec& Vsb = sb.body(i).getBodyVelocity(sb.state());
        Eigen::Matrix<double, 6, 1> Vexpected;
        Vexpected << toEigen(Vsb[0]), toEigen(Vsb[1]);
        const Eigen::Vector3d pB(0.05, -0.02, 0.11);
        worst = std::max({worst, relativeDifference(chain.calcBodyPose(q, i).R, toEigen(X.R())),
                          relativeDifference(chain.calcBodyPose(q, i).p, toEigen(X.p())),
                          relativeDifference(chain.calcFrameJacobian(q, i, pB), sb.calcFrameJacobian(i, pB)),
                          relativeDifference(V[static_cast<std::size_t>(i)], Vexpected)});
      }
    }
  }
  EXPECT_LT(worst, 1e-12);  // measured 1.2e-15
  std::printf("largest relative difference from Simbody (poses, Jacobians, velocities): %.2e\n", worst);
}

TEST(SerialChain, PrismaticChainDynamicsMatchSimbody) {
  // Inverse dynamics with gravity and random external body forces against Simbody's residual
  // (calcResidualForceIgnoringConstraints with gravity's and the external body forces applied),
  // the mass matrix against calcM; Simbody has no armature, so it is added to its results
  // (armature q'' and the diagonal). 1e-10 relative.
  Rng rng = makeRng(53);
  double worstId = 0, worstM = 0;
  for (int k = 0; k < kMixedChains; ++k) {
    const MixedChain c = makeMixedChain(rng, 1 + k % kMaxExoJoints);
    const ExoSerialChain chain = c.chain();
    SimbodyChain sb(c);
    const int n = chain.size();
    ExoVector armature(n);
    for (int i = 0; i < n; ++i) armature[i] = c.joints[static_cast<std::size_t>(i)].armature;
    for (int sample = 0; sample < 5; ++sample) {
      const ExoVector q = randomQ(rng, c), qd = randomVector(rng, n, 3), qdd = randomVector(rng, n, 9);
      sb.set(q, qd);
      ExoSerialChain::BodyForces F;
      for (int i = 0; i < n; ++i) F[static_cast<std::size_t>(i)] << randomVector(rng, 3, 2), randomVector(rng, 3, 20);
      const ExoVector armatureTau = armature.cwiseProduct(qdd);
      worstId = std::max({worstId,
                          relativeDifference(chain.calcInverseDynamics(q, qd, qdd), sb.calcInverseDynamics(qdd, nullptr) + armatureTau),
                          relativeDifference(chain.calcInverseDynamics(q, qd, qdd, &F), sb.calcInverseDynamics(qdd, &F) + armatureTau)});
      Eigen::MatrixXd M = sb.calcMassMatrix();
      M.diagonal() += armature;
      worstM = std::max(worstM, relativeDifference(chain.calcMassMatrix(q), M));
    }
  }
  EXPECT_LT(worstId, 1e-10);  // measured 7.1e-15
  EXPECT_LT(worstM, 1e-10);   // measured 1.3e-15
  std::printf("largest relative difference from Simbody: inverse dynamics %.2e, mass matrix %.2e\n", worstId, worstM);
}

TEST(SerialChain, PrismaticChainPowerEqualsTheRateOfEnergy) {
  // Along q(t) = q + t q' + t^2/2 q'', q'(t) = q' + t q'': d/dt (T + V) = q' . tau at t = 0, with
  // tau from Newton-Euler and T (the composite-body mass matrix, the armature included), V
  // (the COMs) by the fourth-order central difference in t (h = 2e-4: truncation ~1e-12,
  // round-off ~1e-12 of the energy). 1e-9 relative.
  Rng rng = makeRng(59);
  double worst = 0;
  for (int k = 0; k < kMixedChains; ++k) {
    const MixedChain c = makeMixedChain(rng, 1 + k % kMaxExoJoints);
    const ExoSerialChain chain = c.chain();
    const int n = chain.size();
    for (int sample = 0; sample < 5; ++sample) {
      const ExoVector q = randomQ(rng, c), qd = randomVector(rng, n, 3), qdd = randomVector(rng, n, 9);
      auto energy = [&](double t) {
        const ExoVector qt = q + t * qd + 0.5 * t * t * qdd, qdt = qd + t * qdd;
        return chain.calcKineticEnergy(qt, qdt) + chain.calcGravityPotential(qt);
      };
      const double h = 2e-4;
      const double dE = (8 * (energy(h) - energy(-h)) - (energy(2 * h) - energy(-2 * h))) / (12 * h);
      const double power = qd.dot(chain.calcInverseDynamics(q, qd, qdd));
      worst = std::max(worst, std::abs(dE - power) / std::max(1.0, std::abs(power)));
    }
  }
  EXPECT_LT(worst, 1e-9);  // measured 2.8e-11
  std::printf("largest relative power-balance error: %.2e\n", worst);
}

}  // namespace
}  // namespace exo
