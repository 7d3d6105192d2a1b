// Exo parameter files: a good file round-trips into the struct; each kind of bad file fails
// with one line that names the file and the key.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "exo_model/exo_params_io.h"

namespace exo {
namespace {

namespace fs = std::filesystem;

fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / fmt::format("exozero_{}_{}.yaml", name, ::getpid());
  writeFileAtomically(p, text);
  return p;
}

std::string loadError(const std::string& name, const std::string& text) {
  const fs::path p = writeTemp(name, text);
  try {
    loadExoParams(p);
  } catch (const Error& e) {
    fs::remove(p);
    return e.what();
  }
  fs::remove(p);
  return "";
}

TEST(ExoParamsFile, ReadsOverridesAndKeepsDefaultsElsewhere) {
  const fs::path p = writeTemp("good", R"(preset: anatomical
upper_arm_length: 0.30
links:
  elbow_flexion: {mass: 1.1, com: [0, -0.12, 0.05], inertia: [0.005, 0.001, 0.005, 0, 0, 0]}
actuators:
  pronation: {torque_limit: 8}
limits: {elbow_flexion: [0.1, 2.4]}
options: {friction: false}
)");
  const ExoParams e = loadExoParams(p);
  fs::remove(p);
  const ExoParams d = makeExoParams(KinematicPreset::kAnatomical, 0.30);
  EXPECT_EQ(e.upperArmLength, 0.30);
  EXPECT_EQ(e.links[3].mass, 1.1);
  EXPECT_EQ(e.links[3].com, Vector3(0, -0.12, 0.05));
  EXPECT_EQ(e.links[2].com, d.links[2].com);  // default geometry follows the new length
  EXPECT_EQ(e.actuators[4].torqueLimit, 8.0);
  EXPECT_EQ(e.actuators[4].gearRatio, d.actuators[4].gearRatio);
  EXPECT_EQ(e.limits[3].lower, 0.1);
  EXPECT_FALSE(e.friction);
  EXPECT_TRUE(e.jointStops);
}

struct BadCase {
  const char* name;
  const char* text;
  const char* expectKey;
  const char* expectWhat;
};

TEST(ExoParamsFile, BadFilesFailWithOneLineNamingFileAndKey) {
  const BadCase cases[] = {
      {"missing", "upper_arm_length: 0.3\n", "preset", "missing required key"},
      {"preset", "preset: exo9000\n", "preset", "expected one of: anatomical, seed-dh"},
      {"negmass",
       "preset: anatomical\nlinks:\n  elbow_flexion: {mass: -1, com: [0,0,0], inertia: [1,1,1,0,0,0]}\n",
       "links.elbow_flexion.mass", "expected a number in"},
      {"notpd",
       "preset: anatomical\nlinks:\n  pronation: {mass: 1, com: [0,0,0], inertia: [1,1,-1,0,0,0]}\n",
       "links.pronation.inertia", "positive definite"},
      {"triangle",
       "preset: anatomical\nlinks:\n  pronation: {mass: 1, com: [0,0,0], inertia: [0.1,0.1,1,0,0,0]}\n",
       "links.pronation.inertia", "triangle inequality"},
      {"typo", "preset: anatomical\nactuators:\n  elbow_flexion: {gear_ratoi: 3}\n",
       "actuators.elbow_flexion.gear_ratoi", "unknown key"},
      {"joint", "preset: anatomical\nlimits: {wrist: [0, 1]}\n", "limits.wrist", "unknown key"},
      {"range", "preset: anatomical\nlimits: {elbow_flexion: [2, 1]}\n", "limits.elbow_flexion",
       "lower < upper"},
      {"type", "preset: anatomical\nforearm_length: long\n", "forearm_length",
       "expected a finite number"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = loadError(c.name, c.text);
    SCOPED_TRACE(c.name);
    EXPECT_NE(msg.find(fmt::format("exozero_{}_", c.name)), std::string::npos) << msg;
    EXPECT_NE(msg.find(fmt::format("key '{}'", c.expectKey)), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expectWhat), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(ExoParamsFile, MissingFileIsNamed) {
  try {
    loadExoParams("/nonexistent/exo.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/exo.yaml: file not found"), std::string::npos);
  }
}

}  // namespace
}  // namespace exo

#include "meshes/mesh_generator.h"
#include "meshes/mesh_io.h"

namespace exo {
namespace {

TEST(ExoParamsFile, LinkInertiaFromAMeshEqualsTheBoxFormula) {
  // A 0.04 x 0.20 x 0.06 m box 0.1 m below the elbow and 0.05 m lateral, aluminium.
  const fs::path dir = fs::temp_directory_path() / fmt::format("exozero_meshlink_{}", ::getpid());
  fs::create_directories(dir);
  const Vector3 size(0.04, 0.20, 0.06), centre(0.0, -0.10, 0.05);
  meshes::writeBinaryStl(dir / "forearm_link.stl",
                         meshes::transformed(meshes::makeBox({size}), Matrix3::Identity(), centre), "test box");
  writeFileAtomically(dir / "exo.yaml", "preset: anatomical\nlinks:\n  elbow_flexion: {mesh: forearm_link.stl, density: 2700}\n");
  const ExoParams p = loadExoParams(dir / "exo.yaml");
  const double m = 2700 * size.prod();
  const LinkInertia& L = p.links[3];
  EXPECT_NEAR(L.mass, m, 1e-6 * m);  // float32 STL vertices
  EXPECT_LT((L.com - centre).norm(), 1e-7);
  const Vector3 I(m / 12 * (size.y() * size.y() + size.z() * size.z()),
                  m / 12 * (size.x() * size.x() + size.z() * size.z()),
                  m / 12 * (size.x() * size.x() + size.y() * size.y()));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(L.inertiaCom(k, k), I[k], 1e-5 * I.maxCoeff());
  // Both a density and a mass is ambiguous; a missing mesh names the key.
  writeFileAtomically(dir / "bad.yaml", "preset: anatomical\nlinks:\n  elbow_flexion: {mesh: forearm_link.stl, density: 2700, mass: 1}\n");
  const std::string msg = loadError("meshboth", "preset: anatomical\nlinks:\n  elbow_flexion: {mesh: /nonexistent.stl, mass: 1}\n");
  EXPECT_NE(msg.find("key 'links.elbow_flexion.mesh'"), std::string::npos) << msg;
  try {
    loadExoParams(dir / "bad.yaml");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("either density or mass"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace exo
