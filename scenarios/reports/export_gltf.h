#pragma once
/// `exozero export-gltf RUN --out FILE.glb`: a recorded run becomes a glTF 2.0 binary in which
/// every exo link, human segment and cuff is a node with its mesh and its motion as an animation
/// (times in seconds; assimp stores them at 1000 ticks per second). The run directory is the one
/// `exozero compare` / `run --out` write: summary.json (the resolved scenario) and <controller>.csv
/// (exo and human joint angles per control instant).
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "meshes/gltf_export.h"

namespace exo::scenarios {

struct GltfExportOptions {
  std::string controller;            ///< CSV to export; empty = the first in controller_order
  std::optional<double> poseTime;    ///< export one pose (nearest sample to this time) instead
  double frameRate{50.0};            ///< key frames per second of the animation [1/s]
};

/// summary.json of a run directory, parsed; throws exo::Error naming the file when it is missing
/// or not JSON.
nlohmann::json readRunSummary(const std::filesystem::path& runDir);

/// The bodies of a recorded co-simulation run: the exo's five links, the human's three segments
/// and the two cuff shells as meshes in their own frames (meshes/assets shapes for the run's
/// lengths), posed from joint angles through the run's own world (summary.json's resolved
/// scenario). Shared by the glTF export and the report page's 3D viewer.
class RunGeometry {
 public:
  /// Throws exo::Error naming `summaryFile` when the run is exo-only or has no scenario.
  RunGeometry(const std::filesystem::path& summaryFile, const nlohmann::json& summary);
  ~RunGeometry();
  RunGeometry(const RunGeometry&) = delete;
  RunGeometry& operator=(const RunGeometry&) = delete;

  const std::vector<meshes::GltfNode>& nodes() const;
  /// Each node's pose in ground for the exo's and the human's joint angles [rad] (the CSV's
  /// exo_q_*, human_q_*), in nodes() order.
  std::vector<meshes::Pose> posesAt(const ExoVector& qExo, const Vector5& qHuman);
  /// The cuffs, in the world's order, and the ground position [m] of each one's exo-side origin
  /// at the last posesAt() posture.
  /// The exo's joint names (its CSV columns exo_q_NAME).
  const std::vector<std::string>& exoJoints() const;
  const std::vector<std::string>& cuffNames() const;
  std::vector<Vector3> cuffOrigins() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

/// Writes `out` atomically; returns a one-line summary. Throws exo::Error naming the file and
/// what is wrong (missing run file, missing column, unknown controller).
std::string exportRunGltf(const std::filesystem::path& runDir, const std::filesystem::path& out,
                          const GltfExportOptions& options = {});

}  // namespace exo::scenarios
