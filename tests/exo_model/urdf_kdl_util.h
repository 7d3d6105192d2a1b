#pragma once
// Orocos KDL built from urdfdom's model of a URDF file: the independent computation the URDF tests
// (test_urdf_import.cpp, test_urdf_export.cpp) compare readUrdfChain()'s FK and Jacobians with.
// The conversion is the one kdl_parser does, written here to keep it in view.
#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "exo_model/urdf_import.h"

namespace exo::test {

namespace fs = std::filesystem;

inline KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

inline KDL::Joint toKdl(const urdf::Joint& j) {
  const KDL::Frame X_PJ = toKdl(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return KDL::Joint(j.name, X_PJ.p, X_PJ.M * axis, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC: return KDL::Joint(j.name, X_PJ.p, X_PJ.M * axis, KDL::Joint::TransAxis);
    default: return KDL::Joint(j.name, KDL::Joint::Fixed);
  }
}

inline KDL::RigidBodyInertia toKdl(const urdf::InertialSharedPtr& in) {
  if (!in) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame X = toKdl(in->origin);
  const KDL::RotationalInertia I(in->ixx, in->iyy, in->izz, in->ixy, in->ixz, in->iyz);
  const KDL::RotationalInertia I_rot = (X.M * KDL::RigidBodyInertia(0, KDL::Vector::Zero(), I)).getRotationalInertia();
  return KDL::RigidBodyInertia(in->mass, X.p, I_rot);
}

inline void addChildren(const urdf::Link& L, KDL::Tree& tree) {
  for (const urdf::LinkSharedPtr& c : L.child_links) {
    const urdf::Joint& j = *c->parent_joint;
    ASSERT_TRUE(tree.addSegment(KDL::Segment(c->name, toKdl(j), toKdl(j.parent_to_joint_origin_transform),
                                             toKdl(c->inertial)),
                                L.name));
    addChildren(*c, tree);
  }
}

struct KdlModel {
  KDL::Tree tree;
  std::string root;
};

inline KdlModel makeKdl(const fs::path& file) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(file.string());
  EXPECT_TRUE(model != nullptr);
  KdlModel k{KDL::Tree(model->getRoot()->name), model->getRoot()->name};
  addChildren(*model->getRoot(), k.tree);
  return k;
}

inline Eigen::Matrix3d toEigen(const KDL::Rotation& R) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = R(r, c);
  return M;
}
inline Eigen::Vector3d toEigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

inline ExoVector randomQ(const ExoChainDescription& d, std::mt19937& rng) {
  ExoVector q(d.numJoints());
  for (int i = 0; i < d.numJoints(); ++i) {
    const UrdfJoint& J = d.joints[static_cast<std::size_t>(i)];
    const double lo = J.limit ? J.limit->lower : -M_PI, hi = J.limit ? J.limit->upper : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

/// FK of every named frame and its Jacobian against KDL's chain from the root to that link.
inline void expectMatchesKdl(const fs::path& file, int samples) {
  SCOPED_TRACE(file.string());
  const ExoChainDescription d = readUrdfChain(file);
  const KdlModel kdl = makeKdl(file);
  std::mt19937 rng(2604);
  for (int s = 0; s < samples; ++s) {
    const ExoVector q = randomQ(d, rng);
    PerExoJoint<ChainPose> X_RL;
    calcLinkPoses(d, q, X_RL);
    for (std::size_t f = 0; f < d.frames.size(); ++f) {
      SCOPED_TRACE(d.frames[f].name);
      KDL::Chain chain;
      ASSERT_TRUE(kdl.tree.getChain(kdl.root, d.frames[f].name, chain));
      KDL::JntArray qk(chain.getNrOfJoints());
      std::vector<int> column;  // our joint index of each KDL joint
      for (unsigned k = 0; k < chain.getNrOfSegments(); ++k) {
        const KDL::Joint& j = chain.getSegment(k).getJoint();
        if (j.getType() == KDL::Joint::Fixed) continue;
        const std::optional<int> i = d.findJoint(j.getName());
        ASSERT_TRUE(i.has_value());
        qk(static_cast<unsigned>(column.size())) = q[*i];
        column.push_back(*i);
      }
      KDL::Frame F;
      ASSERT_GE(KDL::ChainFkSolverPos_recursive(chain).JntToCart(qk, F), 0);
      const ChainPose X_RF = calcFramePose(d, X_RL, static_cast<int>(f));
      EXPECT_LT((X_RF.R - toEigen(F.M)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((X_RF.p - toEigen(F.p)).cwiseAbs().maxCoeff(), 1e-12);

      const ExoJacobian J = calcFrameJacobian(d, q, static_cast<int>(f));
      ExoJacobian Jk = ExoJacobian::Zero(6, d.numJoints());
      if (!column.empty()) {
        KDL::Jacobian jac(chain.getNrOfJoints());
        ASSERT_GE(KDL::ChainJntToJacSolver(chain).JntToJac(qk, jac), 0);
        for (std::size_t c = 0; c < column.size(); ++c)
          for (int r = 0; r < 3; ++r) {
            Jk(r, column[c]) = jac(static_cast<unsigned>(r + 3), static_cast<unsigned>(c));  // KDL: [v; omega]
            Jk(r + 3, column[c]) = jac(static_cast<unsigned>(r), static_cast<unsigned>(c));
          }
      }
      EXPECT_LT((J - Jk).cwiseAbs().maxCoeff(), 1e-12) << "ours\n" << J << "\nKDL\n" << Jk;
    }
  }
}

}  // namespace exo::test
