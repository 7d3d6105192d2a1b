#include "meshes/gltf_export.h"

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <cmath>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"

namespace exo::meshes {
namespace {

// assimp's glTF2 exporter divides key times by the animation's ticks per second; its importer
// reads them back in milliseconds (ticks per second 1000). Use the same convention both ways.
constexpr double kTicksPerSecond = 1000.0;

aiQuaternion toAi(const Eigen::Quaterniond& q) {
  return aiQuaternion(static_cast<ai_real>(q.w()), static_cast<ai_real>(q.x()),
                      static_cast<ai_real>(q.y()), static_cast<ai_real>(q.z()));
}
aiVector3D toAi(const Vector3& v) {
  return aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()),
                    static_cast<ai_real>(v.z()));
}

void checkPose(const Pose& pose, const std::string& node) {
  EXO_THROW_UNLESS(pose.p_GN.allFinite(), "glTF export: node '{}' has a non-finite position", node);
  EXO_THROW_UNLESS(std::abs(pose.q_GN.norm() - 1.0) < 1e-6,
                   "glTF export: node '{}' has a non-unit quaternion (norm {})", node,
                   pose.q_GN.norm());
}

/// Flat-shaded copy of `mesh`: three vertices and one normal per triangle.
aiMesh* makeAiMesh(const TriangleMesh& mesh, const std::string& name, unsigned material) {
  auto* m = new aiMesh;
  m->mName = aiString(name);
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mMaterialIndex = material;
  const auto n = static_cast<unsigned>(mesh.triangles.size());
  m->mNumVertices = 3 * n;
  m->mVertices = new aiVector3D[3 * n];
  m->mNormals = new aiVector3D[3 * n];
  m->mNumFaces = n;
  m->mFaces = new aiFace[n];
  for (unsigned f = 0; f < n; ++f) {
    const auto& t = mesh.triangles[f];
    const Vector3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vector3 cr = (b - a).cross(c - a);
    const Vector3 normal = cr.norm() > 0 ? Vector3(cr.normalized()) : Vector3::UnitY();
    m->mFaces[f].mNumIndices = 3;
    m->mFaces[f].mIndices = new unsigned[3];
    for (unsigned k = 0; k < 3; ++k) {
      m->mVertices[3 * f + k] = toAi(mesh.vertices[t[k]]);
      m->mNormals[3 * f + k] = toAi(normal);
      m->mFaces[f].mIndices[k] = 3 * f + k;
    }
  }
  return m;
}

aiMaterial* makeMaterial(const std::string& name, const Vector3& rgb) {
  auto* mat = new aiMaterial;
  const aiString aiName(name);
  mat->AddProperty(&aiName, AI_MATKEY_NAME);
  const aiColor4D color(static_cast<ai_real>(rgb.x()), static_cast<ai_real>(rgb.y()),
                        static_cast<ai_real>(rgb.z()), 1.0f);
  mat->AddProperty(&color, 1, AI_MATKEY_BASE_COLOR);
  mat->AddProperty(&color, 1, AI_MATKEY_COLOR_DIFFUSE);
  const ai_real metallic = 0.1f, roughness = 0.6f;
  mat->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  mat->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  return mat;
}

/// Builds the scene: a root with one child per node, one material per node (the glTF2 exporter
/// needs at least one material), and the node's rest pose.
std::unique_ptr<aiScene> makeScene(const std::vector<GltfNode>& nodes, const std::vector<Pose>& rest,
                                   const GltfExportParams& params) {
  EXO_THROW_UNLESS(!nodes.empty(), "glTF export: no nodes");
  std::set<std::string> names{params.rootName};
  for (const auto& n : nodes) {
    EXO_THROW_UNLESS(!n.name.empty(), "glTF export: a node has an empty name");
    EXO_THROW_UNLESS(names.insert(n.name).second, "glTF export: duplicate node name '{}'", n.name);
    EXO_THROW_UNLESS(n.color.allFinite() && n.color.minCoeff() >= 0 && n.color.maxCoeff() <= 1,
                     "glTF export: node '{}' colour must be in [0, 1]", n.name);
    for (const auto& t : n.mesh.triangles)
      for (auto i : t)
        EXO_THROW_UNLESS(i < n.mesh.vertices.size(), "glTF export: node '{}' mesh index out of range",
                         n.name);
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) checkPose(rest[i], nodes[i].name);
  // Counts grow with the arrays' filled entries, so ~aiScene frees only what exists.
  auto scene = std::make_unique<aiScene>();
  const auto numNodes = static_cast<unsigned>(nodes.size());
  scene->mMaterials = new aiMaterial*[numNodes];
  unsigned numMeshes = 0;
  for (const auto& n : nodes) numMeshes += !n.mesh.triangles.empty();
  scene->mMeshes = new aiMesh*[std::max(numMeshes, 1u)];
  scene->mRootNode = new aiNode(params.rootName);
  auto* root = scene->mRootNode;
  root->mChildren = new aiNode*[numNodes];
  for (unsigned i = 0; i < numNodes; ++i) {
    const auto& n = nodes[i];
    scene->mMaterials[i] = makeMaterial(n.name + "_material", n.color);
    ++scene->mNumMaterials;
    auto* node = new aiNode(n.name);
    node->mParent = root;
    root->mChildren[i] = node;
    ++root->mNumChildren;
    node->mTransformation = aiMatrix4x4(aiVector3D(1, 1, 1), toAi(rest[i].q_GN), toAi(rest[i].p_GN));
    if (!n.mesh.triangles.empty()) {
      scene->mMeshes[scene->mNumMeshes] = makeAiMesh(n.mesh, n.name + "_mesh", i);
      node->mNumMeshes = 1;
      node->mMeshes = new unsigned[1]{scene->mNumMeshes};
      ++scene->mNumMeshes;
    }
  }
  return scene;
}

void writeGlb(const std::filesystem::path& path, const aiScene& scene) {
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(&scene, "glb2");
  EXO_THROW_UNLESS(blob != nullptr, "{}: glTF export failed: {}", path.string(),
                   exporter.GetErrorString());
  EXO_DEMAND(blob->next == nullptr, "glb export produced {} blobs", 2);
  writeFileAtomically(path, std::string_view(static_cast<const char*>(blob->data), blob->size));
}

}  // namespace

void exportPoseGlb(const std::filesystem::path& path, const std::vector<GltfNode>& nodes,
                   const std::vector<Pose>& poses, const GltfExportParams& params) {
  EXO_THROW_UNLESS(poses.size() == nodes.size(), "glTF export: {} nodes but {} poses", nodes.size(),
                   poses.size());
  writeGlb(path, *makeScene(nodes, poses, params));
}

void exportAnimatedGlb(const std::filesystem::path& path, const std::vector<GltfNode>& nodes,
                       const std::vector<PoseTrack>& tracks, const GltfExportParams& params) {
  EXO_THROW_UNLESS(tracks.size() == nodes.size(), "glTF export: {} nodes but {} tracks",
                   nodes.size(), tracks.size());
  std::vector<Pose> rest;
  double duration = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& tr = tracks[i];
    const auto& name = nodes[i].name;
    EXO_THROW_UNLESS(!tr.times.empty() && tr.times.size() == tr.poses.size(),
                     "glTF export: node '{}' has {} times and {} poses (need >= 1, equal)", name,
                     tr.times.size(), tr.poses.size());
    for (std::size_t k = 0; k < tr.times.size(); ++k) {
      EXO_THROW_UNLESS(std::isfinite(tr.times[k]) && tr.times[k] >= 0,
                       "glTF export: node '{}' time {} must be finite and >= 0 s", name, tr.times[k]);
      EXO_THROW_UNLESS(k == 0 || tr.times[k] > tr.times[k - 1],
                       "glTF export: node '{}' times must increase strictly (key {}: {} s after {} s)",
                       name, k, tr.times[k], tr.times[k - 1]);
      checkPose(tr.poses[k], name);
    }
    duration = std::max(duration, tr.times.back());
    rest.push_back(tr.poses.front());
  }
  auto scene = makeScene(nodes, rest, params);
  auto* anim = new aiAnimation;
  anim->mName = aiString(params.animationName);
  anim->mTicksPerSecond = kTicksPerSecond;
  anim->mDuration = duration * kTicksPerSecond;
  anim->mNumChannels = static_cast<unsigned>(nodes.size());
  anim->mChannels = new aiNodeAnim*[anim->mNumChannels];
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& tr = tracks[i];
    auto* ch = new aiNodeAnim;
    anim->mChannels[i] = ch;
    ch->mNodeName = aiString(nodes[i].name);
    const auto n = static_cast<unsigned>(tr.times.size());
    ch->mNumPositionKeys = ch->mNumRotationKeys = ch->mNumScalingKeys = n;
    ch->mPositionKeys = new aiVectorKey[n];
    ch->mRotationKeys = new aiQuatKey[n];
    // The exporter writes a scale sampler for every channel; give it keys so none is empty.
    ch->mScalingKeys = new aiVectorKey[n];
    for (unsigned k = 0; k < n; ++k) {
      const double ticks = tr.times[k] * kTicksPerSecond;
      ch->mPositionKeys[k] = aiVectorKey(ticks, toAi(tr.poses[k].p_GN));
      ch->mRotationKeys[k] = aiQuatKey(ticks, toAi(tr.poses[k].q_GN));
      ch->mScalingKeys[k] = aiVectorKey(ticks, aiVector3D(1, 1, 1));
    }
  }
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation*[1]{anim};
  writeGlb(path, *scene);
}

}  // namespace exo::meshes
