#pragma once
/// glTF 2.0 binary (.glb) export through assimp: named nodes (children of one root), each with
/// an optional mesh and either one pose or a pose time series played as a node animation. A
/// general building block: the recorded-run export (`exozero export-gltf RUN`) maps the world
/// recorder's link and segment poses onto it.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "meshes/triangle_mesh.h"

namespace exo::meshes {

/// Pose X_GN of node frame N in the scene frame G (glTF is y-up like exozero's ground frame).
struct Pose {
  Vector3 p_GN{Vector3::Zero()};                         ///< [m]
  Eigen::Quaterniond q_GN{Eigen::Quaterniond::Identity()};  ///< unit
};

struct GltfNode {
  std::string name;            ///< unique, non-empty; the node name in the file
  TriangleMesh mesh;           ///< in the node frame N [m]; may be empty (a bare frame)
  Vector3 color{0.7, 0.7, 0.7};///< base colour, linear RGB in [0, 1]
};

/// Key frames of one node: times [s] strictly increasing, one pose per time.
struct PoseTrack {
  std::vector<double> times;
  std::vector<Pose> poses;
};

struct GltfExportParams {
  std::string rootName{"exozero"};
  std::string animationName{"motion"};
};

/// Writes the nodes, each at its single pose, as a .glb (atomically). Throws exo::Error.
void exportPoseGlb(const std::filesystem::path& path, const std::vector<GltfNode>& nodes,
                   const std::vector<Pose>& poses, const GltfExportParams& params = {});

/// Writes the nodes with tracks[i] animating nodes[i] (linear interpolation; rotations slerp).
/// Each node rests at its first key. Throws exo::Error for mismatched sizes, duplicate names,
/// non-increasing or non-finite times, non-unit quaternions.
void exportAnimatedGlb(const std::filesystem::path& path, const std::vector<GltfNode>& nodes,
                       const std::vector<PoseTrack>& tracks, const GltfExportParams& params = {});

}  // namespace exo::meshes
