// The generated assets: dimensions, plausible masses, closed meshes through the STL loader, and
// the committed meshes/assets/*.stl matching what mesh-gen produces now.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "meshes/assets.h"
#include "meshes/mass_properties.h"
#include "meshes/mesh_inertia.h"
#include "meshes/mesh_io.h"

namespace fs = std::filesystem;

namespace exo::meshes {
namespace {

const NamedMesh& find(const std::vector<NamedMesh>& all, const std::string& name) {
  for (const auto& m : all)
    if (m.name == name) return m;
  throw Error("no asset " + name);
}

std::pair<Vector3, Vector3> bounds(const TriangleMesh& m) {
  Vector3 lo = m.vertices[0], hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return {lo, hi};
}

TEST(Assets, DefaultDimensionsAreTheDocumentedOnes) {
  const auto all = makeDefaultAssets();
  ASSERT_EQ(all.size(), 8u);
  const auto expectBox = [&](const char* name, const Vector3& lo, const Vector3& hi) {
    SCOPED_TRACE(name);
    const auto [l, h] = bounds(find(all, name).mesh);
    EXPECT_LT((l - lo).cwiseAbs().maxCoeff(), 1e-12) << l.transpose();
    EXPECT_LT((h - hi).cwiseAbs().maxCoeff(), 1e-12) << h.transpose();
  };
  // Polygons have a vertex at angle 0 on +x and are symmetric about the x axis; with a multiple
  // of 4 sides the circumradius is reached on x and z.
  expectBox("exo_upper_arm_link", Vector3(-0.02, -0.28, -0.02), Vector3(0.02, 0, 0.02));
  expectBox("exo_forearm_link", Vector3(-0.02, -0.25, -0.02), Vector3(0.02, 0, 0.02));
  expectBox("exo_motor_housing", Vector3(-0.04, -0.04, -0.03), Vector3(0.04, 0.04, 0.03));
  expectBox("human_upper_arm", Vector3(-0.05, -0.28, -0.05), Vector3(0.05, 0, 0.05));
  expectBox("human_forearm", Vector3(-0.04, -0.26, -0.04), Vector3(0.04, 0, 0.04));
  expectBox("human_hand", Vector3(-0.045, -0.19, -0.025), Vector3(0.045, 0, 0.025));
}

TEST(Assets, HumanSegmentMassesArePlausibleAtTissueDensity) {
  // Adult male references (Winter, de Leva): upper arm ~2.0 kg, forearm ~1.2 kg, hand ~0.45 kg.
  const auto all = makeDefaultAssets();
  const auto mass = [&](const char* n) {
    return calcMassProperties(find(all, n).mesh, MassSpec::density(1060)).mass;
  };
  EXPECT_GT(mass("human_upper_arm"), 1.6);
  EXPECT_LT(mass("human_upper_arm"), 2.4);
  EXPECT_GT(mass("human_forearm"), 0.9);
  EXPECT_LT(mass("human_forearm"), 1.5);
  EXPECT_GT(mass("human_hand"), 0.3);
  EXPECT_LT(mass("human_hand"), 0.6);
  // The upper arm's COM is at mid-length; its inertia checks pass.
  const auto ua = calcMassProperties(find(all, "human_upper_arm").mesh, MassSpec::density(1060));
  EXPECT_NEAR(ua.com.y(), -0.14, 1e-12);
  EXPECT_NO_THROW(validate(ua, "human_upper_arm"));
}

TEST(Assets, OtherLinkLengthsRebuildTheMeshes) {
  DefaultAssetParams p;
  p.exoUpperArmLength = 0.32;
  p.forearmLength = 0.30;
  const auto all = makeDefaultAssets(p);
  EXPECT_NEAR(bounds(find(all, "exo_upper_arm_link").mesh).first.y(), -0.32, 1e-12);
  EXPECT_NEAR(bounds(find(all, "human_forearm").mesh).first.y(), -0.30, 1e-12);
  p.forearmLength = 0.05;  // shorter than the capsule's two caps
  EXPECT_THROW(makeDefaultAssets(p), Error);
}

TEST(Assets, CommittedFilesMatchTheGeneratorAndLoadAsClosedSolids) {
  const fs::path dir = fs::path(EXOZERO_SOURCE_DIR) / "meshes" / "assets";
  std::uintmax_t total = 0;
  for (const auto& a : makeDefaultAssets()) {
    SCOPED_TRACE(a.name);
    const fs::path f = dir / (a.name + ".stl");
    ASSERT_TRUE(fs::exists(f)) << "run: exozero mesh-gen --out meshes/assets";
    total += fs::file_size(f);
    const auto loaded = loadMesh(f).mesh;  // unindexed: three corners per triangle, in order
    ASSERT_EQ(loaded.triangles.size(), a.mesh.triangles.size()) << "stale asset: rerun mesh-gen";
    double worst = 0;
    for (std::size_t t = 0; t < loaded.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, (loaded.vertices[loaded.triangles[t][k]] -
                                 a.mesh.vertices[a.mesh.triangles[t][k]]).norm());
    EXPECT_LT(worst, 1e-7) << "stale asset: rerun mesh-gen";  // float32 storage
    const auto r = calcMeshInertia(f);
    EXPECT_TRUE(r.validation.watertight);
    EXPECT_TRUE(r.validation.repairs.empty());
    const auto exact = calcMassProperties(a.mesh, MassSpec::density(1000));
    EXPECT_NEAR(r.props.volume, exact.volume, 1e-5 * exact.volume);
    EXPECT_LT((r.props.com - exact.com).norm(), 1e-7);
  }
  EXPECT_LT(total, 400u * 1024) << "assets should stay small";
}

TEST(Assets, WriteAssetsWritesOneStlPerMesh) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_assets_{}", ::getpid());
  fs::remove_all(d);
  const std::string summary = writeAssets(d, makeDefaultAssets());
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  EXPECT_EQ(n, 8);
  EXPECT_NE(summary.find("8 files"), std::string::npos) << summary;
  fs::remove_all(d);
}

}  // namespace
}  // namespace exo::meshes
