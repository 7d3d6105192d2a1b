// glTF binary export: re-import with assimp and check nodes, meshes, key times and poses.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "meshes/gltf_export.h"
#include "meshes/mass_properties.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_validation.h"

namespace fs = std::filesystem;

namespace exo::meshes {
namespace {

using Eigen::Quaterniond;

fs::path tempFile(const char* name) {
  return fs::temp_directory_path() / fmt::format("exozero_gltf_{}_{}", ::getpid(), name);
}

std::size_t countNodes(const aiNode* n) {
  std::size_t c = 1;
  for (unsigned i = 0; i < n->mNumChildren; ++i) c += countNodes(n->mChildren[i]);
  return c;
}

/// Smooth test motion of node i at time t.
Pose motion(int i, double t) {
  Pose p;
  p.p_GN = Vector3(0.1 * i + 0.05 * std::sin(3 * t), -0.28 * i + 0.02 * t, 0.03 * std::cos(2 * t + i));
  p.q_GN = Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(2 * t) + 0.3 * i, Vector3(0.3, 1, 0.2 * i).normalized()));
  return p;
}

std::vector<GltfNode> armNodes() {
  return {{"upper_arm", transformed(makeCapsule({0.05, 0.28, 16, 4}), Matrix3::Identity(), Vector3(0, -0.14, 0)),
           Vector3(0.9, 0.7, 0.6)},
          {"forearm", transformed(makeTube({0.02, 0.002, 0.25, 24}), Matrix3::Identity(), Vector3(0, -0.125, 0)),
           Vector3(0.2, 0.3, 0.8)},
          {"cuff_frame", {}, Vector3(1, 0, 0)}};
}

/// Volume of a re-imported (flat-shaded, unwelded) mesh.
double volumeOf(const aiMesh* m) {
  TriangleMesh t;
  for (unsigned v = 0; v < m->mNumVertices; ++v)
    t.vertices.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
  for (unsigned f = 0; f < m->mNumFaces; ++f)
    t.triangles.push_back({m->mFaces[f].mIndices[0], m->mFaces[f].mIndices[1], m->mFaces[f].mIndices[2]});
  return calcMassProperties(prepareSolidMesh(t, {}, m->mName.C_Str()), MassSpec::density(1)).volume;
}

TEST(GltfExport, AnimatedRoundTripKeepsNodesKeyTimesAndPoses) {
  const auto nodes = armNodes();
  std::vector<PoseTrack> tracks(nodes.size());
  const int keys = 101;  // 1 s at 100 Hz
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < keys; ++k) {
      tracks[i].times.push_back(0.01 * k);
      tracks[i].poses.push_back(motion(i, 0.01 * k));
    }
  const fs::path f = tempFile("anim.glb");
  exportAnimatedGlb(f, nodes, tracks);

  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(f.string(), 0);
  ASSERT_NE(s, nullptr) << importer.GetErrorString();
  EXPECT_EQ(countNodes(s->mRootNode), 4u);  // root + 3
  ASSERT_EQ(s->mRootNode->mNumChildren, 3u);
  std::map<std::string, const aiNode*> byName;
  for (unsigned i = 0; i < 3; ++i) byName[s->mRootNode->mChildren[i]->mName.C_Str()] = s->mRootNode->mChildren[i];
  ASSERT_EQ(byName.size(), 3u);
  for (const auto& n : nodes) ASSERT_TRUE(byName.count(n.name)) << n.name;
  EXPECT_EQ(byName["cuff_frame"]->mNumMeshes, 0u);
  ASSERT_EQ(byName["forearm"]->mNumMeshes, 1u);
  const aiMesh* fm = s->mMeshes[byName["forearm"]->mMeshes[0]];
  EXPECT_EQ(fm->mNumFaces, nodes[1].mesh.numTriangles());
  const double v0 = calcMassProperties(nodes[1].mesh, MassSpec::density(1)).volume;
  EXPECT_NEAR(volumeOf(fm), v0, 1e-5 * v0);  // float32 vertices, orientation kept
  EXPECT_GE(s->mNumMaterials, 1u);

  // assimp 5.2 writes one animation with every channel; older versions split it per node, so
  // gather the channels of all animations.
  ASSERT_GE(s->mNumAnimations, 1u);
  EXPECT_NEAR(s->mAnimations[0]->mDuration, 1000.0, 1e-3);
  aiColor4D base;
  ASSERT_EQ(s->mMaterials[fm->mMaterialIndex]->Get(AI_MATKEY_BASE_COLOR, base), AI_SUCCESS);
  EXPECT_NEAR(base.b, 0.8, 1e-6);
  std::map<std::string, std::pair<const aiAnimation*, const aiNodeAnim*>> channels;
  for (unsigned a = 0; a < s->mNumAnimations; ++a)
    for (unsigned c = 0; c < s->mAnimations[a]->mNumChannels; ++c)
      channels[s->mAnimations[a]->mChannels[c]->mNodeName.C_Str()] = {s->mAnimations[a],
                                                                       s->mAnimations[a]->mChannels[c]};
  ASSERT_EQ(channels.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(nodes[i].name);
    const auto [anim, ch] = channels.at(nodes[i].name);
    EXPECT_DOUBLE_EQ(anim->mTicksPerSecond, 1000.0);  // times come back in ms
    ASSERT_EQ(ch->mNumPositionKeys, static_cast<unsigned>(keys));
    ASSERT_EQ(ch->mNumRotationKeys, static_cast<unsigned>(keys));
    for (int k = 0; k < keys; ++k) {
      // float32 seconds in the file: < 1e-7 s error at t <= 1 s.
      EXPECT_NEAR(ch->mPositionKeys[k].mTime, 10.0 * k, 1e-4);
      EXPECT_NEAR(ch->mRotationKeys[k].mTime, 10.0 * k, 1e-4);
    }
    // One pose in the middle of the motion, float32 precision.
    const int k = 37;
    const Pose want = motion(i, 0.01 * k);
    const auto& pk = ch->mPositionKeys[k].mValue;
    EXPECT_LT((Vector3(pk.x, pk.y, pk.z) - want.p_GN).norm(), 1e-6);
    const auto& qk = ch->mRotationKeys[k].mValue;
    const Quaterniond got(qk.w, qk.x, qk.y, qk.z);
    EXPECT_LT(got.angularDistance(want.q_GN), 1e-5);
  }
  fs::remove(f);
}

TEST(GltfExport, SinglePoseRoundTripPlacesEachNode) {
  const auto nodes = armNodes();
  const std::vector<Pose> poses = {motion(0, 0.3), motion(1, 0.3), motion(2, 0.3)};
  const fs::path f = tempFile("pose.glb");
  exportPoseGlb(f, nodes, poses);
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(f.string(), 0);
  ASSERT_NE(s, nullptr) << importer.GetErrorString();
  EXPECT_EQ(countNodes(s->mRootNode), 4u);
  EXPECT_EQ(s->mNumAnimations, 0u);
  for (unsigned i = 0; i < s->mRootNode->mNumChildren; ++i) {
    const aiNode* n = s->mRootNode->mChildren[i];
    int idx = -1;
    for (int j = 0; j < 3; ++j)
      if (nodes[j].name == n->mName.C_Str()) idx = j;
    ASSERT_GE(idx, 0) << n->mName.C_Str();
    aiVector3D scale, pos;
    aiQuaternion q;
    n->mTransformation.Decompose(scale, q, pos);
    EXPECT_LT((Vector3(pos.x, pos.y, pos.z) - poses[idx].p_GN).norm(), 1e-6);
    EXPECT_LT(Quaterniond(q.w, q.x, q.y, q.z).angularDistance(poses[idx].q_GN), 1e-5);
    EXPECT_NEAR(scale.x, 1.0, 1e-6);
  }
  fs::remove(f);
}

TEST(GltfExport, BadInputsAreRefusedWithTheNodeName) {
  const fs::path f = tempFile("bad.glb");
  auto nodes = armNodes();
  const auto msg = [&](const std::vector<GltfNode>& n, const std::vector<PoseTrack>& t) {
    try {
      exportAnimatedGlb(f, n, t);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  const PoseTrack ok{{0.0, 0.5}, {Pose{}, Pose{}}};
  EXPECT_NE(msg(nodes, {ok, ok}).find("3 nodes but 2 tracks"), std::string::npos);
  PoseTrack back{{0.0, 0.5, 0.5}, {Pose{}, Pose{}, Pose{}}};
  EXPECT_NE(msg(nodes, {ok, back, ok}).find("node 'forearm' times must increase strictly"), std::string::npos);
  PoseTrack nonUnit = ok;
  nonUnit.poses[1].q_GN = Quaterniond(1, 1, 0, 0);
  EXPECT_NE(msg(nodes, {ok, ok, nonUnit}).find("node 'cuff_frame' has a non-unit quaternion"), std::string::npos);
  nodes[2].name = "forearm";
  EXPECT_NE(msg(nodes, {ok, ok, ok}).find("duplicate node name 'forearm'"), std::string::npos);
  EXPECT_FALSE(fs::exists(f));
}

}  // namespace
}  // namespace exo::meshes
