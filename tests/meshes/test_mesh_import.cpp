// Import through assimp, validation and repair, broken files, real meshes from assimp-testmodels
// against independent computations, and the mesh-inertia report.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "core/atomic_file.h"
#include "core/error.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_inertia.h"
#include "meshes/mesh_io.h"
#include "mesh_test_utils.h"

namespace fs = std::filesystem;

namespace exo::meshes {
namespace {

using test::relDiff;

fs::path freshDir(const char* name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_meshes_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The error message, or "no throw".
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no throw";
}

void expectContains(const std::string& s, const std::string& part) {
  EXPECT_NE(s.find(part), std::string::npos) << "message: " << s << "\nexpected to contain: " << part;
}

/// The directory of Debian's assimp-testmodels, or empty.
fs::path testModels() {
  for (const char* d : {"/usr/share/assimp/models", "/usr/share/assimp-testmodels"})
    if (fs::is_directory(d)) return d;
  return {};
}
#define REQUIRE_TEST_MODEL(var, rel)                                                     \
  const fs::path var = testModels() / (rel);                                             \
  if (testModels().empty() || !fs::exists(var))                                          \
    GTEST_SKIP() << "assimp-testmodels not installed (apt install assimp-testmodels): " \
                 << var;

/// Box of 1 x 2 x 3 m centred at c, written as an unindexed STL (every triangle has its own
/// three vertices, as in a real STL).
TriangleMesh boxMesh(const Vector3& c = Vector3(0.5, -0.25, 2.0)) {
  return transformed(makeBox({Vector3(1, 2, 3)}), Matrix3::Identity(), c);
}

std::string objText(const TriangleMesh& m) {
  std::string s = "# test box\no box\n";
  for (const auto& v : m.vertices) s += fmt::format("v {:.17g} {:.17g} {:.17g}\n", v.x(), v.y(), v.z());
  for (const auto& t : m.triangles) s += fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  return s;
}

std::string plyText(const TriangleMesh& m) {
  std::string s = fmt::format(
      "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float "
      "z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
      m.vertices.size(), m.triangles.size());
  for (const auto& v : m.vertices) s += fmt::format("{} {} {}\n", v.x(), v.y(), v.z());
  for (const auto& t : m.triangles) s += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
  return s;
}

const MassSpec kWater = MassSpec::density(1000);

TEST(MeshImport, StlObjPlyOfOneBoxGiveTheSameExactProperties) {
  const fs::path d = freshDir("formats");
  const TriangleMesh box = boxMesh();
  writeBinaryStl(d / "box.stl", box, "exozero test box");
  writeFileAtomically(d / "box.obj", objText(box));
  writeFileAtomically(d / "box.ply", plyText(box));
  for (const char* f : {"box.stl", "box.obj", "box.ply"}) {
    SCOPED_TRACE(f);
    const auto r = calcMeshInertia(d / f, {{}, {}, kWater});
    EXPECT_TRUE(r.validation.watertight);
    EXPECT_TRUE(r.validation.repairs.empty());
    EXPECT_EQ(r.validation.numVertices, 8u);  // STL's 36 corners welded by position
    EXPECT_NEAR(r.props.volume, 6.0, 1e-12);
    EXPECT_LT((r.props.com - Vector3(0.5, -0.25, 2.0)).norm(), 1e-12);
    EXPECT_LT(relDiff(r.props.inertiaCom, Vector3(6000.0 / 12 * 13, 6000.0 / 12 * 10, 6000.0 / 12 * 5).asDiagonal()),
              1e-12);
  }
  fs::remove_all(d);
}

TEST(MeshImport, ScaleAndZUpConversionMapFileCoordinatesToMetresYUp) {
  const fs::path d = freshDir("scale");
  writeBinaryStl(d / "mm.stl", transformed(makeBox({Vector3(100, 200, 300)}), Matrix3::Identity(),
                                           Vector3(0, 0, 500)), "box in mm, z up");
  MeshInertiaOptions o;
  o.import.scale = 0.001;
  o.import.R_MF = zUpToYUp();
  o.mass = MassSpec::mass(3.0);
  const auto r = calcMeshInertia(d / "mm.stl", o);
  EXPECT_NEAR(r.props.volume, 0.1 * 0.2 * 0.3, 1e-15);
  EXPECT_LT((r.props.com - Vector3(0, 0.5, 0)).norm(), 1e-12);  // file z -> y
  // File extents (x 0.1, y 0.2, z 0.3) become (x 0.1, y 0.3, z 0.2).
  EXPECT_LT(relDiff(r.props.inertiaCom, Vector3(3.0 / 12 * (0.09 + 0.04), 3.0 / 12 * (0.01 + 0.04),
                                                3.0 / 12 * (0.01 + 0.09)).asDiagonal()), 1e-9);
  EXPECT_THROW(calcMeshInertia(d / "mm.stl", {{-1.0}, {}, kWater}), Error);
  MeshImportParams mirror;
  mirror.R_MF = Vector3(1, 1, -1).asDiagonal();
  expectContains(errorOf([&] { loadMesh(d / "mm.stl", mirror); }), "proper rotation");
  fs::remove_all(d);
}

TEST(MeshValidation, HoleIsRefusedAsOpen) {
  const fs::path d = freshDir("hole");
  TriangleMesh m = boxMesh();
  m.triangles.pop_back();
  writeBinaryStl(d / "hole.stl", m, "box with a hole");
  for (bool repair : {false, true}) {
    MeshInertiaOptions o;
    o.validation.repair = repair;
    const std::string msg = errorOf([&] { calcMeshInertia(d / "hole.stl", o); });
    expectContains(msg, (d / "hole.stl").string() + ": mesh is open (3 boundary edges");
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  fs::remove_all(d);
}

TEST(MeshValidation, FlippedFaceIsRefusedOrRepairedToTheExactBox) {
  const fs::path d = freshDir("flip");
  TriangleMesh m = boxMesh();
  std::swap(m.triangles[4][1], m.triangles[4][2]);
  writeBinaryStl(d / "flip.stl", m, "one flipped face");
  expectContains(errorOf([&] { calcMeshInertia(d / "flip.stl"); }),
                 "flip.stl: mesh is inconsistently oriented (3 edges");
  MeshInertiaOptions o;
  o.validation.repair = true;
  const auto r = calcMeshInertia(d / "flip.stl", o);
  EXPECT_FALSE(r.validation.watertight);
  EXPECT_EQ(r.validation.inconsistentEdges, 3u);
  ASSERT_EQ(r.validation.repairs.size(), 1u);
  EXPECT_EQ(r.validation.repairs[0], "flipped 1 triangles to a consistent orientation");
  EXPECT_NEAR(r.props.volume, 6.0, 1e-12);
  fs::remove_all(d);
}

TEST(MeshValidation, InsideOutMeshIsRefusedOrInverted) {
  TriangleMesh m = boxMesh();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  expectContains(errorOf([&] { prepareSolidMesh(m, {}, "inv.stl"); }),
                 "inv.stl: mesh is inside out (enclosed volume -6 m^3 < 0");
  ValidationReport rep;
  const auto fixed = prepareSolidMesh(m, {.repair = true}, "inv.stl", &rep);
  EXPECT_TRUE(rep.insideOut);
  EXPECT_EQ(rep.repairs, std::vector<std::string>{"inverted all 12 triangles (mesh was inside out)"});
  EXPECT_NEAR(calcMassProperties(fixed, kWater).volume, 6.0, 1e-12);
}

TEST(MeshValidation, NearlyCoincidentVerticesAreWeldedOnlyWhenRepairing) {
  // Each triangle's copy of a corner is moved by up to 1e-9 m: exact welding leaves the seams
  // open; welding within 1e-6 of the 3.7 m diagonal closes them.
  TriangleMesh m;
  const TriangleMesh box = boxMesh();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-9, 1e-9);
  for (const auto& t : box.triangles) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (auto i : t) m.vertices.push_back(box.vertices[i] + Vector3(jitter(rng), jitter(rng), jitter(rng)));
    m.triangles.push_back({base, base + 1, base + 2});
  }
  expectContains(errorOf([&] { prepareSolidMesh(m, {}, "seams"); }), "seams: mesh is open (");
  ValidationReport rep;
  const auto fixed = prepareSolidMesh(m, {.repair = true}, "seams", &rep);
  EXPECT_EQ(fixed.vertices.size(), 8u);
  ASSERT_EQ(rep.repairs.size(), 1u);
  expectContains(rep.repairs[0], "welded 28 vertices closer than");
  EXPECT_NEAR(calcMassProperties(fixed, kWater).volume, 6.0, 1e-7);
}

TEST(MeshValidation, DegenerateTriangleIsRefusedOrDropped) {
  TriangleMesh m = boxMesh();
  m.triangles.push_back({0, 0, 3});
  expectContains(errorOf([&] { prepareSolidMesh(m, {}, "deg"); }),
                 "deg: 1 degenerate triangles (zero area or repeated vertex)");
  ValidationReport rep;
  const auto fixed = prepareSolidMesh(m, {.repair = true}, "deg", &rep);
  EXPECT_EQ(fixed.triangles.size(), 12u);
  EXPECT_EQ(rep.degenerateTriangles, 1u);
  EXPECT_EQ(rep.repairs, std::vector<std::string>{"removed 1 degenerate triangles"});
}

TEST(MeshValidation, EdgeSharedByTwoBoxesIsNonManifold) {
  TriangleMesh m = makeBox({Vector3(1, 1, 1)});
  append(m, transformed(makeBox({Vector3(1, 1, 1)}), Matrix3::Identity(), Vector3(1, 1, 0)));
  expectContains(errorOf([&] { prepareSolidMesh(m, {.repair = true}, "two.obj"); }),
                 "two.obj: mesh is non-manifold (1 edges shared by more than two triangles)");
}

TEST(MeshValidation, HollowTubeAndDisjointPartsAreValidSolids) {
  ValidationReport rep;
  TriangleMesh m = makeTube({});
  append(m, transformed(makeBox({}), Matrix3::Identity(), Vector3(1, 0, 0)));
  prepareSolidMesh(m, {}, "parts", &rep);
  EXPECT_TRUE(rep.watertight);
  EXPECT_EQ(rep.numComponents, 2u);
}

TEST(MeshImport, EmptyTruncatedAndNonMeshFilesGiveOneLineErrors) {
  const fs::path d = freshDir("broken");
  writeFileAtomically(d / "empty.stl", "");
  const std::string stl = encodeBinaryStl(boxMesh(), "box");
  writeFileAtomically(d / "truncated.stl", stl.substr(0, 84 + 50 * 5 + 17));
  writeFileAtomically(d / "header.stl", stl.substr(0, 40));
  writeFileAtomically(d / "notes.txt", "These are meeting notes, not a mesh.\nSecond line.\n");
  writeFileAtomically(d / "notes.obj", "this is not an obj file {}\n\x01\x02\x03");
  const std::pair<const char*, const char*> cases[] = {
      {"empty.stl", "empty.stl: empty file"},
      {"truncated.stl", "truncated.stl: truncated binary STL: header declares 12 triangles (684 "
                        "bytes), file has 351 bytes"},
      {"header.stl", "header.stl: truncated binary STL: 40 bytes, shorter than the 84-byte header"},
      {"notes.txt", "notes.txt: cannot read as a mesh: "},
      {"notes.obj", "notes.obj: "},
      {"missing.stl", "missing.stl: no such mesh file"},
  };
  for (const auto& [file, expected] : cases) {
    SCOPED_TRACE(file);
    const std::string msg = errorOf([&] { calcMeshInertia(d / file); });
    expectContains(msg, expected);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg, "no throw");
  }
  fs::remove_all(d);
}

TEST(MeshImport, TriangleLimitIsCheckedBeforeReading) {
  const fs::path d = freshDir("limit");
  writeBinaryStl(d / "box.stl", boxMesh(), "box");
  MeshImportParams p;
  p.maxTriangles = 10;
  expectContains(errorOf([&] { loadMesh(d / "box.stl", p); }),
                 "box.stl: binary STL declares 12 triangles, more than the limit 10");
  writeFileAtomically(d / "box.obj", objText(boxMesh()));
  expectContains(errorOf([&] { loadMesh(d / "box.obj", p); }), "box.obj: 12 faces, more than the limit 10");
  // A hostile header claiming 4 billion triangles in a 134-byte file: refused from the header.
  std::string hostile = encodeBinaryStl(makeBox({}), "hostile");
  hostile.resize(134);
  const std::uint32_t n = 4'000'000'000u;
  std::memcpy(hostile.data() + 80, &n, 4);
  writeFileAtomically(d / "hostile.stl", hostile);
  expectContains(errorOf([&] { loadMesh(d / "hostile.stl"); }),
                 "declares 4000000000 triangles, more than the limit 1000000");
  p.maxTriangles = 1'000'000;
  p.maxFileBytes = 100;
  expectContains(errorOf([&] { loadMesh(d / "box.stl", p); }), "box.stl: file is 684 bytes, more than the limit 100");
  fs::remove_all(d);
}

TEST(MeshImport, HostilePlyAndOffHeadersAreRefusedBeforeAssimpAllocates) {
  // Without the header check assimp reserves memory for the declared counts: more than 10 GB
  // for these few-byte files.
  const fs::path d = freshDir("hostile");
  writeFileAtomically(d / "big.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float "
                      "x\nproperty float y\nproperty float z\nelement face 10\nproperty list uchar int "
                      "vertex_indices\nend_header\n");
  writeFileAtomically(d / "faces.ply",
                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
                      "y\nproperty float z\nelement face 900\nproperty list uchar int vertex_indices\n"
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  writeFileAtomically(d / "big.off", "OFF\n# hostile\n1000000000 1000000000 0\n0 0 0\n");
  expectContains(errorOf([&] { loadMesh(d / "big.ply"); }),
                 "big.ply: header declares 1000000000 vertices, more than the limit 3000000");
  expectContains(errorOf([&] { loadMesh(d / "faces.ply"); }),
                 "faces.ply: header declares 900 faces but the file has only");
  expectContains(errorOf([&] { loadMesh(d / "big.off"); }),
                 "big.off: header declares 1000000000 vertices, more than the limit 3000000");
  fs::remove_all(d);
}

TEST(MeshImport, PlyHeaderWithoutEndHeaderIsRefusedBeforeAssimpReadsIt) {
  // Found by fuzz_mesh_import (issue 17): without end_header Debian's assimp 5.2 loops for ever
  // on the first file and crashes (SIGSEGV) on the second (the fuzzer's 182-byte input, cut).
  const fs::path d = freshDir("no_end_header");
  writeFileAtomically(d / "loop.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n");
  writeFileAtomically(d / "crash.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty "
                                       "float y\nproperty float z\nelement face 4\nproperty list uchar int v" +
                                           std::string(22, '\xf1') + std::string("\0\0\0\x01", 4) +
                                           std::string(26, '\xf1'));
  // "ply-": assimp reads it as PLY too; the fuzzer's input of this shape ran > 10 s in assimp.
  writeFileAtomically(d / "dash.ply", "ply-\nformat ascii 1.0\nelement vertex 4\nproperty fl");
  for (const char* f : {"loop.ply", "crash.ply", "dash.ply"})
    expectContains(errorOf([&] { loadMesh(d / f); }), std::string(f) + ": PLY header has no end_header line");
  // Also found by the fuzzer: this OFF file (its corpus input without the format byte) segfaults
  // assimp 5.2; its first face has two indices where it declares three.
  const std::string crash = readFile(fs::path(EXOZERO_SOURCE_DIR) / "tests/fuzz/corpus_mesh/regression_off_bad_face_crash");
  writeFileAtomically(d / "face.off", crash.substr(1));
  expectContains(errorOf([&] { loadMesh(d / "face.off"); }),
                 "face.off: OFF line 7 (face 0 of 4): expected 3 vertex indices from 0 to 3");
  // With end_header the same declarations reach assimp and give its one-line error.
  writeFileAtomically(d / "ended.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nend_header\n");
  EXPECT_EQ(errorOf([&] { loadMesh(d / "ended.ply"); }).find("end_header line"), std::string::npos);
  fs::remove_all(d);
}

TEST(MeshImport, PlyBodiesThatDoNotMatchTheirHeaderAreRefusedBeforeAssimpReadsThem) {
  // Found by fuzz_mesh_import (issue 17): this ASCII PLY (its corpus input without the format
  // byte) aborts Debian's assimp 5.2 (ai_assert in its triangulation): a vertex line has one
  // number where three are declared, a face line has an empty index list ("00 0 2 1").
  const fs::path d = freshDir("ply_body");
  const std::string crash = readFile(fs::path(EXOZERO_SOURCE_DIR) / "tests/fuzz/corpus_mesh/regression_ply_ascii_body_crash");
  writeFileAtomically(d / "body.ply", crash.substr(1));
  expectContains(errorOf([&] { loadMesh(d / "body.ply"); }), "body.ply: PLY vertex 3: 'y' is missing or not of type float");
  // Each defect alone. A face without indices or a strip without a triangle is what aborts
  // assimp 5.2 (ASCII and binary alike); the others it reads silently as other numbers.
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string strips =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::vector<std::pair<std::string, std::string>> cases{
      {head + "3 0 1 2\n0\n", "PLY face 1 has no vertex indices"},
      {head + "3 0 1 2\n00 0 2 1\n", "PLY face 1 has no vertex indices"},
      {head + "3 0 1 2\n3 0 1\n", "PLY face 1: list 'vertex_indices' has fewer than its 3 values"},
      {head + "3 0 1 2\n3 0 1 x\n", "PLY face 1: list 'vertex_indices' has fewer than its 3 values or one not of type int"},
      {head + "3 0 1 2\n3 0 1 4\n", "PLY face 1: vertex index 4 is not one of the 4 vertices"},
      {head + "3 0 1 2\n3 0 1 -1\n", "PLY face 1: vertex index -1 is not one of the 4 vertices"},
      {head + "3 0 1 2\n256 0 1 2\n", "PLY face 1: 'vertex_indices' list count is missing or not of type uchar"},
      {head + "3 0 1 2\n-3 0 1 2\n", "PLY face 1: 'vertex_indices' list count is missing or not of type uchar"},
      {head + "3 0 1 2\n3 0 1 2 3\n", "PLY face 1: more values on its line than its properties declare"},
      {head + "3 0 1 2\n", "PLY body ends before face 1 of 2"},
      {head + "3 0 1 2\n\n3 0 1 3\n", "PLY face 1: 'vertex_indices' list count is missing"},
      {strips + "4 0 1 -1 2\n", "PLY tristrips 0 has no run of 3 vertex indices (no triangle)"},
      {strips + "2 0 1\n", "PLY tristrips 0 has no run of 3 vertex indices (no triangle)"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string f = fmt::format("case{}.ply", i);
    writeFileAtomically(d / f, cases[i].first);
    const std::string msg = errorOf([&] { loadMesh(d / f); });
    SCOPED_TRACE(cases[i].first);
    expectContains(msg, f + ": " + cases[i].second);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // Binary bodies: a face without indices (aborts assimp 5.2 too), a truncated body; the same
  // tetrahedron in both byte orders, with a NaN normal (real files have them), still imports.
  const auto binary = [](bool big, const std::vector<unsigned char>& counts) {
    std::string s = fmt::format("ply\nformat binary_{}_endian 1.0\nelement vertex 4\nproperty float x\nproperty "
                                "float y\nproperty float z\nproperty float nx\nelement face {}\nproperty list "
                                "uchar int vertex_indices\nend_header\n",
                                big ? "big" : "little", counts.size());
    const auto put = [&](const void* p, int n) {
      std::string b(static_cast<const char*>(p), static_cast<std::size_t>(n));
      if (big) std::reverse(b.begin(), b.end());
      s += b;
    };
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float v[4][4] = {{0, 0, 0, nan}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    for (const auto& row : v)
      for (float c : row) put(&c, 4);
    const int tetra[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (std::size_t f = 0; f < counts.size(); ++f) {
      s += static_cast<char>(counts[f]);
      for (int k = 0; k < counts[f]; ++k) put(&tetra[f % 4][k], 4);
    }
    return s;
  };
  writeFileAtomically(d / "empty_face.ply", binary(false, {3, 0, 3, 3}));
  expectContains(errorOf([&] { loadMesh(d / "empty_face.ply"); }), "empty_face.ply: PLY face 1 has no vertex indices");
  const std::string tetra = binary(false, {3, 3, 3, 3});
  writeFileAtomically(d / "short.ply", tetra.substr(0, tetra.size() - 1));
  expectContains(errorOf([&] { loadMesh(d / "short.ply"); }), "short.ply: PLY body ends inside face 3 of 4");
  for (bool big : {false, true}) {
    SCOPED_TRACE(big);
    writeFileAtomically(d / "tetra.ply", binary(big, {3, 3, 3, 3}));
    const ImportedMesh m = loadMesh(d / "tetra.ply");
    ASSERT_EQ(m.mesh.triangles.size(), 4u);
    EXPECT_TRUE(std::any_of(m.mesh.vertices.begin(), m.mesh.vertices.end(),
                            [](const Vector3& v) { return v == Vector3(0, 0, 1); }));
  }
  // The ASCII tetrahedron with the lines the format allows: CRLF, tabs, trailing spaces, a
  // trailing line after the last face, a face with two indices (ignored as a line primitive).
  writeFileAtomically(d / "crlf.ply", "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\n"
                                      "property float z\r\nelement face 5\r\nproperty list uchar int vertex_indices\r\n"
                                      "end_header\r\n0 0 0\r\n1\t0 0 \r\n0 1 0\r\n0 0 1\r\n3 0 2 1\r\n3 0 1 3\r\n"
                                      "3 0 3 2\r\n3 1 2 3\r\n2 0 1\r\n\r\n");
  const ImportedMesh crlf = loadMesh(d / "crlf.ply");
  EXPECT_EQ(crlf.mesh.triangles.size(), 4u);
  EXPECT_EQ(crlf.ignoredPrimitives, 1u);
  fs::remove_all(d);
}

/// Value types of a PLY tetrahedron file: x, y, z of the vertices, then the face list's count and
/// index types.
struct PlyTypes {
  std::string vertex{"float"}, count{"uchar"}, index{"int"};
};

/// One value of a PLY body, encoded as `type` (ASCII: text and a space).
std::string plyValue(const std::string& format, const std::string& type, double v) {
  if (format == "ascii") return fmt::format("{} ", v);
  std::string b;
  const auto put = [&](auto x) { b.assign(reinterpret_cast<const char*>(&x), sizeof x); };
  if (type == "char" || type == "int8") put(static_cast<std::int8_t>(v));
  else if (type == "uchar" || type == "uint8") put(static_cast<std::uint8_t>(v));
  else if (type == "short" || type == "int16") put(static_cast<std::int16_t>(v));
  else if (type == "ushort" || type == "uint16") put(static_cast<std::uint16_t>(v));
  else if (type == "int" || type == "int32") put(static_cast<std::int32_t>(v));
  else if (type == "uint" || type == "uint32") put(static_cast<std::uint32_t>(v));
  else if (type == "float" || type == "float32") put(static_cast<float>(v));
  else if (type == "double" || type == "float64") put(v);
  else ADD_FAILURE() << "no PLY type " << type;
  if (format == "binary_big_endian") std::reverse(b.begin(), b.end());  // little-endian hosts
  return b;
}

constexpr double kTetraVertices[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
constexpr int kTetraFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

/// The file at `path` loads to exactly the tetrahedron of kTetraVertices and kTetraFaces.
void expectTetrahedron(const fs::path& path) {
  const ImportedMesh m = loadMesh(path);
  ASSERT_EQ(m.mesh.vertices.size(), 4u);
  ASSERT_EQ(m.mesh.triangles.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(m.mesh.vertices[i], Vector3(kTetraVertices[i][0], kTetraVertices[i][1], kTetraVertices[i][2]));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.mesh.triangles[i][k], static_cast<std::uint32_t>(kTetraFaces[i][k]));
  }
}

/// The unit tetrahedron above as a PLY file in `format` with the value types `t`: header lines
/// 1-9 are ply, format, element vertex 4, x, y, z, element face 4, the index list, end_header.
std::string plyTetra(const std::string& format, const PlyTypes& t = {}) {
  std::string s = fmt::format("ply\nformat {} 1.0\nelement vertex 4\nproperty {} x\nproperty {} y\nproperty {} z\n"
                              "element face 4\nproperty list {} {} vertex_indices\nend_header\n",
                              format, t.vertex, t.vertex, t.vertex, t.count, t.index);
  const auto endInstance = [&] {
    if (format == "ascii") s.back() = '\n';
  };
  for (const auto& v : kTetraVertices) {
    for (double c : v) s += plyValue(format, t.vertex, c);
    endInstance();
  }
  for (const auto& f : kTetraFaces) {
    s += plyValue(format, t.count, 3);
    for (int i : f) s += plyValue(format, t.index, i);
    endInstance();
  }
  return s;
}

/// `s` with the first `from` replaced by `to`.
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(MeshImport, PlyHeadersWithUnknownTypesOrMalformedLinesAreRefusedBeforeAssimpReadsThem) {
  // Found by fuzz_mesh_import: this ASCII PLY (its corpus input without the format byte) declares
  // "property flo\x95t y"; Debian's assimp 5.2 drops the property and every one after it in the
  // element, reads the body shifted and aborts (ai_assert in its triangulation).
  const fs::path d = freshDir("ply_header");
  const std::string crash =
      readFile(fs::path(EXOZERO_SOURCE_DIR) / "tests/fuzz/corpus_mesh/regression_ply_unknown_property_type_crash");
  writeFileAtomically(d / "crash.ply", crash.substr(1));
  const std::string types = "(expected char, uchar, short, ushort, int, uint, float, double or their sized aliases "
                            "int8, uint8, int16, uint16, int32, uint32, float32, float64)";
  EXPECT_EQ(errorOf([&] { loadMesh(d / "crash.ply"); }),
            (d / "crash.ply").string() + ": PLY header line 5: unknown property type 'flo\\x95t' " + types);
  // Each header defect in a tetrahedron whose body is right for the header without it (ASCII and
  // binary): {text replaced, replacement, the message after "FILE: PLY header"}.
  const std::string integers = "(expected an integer type: char, uchar, short, ushort, int, uint, int8, uint8, int16, "
                               "uint16, int32 or uint32)";
  const std::string propertyForms = "expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME', got ";
  const std::vector<std::array<std::string, 3>> cases{
      {"property float y", "property flo\x95t y", " line 5: unknown property type 'flo\\x95t' " + types},
      {"property float y", "property real y", " line 5: unknown property type 'real' " + types},
      {"property float y", "property Float y", " line 5: unknown property type 'Float' " + types},
      {"property float y", "property double64 y", " line 5: unknown property type 'double64' " + types},
      {"list uchar int", "list uchar16 int", " line 8: unknown list count type 'uchar16' " + integers},
      {"list uchar int", "list float int", " line 8: list count type 'float' is not an integer type " + integers},
      {"list uchar int", "list uchar integer", " line 8: unknown list item type 'integer' " + types},
      {"property float z", "property float", " line 6: " + propertyForms + "'property float'"},
      {"property float z", "property z", " line 6: " + propertyForms + "'property z'"},
      {"property float z", "property float z w", " line 6: " + propertyForms + "'property float z w'"},
      {"list uchar int vertex_indices", "list uchar vertex_indices",
       " line 8: " + propertyForms + "'property list uchar vertex_indices'"},
      {"list uchar int vertex_indices", "list uchar int",
       " line 8: " + propertyForms + "'property list uchar int'"},
      {"element vertex 4", "element vertex", " line 3: expected 'element NAME COUNT', got 'element vertex'"},
      {"element vertex 4", "element vertex 4x", " line 3: element 'vertex' count '4x' is not an integer from 0 to "
                                                "9223372036854775807"},
      {"element vertex 4", "element vertex -4", " line 3: element 'vertex' count '-4' is not an integer"},
      {"element face 4\n", "element face 4\nelement vertex 0\n",
       " line 8: a second element 'vertex' (line 3 declares the first)"},
      {"element vertex 4\n", "element scan 2\nproperty uchar a\nelement vertex 4\n",
       " line 3: element 'scan' has 2 instances before element 'vertex': assimp 5.2 reads an element other than "
       "vertex, face, tristrips, edge or material as empty"},
      {"element vertex 4\n", "element 0scan 0\nelement vertex 4\n",
       " line 3: element name '0scan' starts with a digit"},
      {"property float y\n", "comment second\nproperty float y\n",
       " line 6: 'property' after line 5 'comment second' in element 'vertex' (assimp 5.2 ends an element's "
       "properties at the first line of another kind and drops the rest)"},
      {"property float y\n", "obj_info scanner 2\nproperty float y\n",
       " line 6: 'property' after line 5 'obj_info scanner 2' in element 'vertex'"},
      {"property float y\n", "\nproperty float y\n",
       " line 5: expected 'element', 'property', 'comment', 'obj_info' or 'end_header', got ''"},
      {"element face 4\n", "elment face 4\n",
       " line 7: expected 'element', 'property', 'comment', 'obj_info' or 'end_header', got 'elment face 4'"},
      {"element vertex 4\n", "property float w\nelement vertex 4\n", " line 3: 'property' before any 'element' line"},
      {"property float y", "property float\ry", " line 5: control character '\\x0d'"},
      {"ply\n", "PLY\n", " line 1: expected 'ply', got 'PLY'"},
      {"1.0\n", "2.0\n", " line 2: expected 'format ascii 1.0', 'format binary_little_endian 1.0' or 'format "
                         "binary_big_endian 1.0', got 'format "},
      {"end_header\n", "end_header vertex\n", " line 9: expected 'end_header' alone on its line, got 'end_header "
                                              "vertex'"},
      {"end_header\n", "end_headerX\n", " has no end_header line"},  // assimp 5.2 reads the body as header for ever
  };
  int n = 0;
  for (const char* format : {"ascii", "binary_little_endian"})
    for (const auto& [from, to, expected] : cases) {
      const std::string f = fmt::format("case{}.ply", n++);
      writeFileAtomically(d / f, replaced(plyTetra(format), from, to));
      SCOPED_TRACE(format + (": " + to));
      const std::string msg = errorOf([&] { loadMesh(d / f); });
      expectContains(msg, (d / f).string() + ": PLY header" + expected);
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  // Valid headers load to the tetrahedron written: every format, the sized type names and the
  // classic ones, comment and obj_info lines after an element's properties, tabs, and before the
  // first element free text (assimp skips it; Blender 2.47 wrote such a line: PLY/Wuson.ply in
  // assimp-testmodels); an element assimp does not know, declared last.
  const std::vector<PlyTypes> valid{{"float32", "uint8", "int32"},  {"float64", "uint16", "uint32"},
                                    {"double", "ushort", "uint"},   {"float32", "int8", "int16"},
                                    {"float64", "int32", "uint8"},  {"float", "char", "short"},
                                    {"float32", "uint32", "ushort"}};
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    std::vector<std::string> files;
    for (const PlyTypes& t : valid) files.push_back(plyTetra(format, t));
    files.push_back(replaced(replaced(plyTetra(format), "element vertex", "obj_info scanner 2\ncomment a\nCreated by "
                                                                          "Blender3D 247\nelement vertex"),
                             "property float y", "property\tfloat \ty"));
    files.push_back(replaced(replaced(plyTetra(format), "element face", "comment\tbetween\nobj_info b\nelement face"),
                             "end_header", "comment last\nend_header"));
    files.push_back(replaced(plyTetra(format), "end_header\n", "element scan 2\nproperty uchar a\nend_header\n") +
                    plyValue(format, "uchar", 7) + (format == std::string("ascii") ? "\n" : "") +
                    plyValue(format, "uchar", 8) + (format == std::string("ascii") ? "\n" : ""));
    for (const std::string& file : files) {
      SCOPED_TRACE(format + (": " + file.substr(0, file.find("end_header"))));
      writeFileAtomically(d / "valid.ply", file);
      expectTetrahedron(d / "valid.ply");
    }
  }
  fs::remove_all(d);
}

/// The tetrahedron of kTetraVertices and kTetraFaces as a plain OFF file.
std::string offTetra() {
  std::string s = "OFF\n4 4 6\n";
  for (const auto& v : kTetraVertices) s += fmt::format("{} {} {}\n", v[0], v[1], v[2]);
  for (const auto& f : kTetraFaces) s += fmt::format("3 {} {} {}\n", f[0], f[1], f[2]);
  return s;
}

TEST(MeshImport, OffFilesAreParsedByTheirGrammarAndRefusedNamingTheLineBeforeAssimpReadsThem) {
  // Found by fuzz_mesh_import: this plain OFF (its corpus input without the format byte) has 92
  // NUL bytes between its counts "4 4 " and its edge count; Debian's assimp 5.2 takes a NUL for
  // a line end, misreads the body and aborts (ai_assert in its triangulation).
  const fs::path d = freshDir("off_grammar");
  const std::string crash =
      readFile(fs::path(EXOZERO_SOURCE_DIR) / "tests/fuzz/corpus_mesh/regression_off_nul_bytes_crash");
  writeFileAtomically(d / "crash.off", crash.substr(1));
  EXPECT_EQ(errorOf([&] { loadMesh(d / "crash.off"); }),
            (d / "crash.off").string() + ": OFF line 2: control character '\\x00' (expected text lines ending in LF "
                                         "or CRLF)");
  const std::string tetra = offTetra();  // lines 3-6 vertices, 7-10 faces
  const std::string counts = "expected the counts 'vertices faces edges' (three integers from 0 to "
                             "18446744073709551615), got ";
  const std::string keyword = "expected the keyword [ST][C][N][4][n]OFF (OFF, COFF, NOFF, STOFF, 4OFF, nOFF, ...) "
                              "alone on its line, got ";
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases{
      {"4 4 6", "4 4 \f6", " line 2: control character '\\x0c'"},
      {"1 0 0", "1 0\x01 0", " line 4: control character '\\x01'"},
      {"1 0 0\n", "1 0 0\r0 1 0\n", " line 4: control character '\\x0d'"},  // a lone CR: assimp's line end
      {"3 0 1 3", "3 0 1\x7f 3", " line 8: control character '\\x7f'"},
      {"OFF", "OFX", " line 1: " + keyword + "'OFX'"},
      {"OFF", "off", " line 1: " + keyword + "'off'"},
      {"OFF", "CNOFFX", " line 1: " + keyword + "'CNOFFX'"},
      {"OFF\n", "OFF 4 4 6\n# counts on the keyword line\n", " line 1: " + keyword + "'OFF 4 4 6'"},
      {"4 4 6", "4 4", " line 2: " + counts + "'4 4'"},  // assimp would read the edge count from line 3
      {"4 4 6", "4 4 6 1", " line 2: " + counts + "'4 4 6 1'"},
      {"4 4 6", "4 four 6", " line 2: " + counts + "'4 four 6'"},
      {"4 4 6", "4 -4 6", " line 2: " + counts + "'4 -4 6'"},
      {"4 4 6", "4 4.0 6", " line 2: " + counts + "'4 4.0 6'"},
      {"4 4 6", "0 4 6", " line 2: declares 0 vertices and 4 faces (expected at least one of each)"},
      {"4 4 6", "4 5 6", " file ends at line 10, before face 4 of 5"},
      {"4 4 6", "5 4 6", " line 7 (vertex 4 of 5): expected the 3 numbers 'x y z', got '3 0 2 1'"},
      {"4 4 6", "3 4 6", " line 6 (face 0 of 4): expected a vertex count from 1 to 9"},
      {"4 4 6", "4 3 6", " line 10: expected only blank or comment lines after the 3 faces, got '3 1 2 3'"},
      {"1 0 0", "1 0", " line 4 (vertex 1 of 4): expected the 3 numbers 'x y z', got '1 0'"},
      {"1 0 0", "1 0 0 0", " line 4 (vertex 1 of 4): expected the 3 numbers 'x y z', got '1 0 0 0'"},
      {"1 0 0", "1 0 zero", " line 4 (vertex 1 of 4): expected the 3 numbers 'x y z', got '1 0 zero'"},
      {"1 0 0", "1 0,5 0", " line 4 (vertex 1 of 4): expected the 3 numbers"},  // assimp reads 0,5 as 0.5
      {"1 0 0", "1 nan 0", " line 4 (vertex 1 of 4): expected the 3 numbers"},
      {"1 0 0", "1 1e999 0", " line 4 (vertex 1 of 4): expected the 3 numbers"},
      {"1 0 0", "1 0x1 0", " line 4 (vertex 1 of 4): expected the 3 numbers"},
      {"1 0 0\n", "1 0 0\n# a comment assimp reads as a vertex\n",
       " line 5 (vertex 2 of 4): expected numbers, got '# a comment assimp reads as a vertex' (assimp 5.2 reads a "
       "comment or white-space line here as data)"},
      {"1 0 0\n", "1 0 0\n  \t\n", " line 5 (vertex 2 of 4): expected numbers, got '  \\x09'"},
      {"1 0 0", "1 0 0 " + std::string(4100, ' '), " line 4 (vertex 1 of 4): 4106 bytes long (assimp 5.2 reads at "
                                                   "most 4095 bytes a line)"},
      {"3 0 1 3", "3 0 1 4", " line 8 (face 1 of 4): expected 3 vertex indices from 0 to 3 and at most 4 colour "
                             "values, got '3 0 1 4'"},  // assimp clamps 4 to 3
      {"3 0 1 3", "3 0 1", " line 8 (face 1 of 4): expected 3 vertex indices from 0 to 3"},
      {"3 0 1 3", "3 0 -1 3", " line 8 (face 1 of 4): expected 3 vertex indices from 0 to 3"},
      {"3 0 1 3", "3 0 1.0 3", " line 8 (face 1 of 4): expected 3 vertex indices from 0 to 3"},
      {"3 0 1 3", "3 0 1 3 1 1 1 1 1", " line 8 (face 1 of 4): expected 3 vertex indices from 0 to 3 and at most 4 "
                                       "colour values"},
      {"3 0 1 3", "0", " line 8 (face 1 of 4): expected a vertex count from 1 to 9 (assimp 5.2 drops larger faces), "
                       "got '0'"},
      {"3 0 1 3", "10 0 1 2 3 0 1 2 3 0 1", " line 8 (face 1 of 4): expected a vertex count from 1 to 9"},
      {"3 0 1 3", "three 0 1 3", " line 8 (face 1 of 4): expected a vertex count from 1 to 9"},
      {"3 1 2 3\n", "3 1 2 3\n0 0 0\n", " line 11: expected only blank or comment lines after the 4 faces"},
      {"3 0 1 3\n", "3 0 1 3\n\t\n", " line 9 (face 2 of 4): expected numbers, got '\\x09'"},
  };
  int n = 0;
  for (const auto& [from, to, expected] : cases) {
    const std::string f = fmt::format("case{}.off", n++);
    writeFileAtomically(d / f, replaced(tetra, from, to));
    SCOPED_TRACE(to.substr(0, 60));
    const std::string msg = errorOf([&] { loadMesh(d / f); });
    expectContains(msg, (d / f).string() + ": OFF" + expected);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // Variants assimp 5.2 reads, refused when their vertex lines do not match the keyword.
  const std::vector<Case> variants{
      {"OFF\n", "COFF\n", " line 3 (vertex 0 of 4): expected the 7 numbers 'x y z r g b a', got '0 0 0'"},
      {"OFF\n", "NOFF\n", " line 3 (vertex 0 of 4): expected the 6 numbers 'x y z nx ny nz', got '0 0 0'"},
      {"OFF\n", "4OFF\n", " line 3 (vertex 0 of 4): expected the 4 numbers 'x y z w', got '0 0 0'"},
      {"OFF\n", "STOFF\n", " line 3 (vertex 0 of 4): expected the 5 numbers 'x y z s t', got '0 0 0'"},
      {"OFF\n", "nOFF\n", " line 2: expected the nOFF dimension 1, 2 or 3 alone on its line, got '4 4 6'"},
      {"OFF\n", "nOFF\n4\n", " line 2: expected the nOFF dimension 1, 2 or 3 alone on its line, got '4'"},
      {"OFF\n4 4 6\n0 0 0\n", "4OFF\n4 4 6\n0 0 0 0\n", " line 3 (vertex 0 of 4): homogeneous coordinate w is 0"},
  };
  for (const auto& [from, to, expected] : variants) {
    const std::string f = fmt::format("case{}.off", n++);
    writeFileAtomically(d / f, replaced(tetra, from, to));
    SCOPED_TRACE(to);
    const std::string msg = errorOf([&] { loadMesh(d / f); });
    expectContains(msg, (d / f).string() + ": OFF" + expected);
  }

  // Valid files load to the tetrahedron written: comments and blank lines in the header, before
  // the first vertex and after the last face, trailing comments, CRLF, tabs, signs and exponents,
  // face colours, and the COFF, NOFF, 4OFF, STOFF, nOFF and STCN4nOFF variants.
  const auto everyLine = [](std::string s, const std::string& add) {  // `add` at the end of each line
    for (std::size_t at = s.find('\n'); at != std::string::npos; at = s.find('\n', at + add.size() + 1))
      s.insert(at, add);
    return s;
  };
  const auto vertexLines = [](const std::function<std::string(const double*)>& line) {
    std::string s;
    for (const auto& v : kTetraVertices) s += line(v) + "\n";
    return s;
  };
  const std::string faces = tetra.substr(tetra.find("3 0 2 1"));
  std::vector<std::string> files{
      tetra,
      "# made by hand\n\n  OFF # keyword\n# counts next\n\n4 4 6 # v f e\n\n# vertices\n" + tetra.substr(10) +
          "\n# end\n\n",
      everyLine(tetra, "\r"),
      replaced(replaced(replaced(tetra, "1 0 0", "+1.0e0\t-0.\t.0E+1"), "0 0 1", "0 0 1 # top"), "3 1 2 3",
               "3 1 2 3 0.5 0.5 0.5 1"),
      "COFF\n4 4 6\n" + vertexLines([](const double* v) { return fmt::format("{} {} {} 255 0 0 255", v[0], v[1], v[2]); }) +
          faces,
      "NOFF\n4 4 6\n" + vertexLines([](const double* v) { return fmt::format("{} {} {} 0 0 1", v[0], v[1], v[2]); }) +
          faces,
      "4OFF\n4 4 6\n" + vertexLines([](const double* v) { return fmt::format("{} {} {} 0.5", v[0] / 2, v[1] / 2, v[2] / 2); }) +
          faces,
      "STOFF\n4 4 6\n" + vertexLines([](const double* v) { return fmt::format("{} {} {} 0.25 0.75", v[0], v[1], v[2]); }) +
          faces,
      "nOFF\n3\n4 4 6\n" + tetra.substr(10),
      "STCN4nOFF\n3\n4 4 6\n" + vertexLines([](const double* v) {
        return fmt::format("{} {} {} 2 0 0 1 0.1 0.2 0.3 1 0.5 0.5", 2 * v[0], 2 * v[1], 2 * v[2]);
      }) + faces,
  };
  for (const std::string& file : files) {
    SCOPED_TRACE(file.substr(0, 40));
    writeFileAtomically(d / "valid.off", file);
    expectTetrahedron(d / "valid.off");
  }
  fs::remove_all(d);
}

TEST(RealMeshes, AssimpOffModelsPassTheOffCheck) {
  // Every OFF of assimp-testmodels: Cube.off (quads) and Wuson.off (triangles) load with the
  // counts their headers declare; invalid.off has two counts on its count line and a lone CR.
  REQUIRE_TEST_MODEL(dir, "OFF");
  EXPECT_EQ(loadMesh(dir / "Cube.off").mesh.triangles.size(), 12u);
  const ImportedMesh wuson = loadMesh(dir / "Wuson.off");
  EXPECT_EQ(wuson.mesh.vertices.size(), 3205u);
  EXPECT_EQ(wuson.mesh.triangles.size(), 3732u);
  expectContains(errorOf([&] { loadMesh(dir / "invalid.off"); }),
                 "invalid.off: OFF line 2: expected the counts 'vertices faces edges'");
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".off";
  EXPECT_EQ(n, 3) << "an OFF model this test does not know";
}

TEST(RealMeshes, AssimpPlyModelsPassTheHeaderCheck) {
  // Every PLY of assimp-testmodels: the meshes load (Wuson.ply with Blender 2.47's free-text line
  // before its first element, cube.ply with the sized type names), the point cloud has no
  // triangles, and the two broken ones are refused for their bodies: issue623.ply declares a list
  // its vertex lines do not have, pond.0.ply is 69 bytes shorter than its 70051 vertices.
  REQUIRE_TEST_MODEL(dir, "PLY");
  const std::vector<std::pair<const char*, const char*>> cases{
      {"Wuson.ply", "no throw"},
      {"cube.ply", "no throw"},
      {"cube_binary.ply", "no throw"},
      {"cube_uv.ply", "no throw"},
      {"float-color.ply", "no throw"},
      {"points.ply", "points.ply: contains no triangles"},
      {"issue623.ply", "issue623.ply: PLY vertex 0: 'vertex_indices' list count is missing or not of type uchar"},
      {"pond.0.ply", "pond.0.ply: PLY body ends inside vertex 70048 of 70051"},
  };
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".ply";
  EXPECT_EQ(n, static_cast<int>(cases.size())) << "a PLY model this test does not know";
  for (const auto& [file, expected] : cases) {
    SCOPED_TRACE(file);
    expectContains(errorOf([&] { loadMesh(dir / file); }), expected);
  }
}

TEST(RealMeshes, AssimpInvalidModelsGiveOneLineErrorsAndNoCrash) {
  REQUIRE_TEST_MODEL(dir, "invalid");
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    SCOPED_TRACE(e.path().string());
    const std::string msg = errorOf([&] { calcMeshInertia(e.path()); });
    EXPECT_NE(msg, "no throw");
    EXPECT_EQ(msg.rfind(e.path().string() + ": ", 0), 0u) << msg;  // starts with the file name
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    ++n;
  }
  EXPECT_GE(n, 10);
  expectContains(errorOf([&] { calcMeshInertia(dir / "OutOfMemory.off"); }),
                 "OutOfMemory.off: header declares 353535235358 vertices");
}

TEST(MeshImport, PointAndLineOnlyFilesHaveNoTriangles) {
  REQUIRE_TEST_MODEL(f, "OBJ/testline.obj");
  expectContains(errorOf([&] { loadMesh(f); }), "testline.obj: contains no triangles (1 meshes, 18 point or line");
}

/// Monte Carlo volume by ray parity: a point is inside if a ray in +x crosses the surface an odd
/// number of times (Moeller-Trumbore). Does not use the orientation at all.
double monteCarloVolume(const TriangleMesh& m, int samples, std::mt19937_64& rng, double* sigma) {
  Vector3 lo = m.vertices[0], hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::uniform_real_distribution<double> u(0, 1);
  const Vector3 dir = Vector3(1, 1e-3, 2e-3).normalized();  // generic: avoids hitting edges
  int inside = 0;
  for (int s = 0; s < samples; ++s) {
    const Vector3 p = lo + Vector3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    int hits = 0;
    for (const auto& t : m.triangles) {
      const Vector3 a = m.vertices[t[0]], e1 = m.vertices[t[1]] - a, e2 = m.vertices[t[2]] - a;
      const Vector3 h = dir.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-300) continue;
      const Vector3 sv = p - a;
      const double bu = sv.dot(h) / det;
      if (bu < 0 || bu > 1) continue;
      const Vector3 q = sv.cross(e1);
      const double bv = dir.dot(q) / det;
      if (bv < 0 || bu + bv > 1) continue;
      hits += e2.dot(q) / det > 0;
    }
    inside += hits % 2;
  }
  const double box = (hi - lo).prod(), frac = static_cast<double>(inside) / samples;
  *sigma = box * std::sqrt(frac * (1 - frac) / samples);
  return box * frac;
}

TEST(RealMeshes, ColladaDuckMatchesIndependentIntegralsAndMonteCarlo) {
  REQUIRE_TEST_MODEL(f, "Collada/duck.dae");
  const auto r = calcMeshInertia(f);
  EXPECT_TRUE(r.validation.watertight);
  EXPECT_EQ(r.validation.numTriangles, 4212u);
  const TriangleMesh m = weldVertices(loadMesh(f).mesh, 0.0);
  // Tetrahedra from a corner of the bounding box, far from the library's vertex centroid.
  const Vector3 o(-3.0, 5.0, 2.0);
  const auto ref = test::integrateAbout(m, o);
  EXPECT_NEAR(r.props.volume, ref.volume, 1e-9 * ref.volume);
  EXPECT_LT((r.props.com - (o + ref.firstMoment / ref.volume)).norm(), 1e-9);
  EXPECT_LT(relDiff(calcInertiaAboutPoint(r.props, o), 1000 * ref.inertiaAboutO), 1e-9);
  // Monte Carlo: 4000 samples, within 4 standard errors (about 2% here).
  std::mt19937_64 rng(2026);
  double sigma = 0;
  const double mc = monteCarloVolume(m, 4000, rng, &sigma);
  EXPECT_NEAR(r.props.volume, mc, 4 * sigma) << "sigma " << sigma;
  EXPECT_LT(sigma, 0.03 * r.props.volume);
}

TEST(RealMeshes, InsideOutBlenderTorusIsRefusedThenRepaired) {
  REQUIRE_TEST_MODEL(f, "BLEND/TorusLightsCams_250_compressed.blend");
  expectContains(errorOf([&] { calcMeshInertia(f); }), "TorusLightsCams_250_compressed.blend: mesh is inside out");
  MeshInertiaOptions o;
  o.validation.repair = true;
  const auto r = calcMeshInertia(f, o);
  EXPECT_EQ(r.validation.repairs, std::vector<std::string>{"inverted all 4608 triangles (mesh was inside out)"});
  const auto ref = test::integrateAbout(weldVertices(loadMesh(f).mesh, 0.0), Vector3(10, -10, 10));
  EXPECT_NEAR(r.props.volume, -ref.volume, 1e-9 * r.props.volume);  // the file's faces point in
  // A torus: the two largest principal moments equal (axis of symmetry gives the largest).
  EXPECT_NEAR(r.principal.moments(0), r.principal.moments(1), 1e-6 * r.principal.moments(1));
  EXPECT_GT(r.principal.moments(2), 1.2 * r.principal.moments(1));
}

TEST(RealMeshes, MirroringNodeTransformsKeepTheFacesOutward) {
  // The same five cubes, once with plain node transforms and once with mirroring transforms and
  // pivots (and in other units: the volumes differ by exactly 1e-6). A mirroring transform
  // reverses the winding, which the loader undoes; without that the file reads inside out.
  REQUIRE_TEST_MODEL(plain, "FBX/cubes_nonames.fbx");
  REQUIRE_TEST_MODEL(mirrored, "FBX/cubes_with_mirroring_and_pivot.fbx");
  const auto a = calcMeshInertia(plain), b = calcMeshInertia(mirrored);
  EXPECT_TRUE(b.validation.watertight);
  EXPECT_TRUE(b.validation.repairs.empty());
  EXPECT_EQ(b.validation.numComponents, 5u);
  EXPECT_NEAR(b.props.volume, 1e-6 * a.props.volume, 1e-6 * b.props.volume);  // float32 files
}

TEST(RealMeshes, SphereWithHoleAndSpiderAreRefusedWithTheirDefects) {
  REQUIRE_TEST_MODEL(hole, "STL/sphereWithHole.stl");
  REQUIRE_TEST_MODEL(spider, "STL/Spider_binary.stl");
  expectContains(errorOf([&] { calcMeshInertia(hole); }), "sphereWithHole.stl: mesh is open (9 boundary edges");
  expectContains(errorOf([&] { calcMeshInertia(spider); }), "Spider_binary.stl: 56 degenerate triangles");
  MeshInertiaOptions o;
  o.validation.repair = true;
  expectContains(errorOf([&] { calcMeshInertia(spider, o); }), "Spider_binary.stl: mesh is open (");
}

TEST(MeshInertiaReport, JsonHasExactlyTheDocumentedKeys) {
  const fs::path d = freshDir("json");
  writeBinaryStl(d / "box.stl", boxMesh(), "box");
  MeshInertiaOptions o;
  o.mass = MassSpec::mass(12.0);
  const auto j = nlohmann::json::parse(formatJson(calcMeshInertia(d / "box.stl", o)));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"com", "inertia_com", "mass", "principal_axes",
                                            "principal_moments", "repairs", "volume", "watertight"}));
  EXPECT_DOUBLE_EQ(j["volume"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(j["mass"].get<double>(), 12.0);
  EXPECT_EQ(j["com"].size(), 3u);
  EXPECT_NEAR(j["inertia_com"][0][0].get<double>(), 12.0 / 12 * 13, 1e-12);
  EXPECT_NEAR(j["principal_moments"][0].get<double>(), 5.0, 1e-12);  // about z (1 x 2 extents)
  EXPECT_NEAR(std::abs(j["principal_axes"][0][2].get<double>()), 1.0, 1e-12);  // axis 0 is z
  EXPECT_TRUE(j["watertight"].get<bool>());
  EXPECT_TRUE(j["repairs"].empty());
  const std::string text = formatText(calcMeshInertia(d / "box.stl", o));
  expectContains(text, "volume: 6 m^3");
  expectContains(text, "mass: 12 kg (density 2 kg/m^3)");
  fs::remove_all(d);
}

}  // namespace
}  // namespace exo::meshes
