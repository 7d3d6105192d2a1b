// Kinematics of both presets against independent computations: the paper's DH product for
// seed-dh, an AngleAxis chain for anatomical, and finite differences for the Jacobians.
#include <gtest/gtest.h>

#include "exo_test_util.h"

namespace exo {
namespace {

using test::randomQ;

Matrix4 homogeneous(const Matrix3& R, const Vector3& p) {
  Matrix4 T = Matrix4::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}

/// The paper's eqs. 3-7 as printed, with eq. 3's translation corrected to [r sin q0, -r cos q0, 0]
/// (docs/architecture.md correction 1). Lengths in metres. Returns T_0^{k+1} for k = 0..4.
std::array<Matrix4, 5> seedDhChain(const SeedDhLengths& d, const Vector5& q) {
  using std::cos;
  using std::sin;
  Matrix3 R;
  Vector3 p;
  std::array<Matrix4, 5> T;
  R << cos(q[0]), 0, sin(q[0]), sin(q[0]), 0, -cos(q[0]), 0, 1, 0;
  p << d.r * sin(q[0]), -d.r * cos(q[0]), 0;
  const Matrix4 T01 = homogeneous(R, p);
  R << cos(q[1]), -sin(q[1]), 0, sin(q[1]), cos(q[1]), 0, 0, 0, 1;
  p << d.scap * cos(q[1]), d.scap * sin(q[1]), 0;
  const Matrix4 T12 = homogeneous(R, p);
  R << sin(q[2]), 0, cos(q[2]), -cos(q[2]), 0, sin(q[2]), 0, -1, 0;
  p << d.link * cos(q[2]), d.link * sin(q[2]), 0;
  const Matrix4 T23 = homogeneous(R, p);
  R << 0, -sin(q[3]), -cos(q[3]), 0, cos(q[3]), -sin(q[3]), 1, 0, 0;
  p << -d.unit * cos(q[3]), -d.unit * sin(q[3]), 0;
  const Matrix4 T34 = homogeneous(R, p);
  R << cos(q[4]), -sin(q[4]), 0, sin(q[4]), cos(q[4]), 0, 0, 0, 1;
  p << 0, 0, -d.fullarm;
  const Matrix4 T45 = homogeneous(R, p);
  T[0] = T01;
  T[1] = T[0] * T12;
  T[2] = T[1] * T23;
  T[3] = T[2] * T34;
  T[4] = T[3] * T45;
  return T;
}

/// Anatomical chain from docs/conventions.md: z, -x, y at the shoulder, +z at the elbow,
/// +y (forearm) for pronation. Returns the pose of each link frame in ground.
std::array<Matrix4, 5> anatomicalChain(const ExoParams& p, const Vector5& q) {
  auto rot = [](double a, const Vector3& axis) {
    return Matrix3(Eigen::AngleAxisd(a, axis).toRotationMatrix());
  };
  std::array<Matrix4, 5> T;
  T[0] = homogeneous(rot(q[0], Vector3::UnitZ()), Vector3::Zero());
  T[1] = T[0] * homogeneous(rot(q[1], -Vector3::UnitX()), Vector3::Zero());
  T[2] = T[1] * homogeneous(rot(q[2], Vector3::UnitY()), Vector3::Zero());
  T[3] = T[2] * homogeneous(rot(q[3], Vector3::UnitZ()), Vector3(0, -p.upperArmLength, 0));
  T[4] = T[3] * homogeneous(rot(q[4], Vector3::UnitY()), Vector3::Zero());
  return T;
}

void expectPosesMatch(const ExoSystem& sys, SimTK::State& s, const std::array<Matrix4, 5>& T,
                      double tol) {
  for (int k = 0; k < kNumJoints; ++k) {
    const SimTK::Transform X = sys.exo().getLinkPose(s, k);
    const Matrix3 R = test::toMatrix3(X.R());
    const Vector3 p = toVector3(X.p());
    EXPECT_LT((R - T[static_cast<std::size_t>(k)].topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), tol)
        << "link " << k;
    EXPECT_LT((p - T[static_cast<std::size_t>(k)].topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), tol)
        << "link " << k;
  }
}

TEST(ExoKinematics, SeedDhEqualsCorrectedPaperDhProductAt100Configurations) {
  const ExoParams params = makeExoParams(KinematicPreset::kSeedDh);
  ExoSystem sys(params);
  SimTK::State s = sys.defaultState();
  Rng rng = makeRng(11);
  for (int n = 0; n < 100; ++n) {
    const Vector5 q = randomQ(params, rng);
    sys.exo().setQ(s, q);
    sys.system().realize(s, SimTK::Stage::Position);
    expectPosesMatch(sys, s, seedDhChain(params.seedDh, q), 1e-12);
    // The end effector is the origin of DH frame 5.
    const Vector3 ee = sys.exo().findFrameOrigin(s, "end_effector");
    EXPECT_LT((ee - seedDhChain(params.seedDh, q)[4].topRightCorner<3, 1>()).norm(), 1e-12);
  }
}

TEST(ExoKinematics, AnatomicalEqualsAxisAngleChainAt100Configurations) {
  const ExoParams params = makeExoParams(KinematicPreset::kAnatomical, 0.31, 0.24);
  ExoSystem sys(params);
  SimTK::State s = sys.defaultState();
  Rng rng = makeRng(12);
  for (int n = 0; n < 100; ++n) {
    const Vector5 q = randomQ(params, rng);
    sys.exo().setQ(s, q);
    sys.system().realize(s, SimTK::Stage::Position);
    const auto T = anatomicalChain(params, q);
    expectPosesMatch(sys, s, T, 1e-12);
    const Vector3 handle = T[4].topLeftCorner<3, 3>() * Vector3(0, -(0.24 + params.handleOffset), 0) +
                           T[4].topRightCorner<3, 1>();
    EXPECT_LT((sys.exo().findFrameOrigin(s, "handle") - handle).norm(), 1e-12);
  }
}

TEST(ExoKinematics, ZeroPostureHangsTheArmAndPositiveAnglesFollowTheConvention) {
  const ExoParams params = makeExoParams(KinematicPreset::kAnatomical);
  ExoSystem sys(params);
  SimTK::State s = sys.defaultState();
  auto wrist = [&](const Vector5& q) {
    sys.exo().setQ(s, q);
    sys.system().realize(s, SimTK::Stage::Position);
    return sys.exo().findStationInGround(s, 4, Vector3(0, -params.forearmLength, 0));
  };
  const double L = params.upperArmLength + params.forearmLength;
  EXPECT_LT((wrist(Vector5::Zero()) - Vector3(0, -L, 0)).norm(), 1e-12);  // hanging
  Vector5 q = Vector5::Zero();
  q[0] = 0.3;
  EXPECT_GT(wrist(q).x(), 0.05);  // flexion: forward (+x)
  q.setZero();
  q[1] = 0.3;
  EXPECT_GT(wrist(q).z(), 0.05);  // abduction: sideways (+z, lateral)
  q.setZero();
  q[3] = 1.2;
  q[2] = 0.5;
  EXPECT_LT(wrist(q).z(), -0.05);  // internal rotation with a flexed elbow: hand toward the belly
}

Matrix35 numericStationJacobian(const ExoSystem& sys, SimTK::State& s, const Vector5& q, int link,
                                const Vector3& p_L) {
  return test::centralDifferenceJacobian(
      sys, s, q, [&](const SimTK::State& st) { return sys.exo().findStationInGround(st, link, p_L); });
}

void checkJacobians(const ExoParams& params, std::uint64_t seed) {
  ExoSystem sys(params);
  SimTK::State s = sys.defaultState();
  Rng rng = makeRng(seed);
  for (int n = 0; n < 20; ++n) {
    const Vector5 q = randomQ(params, rng);
    for (const ExoFrameSpec& f : params.frames) {
      const Matrix35 Jnum = numericStationJacobian(sys, s, q, f.link, f.p_L);
      sys.exo().setQ(s, q);
      sys.system().realize(s, SimTK::Stage::Position);
      const Matrix35 J = sys.exo().calcStationJacobian(s, f.link, f.p_L);
      EXPECT_LT((J - Jnum).cwiseAbs().maxCoeff(), 1e-7) << f.name;
      // The spatial Jacobian's linear rows are the station Jacobian; its angular rows are the
      // joint axes in ground (column i = d R / d q_i R^T, as a vector).
      const Matrix65 JF = sys.exo().calcFrameJacobian(s, f.link, f.p_L);
      EXPECT_LT((JF.bottomRows<3>() - J).cwiseAbs().maxCoeff(), 1e-12) << f.name;
      const double h = 1e-6;
      for (int i = 0; i < kNumJoints; ++i) {
        Vector5 qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        sys.exo().setQ(s, qp);
        sys.system().realize(s, SimTK::Stage::Position);
        const Matrix3 Rp = test::toMatrix3(sys.exo().getLinkPose(s, f.link).R());
        sys.exo().setQ(s, qm);
        sys.system().realize(s, SimTK::Stage::Position);
        const Matrix3 Rm = test::toMatrix3(sys.exo().getLinkPose(s, f.link).R());
        const Matrix3 W = (Rp - Rm) / (2 * h) * (0.5 * (Rp + Rm)).transpose();  // skew(omega)
        const Vector3 w(W(2, 1), W(0, 2), W(1, 0));
        EXPECT_LT((JF.block<3, 1>(0, i) - w).cwiseAbs().maxCoeff(), 1e-7) << f.name << " col " << i;
      }
    }
  }
}

TEST(ExoKinematics, SeedDhJacobiansEqualCentralDifferences) {
  checkJacobians(makeExoParams(KinematicPreset::kSeedDh), 21);
}

TEST(ExoKinematics, AnatomicalJacobiansEqualCentralDifferences) {
  checkJacobians(makeExoParams(KinematicPreset::kAnatomical), 22);
}

TEST(ExoKinematics, SeedDhFactsOfDesignItem2Hold) {
  // q4 does not move the end effector; q0 moves the shoulder centre (frame 2 origin).
  const ExoParams params = makeExoParams(KinematicPreset::kSeedDh);
  ExoSystem sys(params);
  SimTK::State s = sys.defaultState();
  Rng rng = makeRng(5);
  const Vector5 q = randomQ(params, rng);
  sys.exo().setQ(s, q);
  sys.system().realize(s, SimTK::Stage::Position);
  const Matrix35 J = sys.exo().calcStationJacobian(s, 4, Vector3::Zero());
  EXPECT_LT(J.col(4).norm(), 1e-14);
  EXPECT_GT(sys.exo().calcStationJacobian(s, 1, Vector3::Zero()).col(0).norm(), 0.05);
}

}  // namespace
}  // namespace exo
