#include "scenarios/reports/export_gltf.h"

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "coupling/world.h"
#include "meshes/assets.h"
#include "meshes/gltf_export.h"
#include "meshes/mesh_generator.h"
#include "scenarios/reports/csv_table.h"
#include "scenarios/format/scenario.h"
#include "scenarios/run/plan.h"

namespace exo::scenarios {

namespace fs = std::filesystem;

namespace {

meshes::Pose toPose(const SimTK::Transform& X) {
  meshes::Pose p;
  p.p_GN = toVector3(X.p());
  const SimTK::Quaternion q = X.R().convertRotationToQuaternion();
  p.q_GN = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  return p;
}

Matrix3 rotationTakingZTo(const Vector3& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis).toRotationMatrix();
}

/// A capsule from a to b (link frame), radius r: a URDF link drawn as the bar between its joints.
meshes::TriangleMesh bar(const Vector3& a, const Vector3& b, double r) {
  const double len = std::max((b - a).norm(), 2.2 * r);
  meshes::CapsuleParams cp;
  cp.radius = r;
  cp.length = len;
  const Vector3 dir = (b - a).norm() > 1e-9 ? Vector3((b - a).normalized()) : Vector3(Vector3::UnitY());
  return meshes::transformed(meshes::makeCapsule(cp), Eigen::Quaterniond::FromTwoVectors(Vector3::UnitY(), dir).toRotationMatrix(),
                             0.5 * (a + b));
}

}  // namespace

struct RunGeometry::Impl {
  coupling::WorldParams wp;
  std::unique_ptr<coupling::World> world;
  SimTK::State state;
  std::vector<meshes::GltfNode> nodes;
  std::vector<std::string> cuffNames;
  std::vector<ExoFrameSpec> cuffFrames;  // the exo side of each cuff
  ExoFrameSpec cuffUpper, cuffFore;
  bool urdf{false};  // a URDF exo: generic link bars, one cuff node per cuff
};

RunGeometry::RunGeometry(const fs::path& summaryFile, const nlohmann::json& summary) : m(std::make_unique<Impl>()) {
  EXO_THROW_UNLESS(summary.contains("scenario") && summary["scenario"].is_object(),
                   "{}: key 'scenario' missing (expected the resolved scenario of a run)", summaryFile.string());
  // The world of the run: subject and exo as resolved in summary.json (a scenario document).
  const Scenario sc = loadScenarioString(summary.at("scenario").dump(), summaryFile.string());
  EXO_THROW_UNLESS(sc.mode == RunMode::kCoSimulation, "{}: export-gltf needs a co-simulation run "
                   "(this one is exo-only, seed-dh)", summaryFile.string());
  coupling::WorldParams& wp = m->wp;
  wp = resolveWorldParams(sc, true, true);
  for (const auto& s : wp.straps) {
    const int f = wp.exo.findFrame(s.exoFrame);
    if (f < 0) continue;
    m->cuffNames.push_back(s.name);
    m->cuffFrames.push_back(wp.exo.frames[static_cast<std::size_t>(f)]);
  }
  wp.straps.clear();  // geometry only
  m->world = std::make_unique<coupling::World>(wp);
  m->world->reset(ExoVector::Zero(wp.exo.numJoints()), ExoVector::Zero(wp.exo.numJoints()), Vector5::Zero(),
                  Vector5::Zero());
  m->state = m->world->state();

  m->urdf = wp.exo.preset == KinematicPreset::kUrdf;
  // Meshes in node frames (docs/conventions.md: link/segment frames, segments along -y).
  meshes::DefaultAssetParams ap;
  ap.exoUpperArmLength = wp.exo.upperArmLength;
  ap.exoForearmLength = wp.exo.forearmLength;
  ap.upperArmLength = wp.human.upper_arm.length;
  ap.forearmLength = wp.human.forearm.length;
  std::map<std::string, meshes::TriangleMesh> asset;
  for (auto& mesh : meshes::makeDefaultAssets(ap)) asset[mesh.name] = mesh.mesh;
  const Vector3 beside(0, 0, 0.075);  // the exo's tubes run lateral to the arm
  auto housing = [&](const Vector3& axis, const Vector3& at) {
    return meshes::transformed(asset.at("exo_motor_housing"), rotationTakingZTo(axis), at);
  };
  const Vector3 exoColor(0.35, 0.45, 0.6), humanColor(0.85, 0.65, 0.5), cuffColor(0.9, 0.5, 0.1);
  std::vector<meshes::GltfNode>& nodes = m->nodes;
  if (m->urdf) {
    // A URDF exo: each link a bar from its origin to its child joint's origin (the last link: to
    // its farthest frame), named by its joint; each cuff a forearm cuff at its frame.
    const int n = wp.exo.numJoints();
    for (int k = 0; k < n; ++k) {
      Vector3 end = Vector3::Zero();
      if (k + 1 < n) {
        end = wp.exo.geometry[static_cast<std::size_t>(k + 1)].p_PJ;
      } else {
        for (const ExoFrameSpec& f : wp.exo.frames)
          if (f.link == k && f.p_L.norm() > end.norm()) end = f.p_L;
      }
      nodes.push_back({fmt::format("exo_link{}_{}", k, wp.exo.jointNames[static_cast<std::size_t>(k)]),
                       bar(Vector3::Zero(), end, 0.018), exoColor});
    }
    nodes.push_back({"human_upper_arm", asset.at("human_upper_arm"), humanColor});
    nodes.push_back({"human_forearm", asset.at("human_forearm"), humanColor});
    nodes.push_back({"human_hand", asset.at("human_hand"), humanColor});
    for (const std::string& c : m->cuffNames) nodes.push_back({"cuff_" + c, asset.at("exo_forearm_cuff"), cuffColor});
    return;
  }
  nodes.push_back({"exo_link0_shoulder_flexion", housing(Vector3::UnitZ(), Vector3(0, 0, 0.12)), exoColor});
  nodes.push_back({"exo_link1_shoulder_abduction", housing(-Vector3::UnitX(), Vector3(-0.12, 0, 0)), exoColor});
  meshes::TriangleMesh upper = meshes::transformed(asset.at("exo_upper_arm_link"), Matrix3::Identity(), beside);
  meshes::append(upper, housing(Vector3::UnitY(), Vector3(0, 0.02, 0.0)));
  nodes.push_back({"exo_link2_shoulder_rotation", upper, exoColor});
  meshes::TriangleMesh fore = meshes::transformed(asset.at("exo_forearm_link"), Matrix3::Identity(), beside);
  meshes::append(fore, housing(Vector3::UnitZ(), beside));
  nodes.push_back({"exo_link3_elbow_flexion", fore, exoColor});
  nodes.push_back({"exo_link4_pronation",
                   housing(Vector3::UnitY(), Vector3(0, -wp.exo.forearmLength, 0)), exoColor});
  nodes.push_back({"human_upper_arm", asset.at("human_upper_arm"), humanColor});
  nodes.push_back({"human_forearm", asset.at("human_forearm"), humanColor});
  nodes.push_back({"human_hand", asset.at("human_hand"), humanColor});
  nodes.push_back({"cuff_upper_arm", asset.at("exo_upper_arm_cuff"), cuffColor});
  nodes.push_back({"cuff_forearm", asset.at("exo_forearm_cuff"), cuffColor});
  m->cuffUpper = wp.exo.frames[static_cast<std::size_t>(wp.exo.findFrame("upper_arm"))];
  m->cuffFore = wp.exo.frames[static_cast<std::size_t>(wp.exo.findFrame("forearm"))];
}

RunGeometry::~RunGeometry() = default;

const std::vector<meshes::GltfNode>& RunGeometry::nodes() const { return m->nodes; }
const std::vector<std::string>& RunGeometry::cuffNames() const { return m->cuffNames; }
const std::vector<std::string>& RunGeometry::exoJoints() const { return m->wp.exo.jointNames; }

std::vector<meshes::Pose> RunGeometry::posesAt(const ExoVector& qExo, const Vector5& qHuman) {
  coupling::World& world = *m->world;
  SimTK::State& state = m->state;
  world.exo().setQ(state, qExo);
  world.human().setJointAngles(state, qHuman);
  world.exo().matter().getSystem().realize(state, SimTK::Stage::Position);
  std::vector<meshes::Pose> p;
  for (int k = 0; k < world.numExoJoints(); ++k) p.push_back(toPose(world.exo().getLinkPose(state, k)));
  const auto& matter = world.exo().matter();
  for (auto b : {world.human().upper_arm, world.human().forearm, world.human().hand})
    p.push_back(toPose(matter.getMobilizedBody(b).getBodyTransform(state)));
  if (m->urdf) {
    for (const ExoFrameSpec& f : m->cuffFrames)
      p.push_back(toPose(world.exo().getLinkPose(state, f.link) * toTransform(f.R_LF, f.p_L)));
    return p;
  }
  p.push_back(toPose(world.exo().getLinkPose(state, m->cuffUpper.link) * SimTK::Transform(toVec3(m->cuffUpper.p_L))));
  p.push_back(toPose(world.exo().getLinkPose(state, m->cuffFore.link) * SimTK::Transform(toVec3(m->cuffFore.p_L))));
  return p;
}

std::vector<Vector3> RunGeometry::cuffOrigins() const {
  std::vector<Vector3> out;
  for (const auto& f : m->cuffFrames)
    out.push_back(toVector3(m->world->exo().getLinkPose(m->state, f.link) * toVec3(f.p_L)));
  return out;
}

nlohmann::json readRunSummary(const fs::path& runDir) {
  const fs::path summaryFile = runDir / "summary.json";
  EXO_THROW_UNLESS(fs::exists(summaryFile), "{}: not a run directory (no summary.json)", runDir.string());
  try {
    return nlohmann::json::parse(readFile(summaryFile));
  } catch (const nlohmann::json::exception& e) {
    EXO_THROW("{}: not valid JSON: {}", summaryFile.string(), e.what());
  }
}

std::string exportRunGltf(const fs::path& runDir, const fs::path& out, const GltfExportOptions& o) {
  const fs::path summaryFile = runDir / "summary.json";
  const nlohmann::json summary = readRunSummary(runDir);
  std::string controller = o.controller;
  if (controller.empty()) {
    EXO_THROW_UNLESS(summary.contains("controller_order") && !summary["controller_order"].empty(),
                     "{}: key 'controller_order' missing or empty", summaryFile.string());
    controller = summary["controller_order"][0].get<std::string>();
  }
  const fs::path csvFile = runDir / (controller + ".csv");
  EXO_THROW_UNLESS(fs::exists(csvFile), "{}: no time series for controller '{}'", csvFile.string(), controller);
  const CsvTable csv = readCsvTable(csvFile);
  RunGeometry geometry(summaryFile, summary);
  const std::vector<meshes::GltfNode>& nodes = geometry.nodes();

  const int tCol = csv.column("t [s]", csvFile);
  const std::vector<std::string>& exoJoints = geometry.exoJoints();
  std::vector<int> exoCol, humCol;
  for (const std::string& j : exoJoints) exoCol.push_back(csv.column("exo_q_" + j + " ", csvFile));
  for (const char* j : kJointNames) humCol.push_back(csv.column(std::string("human_q_") + j + " ", csvFile));
  auto posesAt = [&](const std::vector<double>& row) {
    ExoVector qe(static_cast<Eigen::Index>(exoCol.size()));
    Vector5 qh;
    for (std::size_t i = 0; i < exoCol.size(); ++i) qe[static_cast<Eigen::Index>(i)] = row[static_cast<std::size_t>(exoCol[i])];
    for (int i = 0; i < 5; ++i) qh[i] = row[static_cast<std::size_t>(humCol[static_cast<std::size_t>(i)])];
    return geometry.posesAt(qe, qh);
  };

  if (o.poseTime) {
    std::size_t best = 0;
    for (std::size_t r = 0; r < csv.rows.size(); ++r)
      if (std::abs(csv.rows[r][static_cast<std::size_t>(tCol)] - *o.poseTime) <
          std::abs(csv.rows[best][static_cast<std::size_t>(tCol)] - *o.poseTime))
        best = r;
    meshes::exportPoseGlb(out, nodes, posesAt(csv.rows[best]));
    return fmt::format("{}: {} nodes, pose of '{}' at t = {:.4f} s", out.string(), nodes.size(),
                       controller, csv.rows[best][static_cast<std::size_t>(tCol)]);
  }
  EXO_THROW_UNLESS(o.frameRate > 0, "--fps must be > 0, got {}", o.frameRate);
  std::vector<meshes::PoseTrack> tracks(nodes.size());
  double nextKey = -1e300;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const double t = csv.rows[r][static_cast<std::size_t>(tCol)];
    const bool last = r + 1 == csv.rows.size();
    if (t + 1e-12 < nextKey && !last) continue;
    nextKey = t + 1.0 / o.frameRate;
    const auto poses = posesAt(csv.rows[r]);
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (!tracks[n].times.empty() && t <= tracks[n].times.back()) continue;
      tracks[n].times.push_back(t);
      tracks[n].poses.push_back(poses[n]);
    }
  }
  meshes::exportAnimatedGlb(out, nodes, tracks);
  return fmt::format("{}: {} nodes, {} key frames of '{}' over {:.3f} s", out.string(), nodes.size(),
                     tracks[0].times.size(), controller, tracks[0].times.back() - tracks[0].times.front());
}

}  // namespace exo::scenarios
