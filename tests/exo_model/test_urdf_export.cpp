// URDF export of the built-in exo (exo_model/urdf_export.h) against independent computations: the
// written file read back by readUrdfChain() against the preset's Simbody system (ExoBuilder) over
// a grid of link lengths and 200 random postures each, its mass properties, limits and friction
// against ExoParams, the shipped exos/anatomical.urdf against a fresh export, and the two
// hand-written shipped exos against Orocos KDL built from the same files (urdf_kdl_util.h).
// Tolerances: 1e-12 (absolute for poses and Jacobians, relative for mass properties); values that
// are printed and read back as text are compared exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "exo_model/urdf_export.h"
#include "exo_model/urdf_import.h"
#include "exo_test_util.h"
#include "urdf_kdl_util.h"

namespace exo {
namespace {

namespace fs = std::filesystem;

fs::path shippedExo(const std::string& name) { return fs::path(EXOZERO_SOURCE_DIR) / "exos" / name; }

/// The export of `p`, written to a temporary file and read back.
ExoChainDescription exportAndRead(const ExoParams& p, const std::string& tag) {
  const fs::path file = fs::temp_directory_path() / fmt::format("exozero_test_urdf_export_{}.urdf", tag);
  writeExoUrdf(file, p);
  ExoChainDescription d = readUrdfChain(file);
  fs::remove(file);
  return d;
}

/// Upper-arm x forearm lengths [m]: the preset's and the ends of what a scenario accepts.
const std::vector<std::pair<double, double>>& lengthGrid() {
  static const std::vector<std::pair<double, double>> grid = {
      {0.28, 0.26}, {0.15, 0.15}, {0.15, 0.40}, {0.45, 0.15}, {0.45, 0.40}, {0.31, 0.22}, {0.24, 0.29}};
  return grid;
}

double relativeError(const Matrix3& a, const Matrix3& b) { return (a - b).norm() / b.norm(); }

TEST(UrdfExport, ReadBackLinkPosesFrameOriginsAndJacobiansEqualThePresetsSimbodySystem) {
  double worstPose = 0, worstFrame = 0, worstJacobian = 0;
  for (const auto& [Lu, Lf] : lengthGrid()) {
    SCOPED_TRACE(fmt::format("upper arm {} m, forearm {} m", Lu, Lf));
    const ExoParams p = makeExoParams(KinematicPreset::kAnatomical, Lu, Lf);
    const ExoChainDescription d = exportAndRead(p, "poses");
    ASSERT_EQ(d.numJoints(), p.numJoints());
    const ExoSystem sys(p);
    SimTK::State s = sys.defaultState();
    Rng rng = makeRng(2626, static_cast<std::uint64_t>(1000 * Lu + Lf * 1e6));
    for (int sample = 0; sample < 200; ++sample) {
      const Vector5 q5 = test::randomQ(p, rng);
      const ExoVector q = q5;
      sys.exo().setQ(s, q5);
      sys.system().realize(s, SimTK::Stage::Position);
      PerExoJoint<ChainPose> X_RL;
      calcLinkPoses(d, q, X_RL);
      for (int i = 0; i < p.numJoints(); ++i) {
        const SimTK::Transform X_GB = sys.exo().getLinkPose(s, i);
        const ChainPose& X = X_RL[static_cast<std::size_t>(i)];
        worstPose = std::max({worstPose, (X.R - test::toMatrix3(X_GB.R())).cwiseAbs().maxCoeff(),
                              (X.p - toVector3(X_GB.p())).cwiseAbs().maxCoeff()});
      }
      for (const ExoFrameSpec& f : p.frames) {
        const std::optional<int> k = d.findFrame(f.name);
        ASSERT_TRUE(k.has_value()) << f.name;
        const ChainPose X_RF = calcFramePose(d, X_RL, *k);
        const Matrix3 R_GL = test::toMatrix3(sys.exo().getLinkPose(s, f.link).R());
        worstFrame = std::max({worstFrame, (X_RF.p - sys.exo().findFrameOrigin(s, f.name)).cwiseAbs().maxCoeff(),
                               (X_RF.R - R_GL).cwiseAbs().maxCoeff()});  // frames are parallel to their link
        const ExoJacobian J = calcFrameJacobian(d, q, *k);
        const ExoJacobian Js = sys.exo().calcFrameJacobian(s, f.link, f.p_L);
        worstJacobian = std::max(worstJacobian, (J - Js).cwiseAbs().maxCoeff());
      }
    }
  }
  std::printf("export -> import vs Simbody over %zu length pairs x 200 postures: largest difference link poses %.2e, "
              "frames %.2e, Jacobians %.2e\n",
              lengthGrid().size(), worstPose, worstFrame, worstJacobian);
  EXPECT_LT(worstPose, 1e-12);
  EXPECT_LT(worstFrame, 1e-12);
  EXPECT_LT(worstJacobian, 1e-12);
}

TEST(UrdfExport, ReadBackNamesMassPropertiesLimitsAndFrictionEqualTheParams) {
  double worstMass = 0;
  for (const auto& [Lu, Lf] : lengthGrid()) {
    SCOPED_TRACE(fmt::format("upper arm {} m, forearm {} m", Lu, Lf));
    const ExoParams p = makeExoParams(KinematicPreset::kAnatomical, Lu, Lf);
    const ExoChainDescription d = exportAndRead(p, "params");
    EXPECT_EQ(d.rootLink, "base");
    EXPECT_FALSE(d.root.inertia.has_value());  // the base is ground: no mass invented
    ASSERT_EQ(d.numJoints(), p.numJoints());
    for (int i = 0; i < p.numJoints(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const UrdfJoint& j = d.joints[ui];
      const ActuatorParams& a = p.actuators[ui];
      EXPECT_EQ(j.name, p.jointNames[ui]);
      EXPECT_EQ(d.links[ui].name, p.jointNames[ui] + "_link");
      EXPECT_EQ(j.type, UrdfJointType::kRevolute);
      ASSERT_TRUE(j.limit.has_value());
      EXPECT_EQ(j.limit->lower, p.limits[ui].lower);
      EXPECT_EQ(j.limit->upper, p.limits[ui].upper);
      EXPECT_EQ(j.limit->effort, a.torqueLimit);
      EXPECT_EQ(j.limit->velocity, 6.0);
      EXPECT_EQ(j.damping, a.viscous);
      EXPECT_EQ(j.friction, a.coulomb);
      // Snapped: exact unit axes and exact identity joint rotations.
      EXPECT_EQ(j.axis.cwiseAbs().sum(), 1.0) << j.axis.transpose();
      EXPECT_EQ(j.X_PJ.R, Matrix3::Identity());
      const LinkInertia& L = p.links[ui];
      ASSERT_TRUE(d.links[ui].inertia.has_value());
      const LinkInertia& R = *d.links[ui].inertia;
      worstMass = std::max({worstMass, std::abs(R.mass - L.mass) / L.mass, (R.com - L.com).norm() / L.com.norm(),
                            relativeError(R.inertiaCom, L.inertiaCom)});
      // The only parts without <inertial> are the massless frame links (in urdfdom's order).
      std::set<std::string> massless;
      for (const ExoFrameSpec& f : p.frames)
        if (f.link == i) massless.insert(f.name);
      EXPECT_EQ(std::set<std::string>(d.links[ui].withoutInertial.begin(), d.links[ui].withoutInertial.end()), massless)
          << j.name;
      EXPECT_EQ(d.links[ui].withoutInertial.size(), massless.size()) << j.name;
    }
    for (const ExoFrameSpec& f : p.frames) {
      const std::optional<int> k = d.findFrame(f.name);
      ASSERT_TRUE(k.has_value()) << f.name;
      const UrdfFrame& F = d.frames[static_cast<std::size_t>(*k)];
      EXPECT_EQ(F.link, f.link) << f.name;
      EXPECT_EQ(F.X_LF.p, f.p_L) << f.name;
      EXPECT_EQ(F.X_LF.R, Matrix3::Identity()) << f.name;
    }
  }
  std::printf("export -> import: largest relative difference of masses, COMs and inertias %.2e\n", worstMass);
  EXPECT_LT(worstMass, 1e-12);
}

TEST(UrdfExport, ShippedAnatomicalUrdfIsTheExportAtTheDefaultLengths) {
  // Regenerate with `exozero export-urdf --exo anatomical --out exos/anatomical.urdf`.
  EXPECT_EQ(readFile(shippedExo("anatomical.urdf")), formatExoUrdf(makeExoParams(KinematicPreset::kAnatomical)));
}

TEST(UrdfExport, JointOffsetsTurnTheOriginAboutTheAxisAndStillMatchSimbody) {
  // A calibrated plant (non-zero encoder offsets) writes non-identity origins with rpy angles.
  ExoParams p = makeExoParams(KinematicPreset::kAnatomical);
  p.jointOffset << 0.13, -0.07, 0.11, -0.05, 0.17;
  const ExoChainDescription d = exportAndRead(p, "offsets");
  const ExoSystem sys(p);
  SimTK::State s = sys.defaultState();
  Rng rng = makeRng(77);
  double worst = 0;
  for (int sample = 0; sample < 200; ++sample) {
    const Vector5 q5 = test::randomQ(p, rng);
    sys.exo().setQ(s, q5);
    sys.system().realize(s, SimTK::Stage::Position);
    PerExoJoint<ChainPose> X_RL;
    calcLinkPoses(d, ExoVector(q5), X_RL);
    for (int i = 0; i < p.numJoints(); ++i) {
      const SimTK::Transform X_GB = sys.exo().getLinkPose(s, i);
      worst = std::max({worst, (X_RL[static_cast<std::size_t>(i)].R - test::toMatrix3(X_GB.R())).cwiseAbs().maxCoeff(),
                        (X_RL[static_cast<std::size_t>(i)].p - toVector3(X_GB.p())).cwiseAbs().maxCoeff()});
    }
  }
  std::printf("export with joint offsets -> import vs Simbody over 200 postures: largest link pose difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(UrdfExport, SeedDhIsRefusedInOneLineBecauseItsLinkFramesAreOffTheirAxes) {
  try {
    formatExoUrdf(makeExoParams(KinematicPreset::kSeedDh));
    FAIL() << "seed-dh was exported";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find("preset seed-dh: link 0 (shoulder_flexion)'s frame is"), std::string::npos) << m;
    EXPECT_NE(m.find("off its joint axis"), std::string::npos) << m;
  }
}

// ---- the hand-written shipped exos ----

/// Distance between the lines through o_a along z_a and through o_b along z_b [m].
double axisDistance(const Vector3& oa, const Vector3& za, const Vector3& ob, const Vector3& zb) {
  const Vector3 n = za.cross(zb);
  return n.norm() > 1e-9 ? std::abs((ob - oa).dot(n.normalized())) : (ob - oa).cross(za).norm();
}

/// Joint axes (unit, root frame) and their origins at q: the child frame's origin is on the axis.
void calcAxes(const ExoChainDescription& d, const ExoVector& q, std::vector<Vector3>& o, std::vector<Vector3>& z) {
  PerExoJoint<ChainPose> X;
  calcLinkPoses(d, q, X);
  o.clear();
  z.clear();
  for (int i = 0; i < d.numJoints(); ++i) {
    o.push_back(X[static_cast<std::size_t>(i)].p);
    z.push_back(X[static_cast<std::size_t>(i)].R * d.joints[static_cast<std::size_t>(i)].axis);
  }
}

void expectEveryLinkHasPlausibleMass(const ExoChainDescription& d, double totalLo, double totalHi) {
  double total = 0;
  for (const UrdfLink& l : d.links) {
    ASSERT_TRUE(l.inertia.has_value()) << l.name;
    EXPECT_GT(l.inertia->mass, 0.05) << l.name;
    EXPECT_LT(l.inertia->mass, 3.0) << l.name;
    total += l.inertia->mass;
  }
  EXPECT_GT(total, totalLo);
  EXPECT_LT(total, totalHi);
}

TEST(UrdfExport, ShippedShoulderElbowExoHasFourJointsOffsetShoulderAxesAndCuffFramesAndMatchesKdl) {
  const fs::path file = shippedExo("shoulder_elbow_4dof.urdf");
  const ExoChainDescription d = readUrdfChain(file);
  ASSERT_EQ(d.numJoints(), 4);
  const std::vector<std::string> names = {"shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(d.joints[static_cast<std::size_t>(i)].name, names[static_cast<std::size_t>(i)]);
    EXPECT_EQ(d.joints[static_cast<std::size_t>(i)].type, UrdfJointType::kRevolute);
  }
  EXPECT_EQ(d.frames[static_cast<std::size_t>(*d.findFrame("upper_arm_cuff"))].link, 2);
  EXPECT_EQ(d.frames[static_cast<std::size_t>(*d.findFrame("forearm_cuff"))].link, 3);
  expectEveryLinkHasPlausibleMass(d, 4.0, 9.0);
  // Each pair of shoulder axes is 2-5 cm apart (no common point), near the shoulder centre.
  std::vector<Vector3> o, z;
  calcAxes(d, ExoVector::Zero(4), o, z);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT((o[static_cast<std::size_t>(a)] - o[static_cast<std::size_t>(a)].dot(z[static_cast<std::size_t>(a)]) *
                                                     z[static_cast<std::size_t>(a)])
                  .norm(),
              0.05)
        << "axis " << a << " passes within 5 cm of the shoulder centre";
    for (int b = a + 1; b < 3; ++b) {
      const double dist = axisDistance(o[static_cast<std::size_t>(a)], z[static_cast<std::size_t>(a)],
                                       o[static_cast<std::size_t>(b)], z[static_cast<std::size_t>(b)]);
      EXPECT_GE(dist, 0.02 - 1e-12) << "axes " << a << " and " << b;
      EXPECT_LE(dist, 0.05 + 1e-12) << "axes " << a << " and " << b;
    }
  }
  // At q = 0 the upper-arm and forearm links lie along the hanging arm (upper arm 0.28 m).
  PerExoJoint<ChainPose> X;
  calcLinkPoses(d, ExoVector::Zero(4), X);
  EXPECT_LT((X[2].p - Vector3::Zero()).norm(), 1e-12);
  EXPECT_LT((X[3].p - Vector3(0, -0.28, 0)).norm(), 1e-12);
  test::expectMatchesKdl(file, 200);
}

TEST(UrdfExport, ShippedSelfAligningExoIsTheAnatomicalShoulderAndElbowWithASlideAndRollAtTheForearmCuff) {
  const fs::path file = shippedExo("anatomical_self_aligning.urdf");
  const ExoChainDescription d = readUrdfChain(file);
  const ExoChainDescription a = readUrdfChain(shippedExo("anatomical.urdf"));
  ASSERT_EQ(d.numJoints(), 6);
  // The shoulder and elbow are exos/anatomical.urdf's, joint for joint and link for link.
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(a.joints[i].name);
    EXPECT_EQ(d.joints[i].name, a.joints[i].name);
    EXPECT_EQ(d.links[i].name, a.links[i].name);
    EXPECT_EQ(d.joints[i].type, UrdfJointType::kRevolute);
    EXPECT_EQ(d.joints[i].X_PJ.R, a.joints[i].X_PJ.R);
    EXPECT_EQ(d.joints[i].X_PJ.p, a.joints[i].X_PJ.p);
    EXPECT_EQ(d.joints[i].axis, a.joints[i].axis);
    EXPECT_EQ(d.joints[i].limit->lower, a.joints[i].limit->lower);
    EXPECT_EQ(d.joints[i].limit->upper, a.joints[i].limit->upper);
    EXPECT_EQ(d.joints[i].limit->effort, a.joints[i].limit->effort);
    EXPECT_EQ(d.joints[i].damping, a.joints[i].damping);
    EXPECT_EQ(d.joints[i].friction, a.joints[i].friction);
    EXPECT_EQ(d.links[i].inertia->mass, a.links[i].inertia->mass);
    EXPECT_EQ(d.links[i].inertia->com, a.links[i].inertia->com);
    EXPECT_EQ(d.links[i].inertia->inertiaCom, a.links[i].inertia->inertiaCom);
  }
  const UrdfJoint& slide = d.joints[4];
  const UrdfJoint& roll = d.joints[5];
  EXPECT_EQ(slide.name, "forearm_cuff_slide");
  EXPECT_EQ(slide.type, UrdfJointType::kPrismatic);
  EXPECT_EQ(slide.axis, Vector3::UnitY());  // along the forearm
  EXPECT_EQ(slide.limit->lower, -0.03);
  EXPECT_EQ(slide.limit->upper, 0.03);
  EXPECT_EQ(roll.name, "forearm_cuff_roll");
  EXPECT_EQ(roll.type, UrdfJointType::kRevolute);
  EXPECT_EQ(roll.axis, Vector3::UnitY());  // about the forearm
  EXPECT_NEAR(roll.limit->upper, 80 * M_PI / 180, 0.01);
  EXPECT_NEAR(roll.limit->lower, -80 * M_PI / 180, 0.01);
  EXPECT_EQ(d.frames[static_cast<std::size_t>(*d.findFrame("upper_arm_cuff"))].link, 2);
  EXPECT_EQ(d.frames[static_cast<std::size_t>(*d.findFrame("forearm_cuff"))].link, 5);
  expectEveryLinkHasPlausibleMass(d, 5.0, 9.0);
  // The slide and roll axes are the forearm's axis: at any elbow angle, q = 0 of the cuff joints
  // puts the cuff on the forearm axis 0.16 m below the elbow, and the roll does not move it.
  ExoVector q = ExoVector::Zero(6);
  q[3] = 1.1;
  q[5] = 0.6;
  PerExoJoint<ChainPose> X;
  calcLinkPoses(d, q, X);
  const ChainPose cuff = calcFramePose(d, X, *d.findFrame("forearm_cuff"));
  EXPECT_LT((cuff.p - (X[3].p + X[3].R * Vector3(0, -0.16, 0))).norm(), 1e-12);
  test::expectMatchesKdl(file, 200);
}

}  // namespace
}  // namespace exo
