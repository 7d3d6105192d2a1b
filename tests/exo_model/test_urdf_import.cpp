// URDF import (exo_model/urdf_import.h) against independent computations: Orocos KDL built from
// urdfdom's model of the same file (FK, Jacobians, rigid-body inertia sums), a hand-merged copy of
// a chain with fixed joints, finite differences of FK, and a corpus of bad files whose one-line
// messages are checked. Tolerances: 1e-12 for exact computations, 1e-7 for central differences
// (h = 1e-6, truncation ~h^2).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"
#include "exo_model/urdf_import.h"
#include "urdf_kdl_util.h"

namespace exo {
namespace {

namespace fs = std::filesystem;

fs::path urdfFile(const std::string& name) { return fs::path(EXOZERO_URDF_TEST_DIR) / name; }

using test::expectMatchesKdl;
using test::KdlModel;
using test::makeKdl;
using test::randomQ;
using test::toEigen;
using test::toKdl;

TEST(UrdfImport, ForwardKinematicsAndJacobiansOfNonIntersectingShoulderAxesMatchKdl) {
  expectMatchesKdl(urdfFile("shoulder_elbow_4dof.urdf"), 50);
}
TEST(UrdfImport, ForwardKinematicsAndJacobiansOfPassivePrismaticAndRevoluteCuffMatchKdl) {
  expectMatchesKdl(urdfFile("self_aligning_cuff.urdf"), 50);
}
TEST(UrdfImport, ForwardKinematicsAndJacobiansThroughMergedFixedJointsMatchKdl) {
  expectMatchesKdl(urdfFile("fixed_in_chain.urdf"), 50);
}

/// The three shoulder axes of the 4-DOF exo do not meet at one point (what the file claims):
/// the distance between each pair of axis lines is > 1 mm at q = 0.
TEST(UrdfImport, ShoulderAxesOfTheFourDofExoDoNotIntersect) {
  const ExoChainDescription d = readUrdfChain(urdfFile("shoulder_elbow_4dof.urdf"));
  ASSERT_EQ(d.numJoints(), 4);
  const ExoVector q = ExoVector::Zero(4);
  std::array<Vector3, 3> o, z;
  for (int c = 0; c < 3; ++c) {
    const ExoJacobian J = calcFrameJacobian(d, q, *d.findFrame(d.links[2].name));
    z[c] = J.col(c).head<3>();
    PerExoJoint<ChainPose> X;
    calcLinkPoses(d, q, X);
    o[c] = X[static_cast<std::size_t>(c)].p;  // the child frame's origin is on the axis
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      const Vector3 n = z[a].cross(z[b]);
      const double dist = n.norm() > 1e-9 ? std::abs((o[b] - o[a]).dot(n.normalized()))
                                          : (o[b] - o[a]).cross(z[a]).norm();
      EXPECT_GT(dist, 1e-3) << "axes " << a << " and " << b;
    }
}

TEST(UrdfImport, ReadsJointTypesLimitsDynamicsAndNormalisesAxes) {
  const ExoChainDescription a = readUrdfChain(urdfFile("shoulder_elbow_4dof.urdf"));
  EXPECT_EQ(a.rootLink, "back_plate");
  const UrdfJoint& abd = a.joints[1];
  EXPECT_EQ(abd.name, "shoulder_abduction");
  EXPECT_LT((abd.axis - Vector3(1, 0, 0.2).normalized()).norm(), 1e-15);
  ASSERT_TRUE(a.joints[0].limit.has_value());
  EXPECT_EQ(a.joints[0].limit->lower, -1.2);
  EXPECT_EQ(a.joints[0].limit->upper, 2.5);
  EXPECT_EQ(a.joints[0].limit->effort, 40);
  EXPECT_EQ(a.joints[0].limit->velocity, 3);
  EXPECT_EQ(a.joints[0].damping, 0.3);
  EXPECT_EQ(a.joints[0].friction, 0.8);

  const ExoChainDescription c = readUrdfChain(urdfFile("self_aligning_cuff.urdf"));
  ASSERT_EQ(c.numJoints(), 4);
  EXPECT_EQ(c.joints[2].type, UrdfJointType::kPrismatic);
  EXPECT_EQ(c.joints[3].type, UrdfJointType::kContinuous);
  EXPECT_FALSE(c.joints[3].limit.has_value());
  EXPECT_EQ(c.joints[2].damping, 5);
  EXPECT_EQ(c.joints[2].limit->lower, -0.03);
  // The root has no <inertial>: recorded as none, not invented.
  EXPECT_FALSE(c.root.inertia.has_value());
  EXPECT_EQ(c.root.withoutInertial, std::vector<std::string>{"base"});
  // package://urdf/... resolves against the folder named "urdf" above the file (its own).
  ASSERT_EQ(c.links[3].meshes.size(), 1u);
  EXPECT_EQ(c.links[3].meshes[0].path, (urdfFile("meshes") / "cuff_shell.stl").lexically_normal());
  EXPECT_TRUE(c.links[3].meshes[0].exists);
  EXPECT_EQ(c.links[3].meshes[0].scale, Vector3(0.001, 0.001, 0.001));
}

TEST(UrdfImport, PrismaticJointTranslatesItsChildAlongTheAxis) {
  const ExoChainDescription c = readUrdfChain(urdfFile("self_aligning_cuff.urdf"));
  ExoVector q = ExoVector::Zero(4);
  PerExoJoint<ChainPose> X0, X1;
  calcLinkPoses(c, q, X0);
  q[2] = 0.02;
  calcLinkPoses(c, q, X1);
  const Vector3 axis_R = X0[1].R * c.joints[2].X_PJ.R * c.joints[2].axis;
  EXPECT_LT((X1[2].p - X0[2].p - 0.02 * axis_R).norm(), 1e-15);
  EXPECT_LT((X1[2].R - X0[2].R).norm(), 1e-15);
}

// ---- (b) merged fixed joints against the same chain merged by hand ----

TEST(UrdfImport, MergedFixedJointsEqualTheChainWrittenWithoutThem) {
  const ExoChainDescription m = readUrdfChain(urdfFile("fixed_in_chain.urdf"));
  const ExoChainDescription h = readUrdfChain(urdfFile("fixed_in_chain_merged.urdf"));
  ASSERT_EQ(m.numJoints(), 2);
  ASSERT_EQ(h.numJoints(), 2);
  for (int i = 0; i < 2; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    EXPECT_EQ(m.joints[ui].name, h.joints[ui].name);
    EXPECT_LT((m.joints[ui].X_PJ.R - h.joints[ui].X_PJ.R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((m.joints[ui].X_PJ.p - h.joints[ui].X_PJ.p).cwiseAbs().maxCoeff(), 1e-12);
    ASSERT_TRUE(m.links[ui].inertia && h.links[ui].inertia);
    EXPECT_NEAR(m.links[ui].inertia->mass, h.links[ui].inertia->mass, 1e-12);
    EXPECT_LT((m.links[ui].inertia->com - h.links[ui].inertia->com).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((m.links[ui].inertia->inertiaCom - h.links[ui].inertia->inertiaCom).cwiseAbs().maxCoeff(), 1e-12)
        << m.links[ui].inertia->inertiaCom << "\nby hand\n" << h.links[ui].inertia->inertiaCom;
  }
  std::mt19937 rng(7);
  for (int s = 0; s < 50; ++s) {
    const ExoVector q = randomQ(m, rng);
    PerExoJoint<ChainPose> Xm, Xh;
    calcLinkPoses(m, q, Xm);
    calcLinkPoses(h, q, Xh);
    for (const char* name : {"world", "upper", "lower"}) {
      const ChainPose a = calcFramePose(m, Xm, *m.findFrame(name)), b = calcFramePose(h, Xh, *h.findFrame(name));
      EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), 1e-12) << name;
      EXPECT_LT((a.p - b.p).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
  // Merged links stay named frames on their movable link; the sensor has no <inertial>.
  const UrdfFrame& cuff = m.frames[static_cast<std::size_t>(*m.findFrame("upper_cuff"))];
  EXPECT_EQ(cuff.link, 0);
  EXPECT_LT((cuff.X_LF.p - Vector3(0, 0, 0.2)).norm(), 1e-15);
  EXPECT_EQ(m.frames[static_cast<std::size_t>(*m.findFrame("handle"))].link, 1);
  EXPECT_EQ(m.frames[static_cast<std::size_t>(*m.findFrame("base"))].link, UrdfFrame::kRoot);
  EXPECT_EQ(m.links[0].withoutInertial, std::vector<std::string>{"sensor"});
  ASSERT_EQ(m.links[0].meshes.size(), 1u);
  EXPECT_EQ(m.links[0].meshes[0].path, urdfFile("meshes/sensor.stl").lexically_normal());
  EXPECT_FALSE(m.links[0].meshes[0].exists);
  ASSERT_TRUE(m.root.inertia.has_value());  // base merged into the world link
  EXPECT_EQ(m.root.inertia->mass, 3);
}

/// Each movable link's merged mass properties against KDL's own sum of rigid-body inertias of the
/// links merged into it, moved by KDL's FK (an independent parallel-axis computation).
void expectMergedInertiaMatchesKdl(const std::string& name) {
  SCOPED_TRACE(name);
  const ExoChainDescription d = readUrdfChain(urdfFile(name));
  const KdlModel kdl = makeKdl(urdfFile(name));
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdfFile(name).string());
  auto poseAtZero = [&](const std::string& link) {
    KDL::Chain chain;
    EXPECT_TRUE(kdl.tree.getChain(kdl.root, link, chain));
    KDL::Frame F;
    KDL::ChainFkSolverPos_recursive(chain).JntToCart(KDL::JntArray(chain.getNrOfJoints()), F);
    return F;
  };
  for (int i = 0; i < d.numJoints(); ++i) {
    const std::string& body = d.links[static_cast<std::size_t>(i)].name;
    const KDL::Frame X_RB = poseAtZero(body);
    KDL::RigidBodyInertia sum = KDL::RigidBodyInertia::Zero();
    for (const UrdfFrame& f : d.frames)
      if (f.link == i) sum = sum + (X_RB.Inverse() * poseAtZero(f.name)) * toKdl(model->getLink(f.name)->inertial);
    const LinkInertia& L = *d.links[static_cast<std::size_t>(i)].inertia;
    EXPECT_NEAR(L.mass, sum.getMass(), 1e-12);
    EXPECT_LT((L.com - toEigen(sum.getCOG())).cwiseAbs().maxCoeff(), 1e-12);
    // KDL keeps the inertia about the link origin.
    const Matrix3 I_origin = L.inertiaCom + L.mass * (L.com.squaredNorm() * Matrix3::Identity() - L.com * L.com.transpose());
    const KDL::RotationalInertia Ik = sum.getRotationalInertia();
    Matrix3 Ike;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Ike(r, c) = Ik.data[3 * r + c];
    EXPECT_LT((I_origin - Ike).cwiseAbs().maxCoeff(), 1e-12) << body;
  }
}

TEST(UrdfImport, MergedMassPropertiesEqualKdlRigidBodyInertiaSums) {
  expectMergedInertiaMatchesKdl("fixed_in_chain.urdf");
  expectMergedInertiaMatchesKdl("shoulder_elbow_4dof.urdf");  // inertial rpy rotates the inertia
  expectMergedInertiaMatchesKdl("self_aligning_cuff.urdf");
}

// ---- (c) the Jacobian against finite differences of FK ----

TEST(UrdfImport, FrameJacobianEqualsCentralDifferencesOfForwardKinematics) {
  for (const char* name : {"shoulder_elbow_4dof.urdf", "self_aligning_cuff.urdf", "fixed_in_chain.urdf"}) {
    SCOPED_TRACE(name);
    const ExoChainDescription d = readUrdfChain(urdfFile(name));
    std::mt19937 rng(11);
    const double h = 1e-6;
    for (int s = 0; s < 10; ++s) {
      const ExoVector q = randomQ(d, rng);
      for (std::size_t f = 0; f < d.frames.size(); ++f) {
        const ExoJacobian J = calcFrameJacobian(d, q, static_cast<int>(f));
        for (int c = 0; c < d.numJoints(); ++c) {
          ExoVector qp = q, qm = q;
          qp[c] += h, qm[c] -= h;
          PerExoJoint<ChainPose> Xp, Xm;
          calcLinkPoses(d, qp, Xp);
          calcLinkPoses(d, qm, Xm);
          const ChainPose Fp = calcFramePose(d, Xp, static_cast<int>(f)), Fm = calcFramePose(d, Xm, static_cast<int>(f));
          const Eigen::AngleAxisd dR(Fp.R * Fm.R.transpose());
          const Vector3 omega = dR.angle() * dR.axis() / (2 * h);
          const Vector3 v = (Fp.p - Fm.p) / (2 * h);
          EXPECT_LT((J.col(c).head<3>() - omega).norm(), 1e-7) << d.frames[f].name << " joint " << c;
          EXPECT_LT((J.col(c).tail<3>() - v).norm(), 1e-7) << d.frames[f].name << " joint " << c;
        }
      }
    }
  }
}

// ---- (d) bad URDFs: one line each, naming the file, the line, the element and the expectation ----

/// Writes `text` to a temporary file; the line holding "<!--HERE-->" is the expected line.
struct BadUrdf {
  fs::path file;
  int line{0};
};
BadUrdf writeBad(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "exozero_test_urdf_bad";
  fs::create_directories(dir);
  BadUrdf b{dir / (name + ".urdf"), 0};
  std::ofstream(b.file) << text;
  std::istringstream in(text);
  std::string l;
  for (int n = 1; std::getline(in, l); ++n)
    if (l.find("<!--HERE-->") != std::string::npos) b.line = n;
  return b;
}

std::string messageOf(const fs::path& file, const UrdfChainOptions& opt = {}) {
  try {
    readUrdfChain(file, opt);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string link(const std::string& name) {
  return fmt::format("<link name=\"{}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" "
                     "izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n",
                     name);
}
std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "revolute", const std::string& extra = "", const std::string& mark = "") {
  return fmt::format(
      "<joint name=\"{}\" type=\"{}\">{}\n  <parent link=\"{}\"/><child link=\"{}\"/>\n  <axis xyz=\"0 0 1\"/>\n"
      "  <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>{}\n</joint>\n",
      name, type, mark, parent, child, extra);
}
std::string robot(const std::string& body) { return "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n" + body + "</robot>\n"; }

struct BadCase {
  BadCase(std::string n, std::string t, std::string e, std::string x, UrdfChainOptions o = {})
      : name(std::move(n)), text(std::move(t)), element(std::move(e)), expectation(std::move(x)), opt(std::move(o)) {}
  std::string name, text, element, expectation;
  UrdfChainOptions opt;
};

TEST(UrdfImport, EachBadUrdfIsRefusedWithOneLineNamingFileLineElementAndExpectation) {
  std::vector<BadCase> cases = {
      {"floating", robot(link("a") + link("b") + "<joint name=\"free\" type=\"floating\"> <!--HERE-->\n"
                             "<parent link=\"a\"/><child link=\"b\"/></joint>\n"),
       "joint 'free'", "expected revolute, continuous, prismatic or fixed"},
      {"planar", robot(link("a") + link("b") + "<joint name=\"slide\" type=\"planar\"> <!--HERE-->\n"
                           "<parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/></joint>\n"),
       "joint 'slide'", "expected revolute, continuous, prismatic or fixed"},
      {"mimic", robot(link("a") + link("b") + link("c") + joint("j1", "a", "b") +
                      joint("j2", "b", "c", "revolute", "\n  <mimic joint=\"j1\" multiplier=\"2\"/> <!--HERE-->")),
       "joint 'j2'", "expected independent joints"},
      {"closed_loop", robot(link("a") + link("b") + link("c") + joint("j1", "a", "b") + joint("j2", "b", "c") +
                            "<joint name=\"j3\" type=\"revolute\"> <!--HERE-->\n<parent link=\"a\"/><child "
                            "link=\"c\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
                            "velocity=\"1\"/></joint>\n"),
       "joint 'j3'", "closed loop"},
      {"unknown_parent", robot(link("a") + link("b") +
                               "<joint name=\"j1\" type=\"revolute\"> <!--HERE-->\n<parent link=\"nowhere\"/><child "
                               "link=\"b\"/></joint>\n"),
       "joint 'j1'", "expected its parent link 'nowhere' to be a <link> of the file"},
      {"zero_mass", robot(link("a") + "<link name=\"b\"><inertial>\n<mass value=\"0\"/> <!--HERE-->\n<inertia "
                                      "ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n" +
                          joint("j1", "a", "b")),
       "link 'b'", "<mass value> must be > 0 kg, got 0"},
      {"negative_mass", robot(link("a") + "<link name=\"b\"><inertial>\n<mass value=\"-2\"/> <!--HERE-->\n<inertia "
                                          "ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n" +
                              joint("j1", "a", "b")),
       "link 'b'", "<mass value> must be > 0 kg, got -2"},
      {"not_positive_definite", robot(link("a") + "<link name=\"b\"><inertial><mass value=\"1\"/>\n<inertia "
                                                  "ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"2\" ixz=\"0\" iyz=\"0\"/> <!--HERE-->\n"
                                                  "</inertial></link>\n" + joint("j1", "a", "b")),
       "link 'b'", "<inertia> must be positive definite"},
      {"triangle_inequality", robot(link("a") + "<link name=\"b\"><inertial><mass value=\"1\"/>\n<inertia "
                                                "ixx=\"1\" iyy=\"1\" izz=\"3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/> <!--HERE-->\n"
                                                "</inertial></link>\n" + joint("j1", "a", "b")),
       "link 'b'", "<inertia> must satisfy the triangle inequality"},
      {"zero_axis", robot(link("a") + link("b") + "<joint name=\"j1\" type=\"revolute\">\n<parent link=\"a\"/><child "
                                                  "link=\"b\"/>\n<axis xyz=\"0 0 0\"/> <!--HERE-->\n<limit lower=\"-1\" "
                                                  "upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n"),
       "joint 'j1'", "<axis xyz> must be a non-zero direction"},
      {"lower_above_upper", robot(link("a") + link("b") + "<joint name=\"j1\" type=\"prismatic\">\n<parent "
                                                          "link=\"a\"/><child link=\"b\"/><axis xyz=\"1 0 0\"/>\n"
                                                          "<limit lower=\"0.2\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/> "
                                                          "<!--HERE-->\n</joint>\n"),
       "joint 'j1'", "<limit> must have lower <= upper, got lower 0.2 upper 0.1"},
      {"branched_without_tip", robot(link("a") + "<link name=\"b\"> <!--HERE-->\n</link>\n" + link("c") + link("d") +
                                     joint("j0", "a", "b") + joint("j1", "b", "c") + joint("j2", "b", "d")),
       "link 'b'", "expected an unbranched chain: name its last link with `tip` (leaves: c, d)"},
      {"branch_off_the_tip_chain", robot(link("a") + link("b") + link("c") + link("d") + joint("j0", "a", "b") +
                                         joint("j1", "b", "c") +
                                         "<joint name=\"j2\" type=\"revolute\"> <!--HERE-->\n<parent link=\"b\"/><child "
                                         "link=\"d\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
                                         "velocity=\"1\"/></joint>\n"),
       "joint 'j2'", "a movable joint off the chain (below link 'b'); expected a serial chain: list link 'd' in `ignore`",
       UrdfChainOptions{"c", {}}},
      {"no_movable_joint", robot("<link name=\"a\"> <!--HERE-->\n</link>\n" + link("b") +
                                 "<joint name=\"f\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"),
       "link 'a'", "expected 1 to 8 movable joints on the chain from 'a' to it, got 0"},
      {"xml_syntax", "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n<link name=\"a\"> <!--HERE-->\n</robot>\n", "XML",
       "expected well-formed XML, tinyxml2 stops with XML_ERROR_MISMATCHED_ELEMENT"},
  };
  {  // nine movable joints
    std::string body = link("l0");
    for (int i = 1; i <= 9; ++i) {
      body += link(fmt::format("l{}", i));  // fmt, not "l" + to_string: GCC 12's false -Wrestrict
      body += joint(fmt::format("j{}", i), fmt::format("l{}", i - 1), fmt::format("l{}", i), "revolute", "",
                    i == 9 ? " <!--HERE-->" : "");
    }
    cases.push_back({"nine_joints", robot(body), "joint 'j9'", "expected at most 8 movable joints on the chain"});
  }
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const BadUrdf b = writeBad(c.name, c.text);
    ASSERT_GT(b.line, 0) << "the case marks its line";
    const std::string msg = messageOf(b.file, c.opt);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(fmt::format("{}:{}: {}", b.file.string(), b.line, c.element), 0), 0u) << msg;
    EXPECT_NE(msg.find(c.expectation), std::string::npos) << msg;
  }
  // What urdfdom itself refuses (a revolute joint without <limit>) comes through as one line with
  // urdfdom's reason (no line number: urdfdom does not know it).
  const BadUrdf noLimit = writeBad("revolute_without_limit",
                                   robot(link("a") + link("b") + "<joint name=\"j1\" type=\"revolute\"> <!--HERE-->\n"
                                         "<parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/></joint>\n"));
  const std::string noLimitMsg = messageOf(noLimit.file);
  EXPECT_EQ(noLimitMsg.rfind(noLimit.file.string() + ": robot 'bad': urdfdom refused the file: ", 0), 0u) << noLimitMsg;
  EXPECT_NE(noLimitMsg.find("j1"), std::string::npos) << noLimitMsg;
  EXPECT_EQ(noLimitMsg.find('\n'), std::string::npos) << noLimitMsg;
  // The branch is accepted when ignored, and its mass is dropped.
  const BadUrdf branch = writeBad("branch_off_the_tip_chain", cases[12].text);
  const ExoChainDescription d = readUrdfChain(branch.file, UrdfChainOptions{"c", {"d"}});
  EXPECT_EQ(d.numJoints(), 2);
  EXPECT_FALSE(d.findFrame("d").has_value());
  // Options naming what is not there are refused too (no line: they are not in the file).
  EXPECT_NE(messageOf(branch.file, UrdfChainOptions{"zz", {}}).find(": tip 'zz': expected the name of a <link>"),
            std::string::npos);
  EXPECT_NE(messageOf(branch.file, UrdfChainOptions{"c", {"zz"}}).find(": ignore 'zz': expected the name of a <link>"),
            std::string::npos);
  EXPECT_NE(messageOf(branch.file, UrdfChainOptions{"c", {"b"}}).find("link 'b': listed in `ignore` but on the chain"),
            std::string::npos);
}

}  // namespace
}  // namespace exo
