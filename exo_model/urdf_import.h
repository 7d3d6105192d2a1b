#pragma once
/// Reading a serial exo chain from a URDF file (issue 26, item 1; docs/urdf.md); what the world
/// runs is built from it by exo_model/urdf_exo.h. The parser (urdfdom) and the line numbers of errors (tinyxml2 on the
/// same text) stay inside urdf_import.cpp; this header exposes plain data.
///
/// Frames (URDF convention, R = the URDF root link's frame):
///   X_PJ  the joint frame J in its parent movable link P (the root for joint 0): the joint's
///         <origin>, composed with the poses of the fixed joints merged between them;
///   X_PC(q) = X_PJ * M(q), M a rotation by q about `axis` (revolute, continuous) or a
///         translation by q along it (prismatic); the child link frame C is the URDF link frame.
/// Fixed joints are merged into their parent link: the merged link's mass properties are added
/// to it exactly (parallel-axis theorem, frames composed) and its name stays a named frame on it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/serial_chain.h"
#include "core/types.h"
#include "exo_model/exo_params.h"

namespace exo {

/// What to read from a URDF.
struct UrdfChainOptions {
  /// The chain's last link (a URDF link name). Absent: the tree must be one unbranched chain
  /// (fixed-only sub-trees are merged and do not count as branches).
  std::optional<std::string> tip;
  /// Links off the chain whose whole sub-tree is dropped (mass included). Any other sub-tree off
  /// the chain with a movable joint is refused.
  std::vector<std::string> ignore;
};

enum class UrdfJointType { kRevolute, kContinuous, kPrismatic };
const char* toString(UrdfJointType type);

/// A `<limit>` element of a revolute or prismatic joint (continuous joints have none).
struct UrdfJointLimit {
  double lower{0};     ///< [rad] or [m]
  double upper{0};     ///< [rad] or [m]
  double effort{0};    ///< [N·m] or [N]
  double velocity{0};  ///< [rad/s] or [m/s]
};

/// One movable joint of the chain; joint i carries movable link i and hangs from link i-1 (the
/// root for i = 0).
struct UrdfJoint {
  std::string name;
  UrdfJointType type{UrdfJointType::kRevolute};
  ChainPose X_PJ;                                  ///< joint frame in the parent movable link
  Vector3 axis{Vector3::UnitZ()};                  ///< unit axis in J
  std::optional<UrdfJointLimit> limit;             ///< none for continuous joints
  double damping{0};                               ///< <dynamics damping> [N·m·s/rad] or [N·s/m]
  double friction{0};                              ///< <dynamics friction> [N·m] or [N]
};

/// A `<visual>` or `<collision>` mesh of a link (or of a link merged into it), not loaded.
struct UrdfMesh {
  enum class Kind { kVisual, kCollision };
  Kind kind{Kind::kVisual};
  std::string link;                  ///< the URDF link that declares it (a merged one possibly)
  std::string uri;                   ///< the filename attribute as written
  std::filesystem::path path;        ///< resolved (docs/urdf.md "Meshes")
  bool exists{false};                ///< whether `path` names an existing file
  Vector3 scale{Vector3::Ones()};
  ChainPose X_LM;                    ///< mesh frame in the movable link (or the root)
};

/// One movable link, with every fixed-joint descendant merged into it.
struct UrdfLink {
  std::string name;
  /// Mass properties in the link frame (COM, inertia about the COM in link axes) of the parts
  /// that have an <inertial>; none when no part has one (the caller decides; no mass is invented).
  std::optional<LinkInertia> inertia;
  /// The link and the merged links that declare no <inertial>, in the order they were met.
  std::vector<std::string> withoutInertial;
  std::vector<UrdfMesh> meshes;
};

/// A named frame: every URDF link on the chain (movable, merged or the root).
struct UrdfFrame {
  static constexpr int kRoot = -1;
  std::string name;
  int link{kRoot};  ///< movable link index, or kRoot for the root link and links merged into it
  ChainPose X_LF;   ///< the frame in that link (identity for a movable link itself)
};

/// The serial chain read from a URDF: data only, validated once by readUrdfChain().
struct ExoChainDescription {
  std::filesystem::path file;
  std::string robotName;
  std::string rootLink;
  std::vector<UrdfJoint> joints;  ///< 1..kMaxExoJoints, root to tip
  std::vector<UrdfLink> links;    ///< links[i] is carried by joints[i]
  UrdfLink root;                  ///< the root link with what is merged into it (fixed to the base)
  std::vector<UrdfFrame> frames;  ///< every link of the chain, in the order they were met

  int numJoints() const { return static_cast<int>(joints.size()); }
  std::optional<int> findJoint(const std::string& name) const;  ///< index into joints
  std::optional<int> findFrame(const std::string& name) const;  ///< index into frames
};

/// Reads the chain from the URDF root to opt.tip. Throws exo::Error with one line
/// "FILE:LINE: <element> 'NAME': what was expected" (LINE where tinyxml2 knows it) for anything
/// that is not such a chain or not physical: see docs/urdf.md "What is refused".
ExoChainDescription readUrdfChain(const std::filesystem::path& file, const UrdfChainOptions& opt = {});

/// Pose of every movable link in the root frame at joint values q (size numJoints(); radians or
/// metres): X_RL[i] for i < numJoints(). No allocation.
void calcLinkPoses(const ExoChainDescription& d, const ExoVector& q, PerExoJoint<ChainPose>& X_RL);

/// Pose in the root frame of frames[frame], from the link poses of calcLinkPoses().
ChainPose calcFramePose(const ExoChainDescription& d, const PerExoJoint<ChainPose>& X_RL, int frame);

/// Spatial Jacobian [omega; v] (6 x numJoints()) of frames[frame] about its origin, in the root
/// frame: column c is [z_c; z_c x (p - o_c)] for a revolute or continuous joint c (z_c its axis,
/// o_c its origin) and [0; z_c] for a prismatic one; zero for joints beyond the frame's link.
ExoJacobian calcFrameJacobian(const ExoChainDescription& d, const ExoVector& q, int frame);

}  // namespace exo
