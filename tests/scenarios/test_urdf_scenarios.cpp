// URDF exos through the scenario layer (issue 26): the round trip preset -> export-urdf ->
// import against the preset's own runs (every summary number), the shipped URDF scenarios with
// every controller they list, the resolved scenario of a URDF run reloading to the same numbers,
// mesh inertia against the analytic box, and the one-line errors of the new keys.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "exo_model/urdf_exo.h"
#include "exo_model/urdf_export.h"
#include "human_model/population.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_io.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/format/scenario.h"
#include "scenarios/run/runner.h"

namespace {

namespace fs = std::filesystem;
using namespace exo;
using namespace exo::scenarios;
using nlohmann::json;

fs::path sourceFile(const std::string& rel) { return fs::path(EXOZERO_SOURCE_DIR) / rel; }

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / "exozero_test_urdf_scenarios";
  fs::create_directories(d);
  return d;
}

/// Largest relative difference over every number two summaries share (keys must match).
double worstRelative(const json& a, const json& b, const std::string& path, std::string& where) {
  double worst = 0;
  if (a.is_object()) {
    for (const auto& [k, v] : a.items()) {
      EXPECT_TRUE(b.contains(k)) << path << "." << k;
      if (!b.contains(k)) continue;
      const double w = worstRelative(v, b.at(k), path + "." + k, where);
      if (w > worst) worst = w;
    }
  } else if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, worstRelative(a[i], b[i], path, where));
  } else if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    const double r = x == y ? 0.0 : std::abs(x - y) / std::max({std::abs(x), std::abs(y), 1e-300});
    if (r > worst) worst = r, where = path;
  }
  return worst;
}

/// The run's metrics without what differs by construction (wall time, parameters' provenance).
json metrics(const RunResult& r, const RunResult& base) {
  json j = calcRunSummary(r, base);
  j.erase("wall_time");
  return j;
}

TEST(UrdfScenario, TheExportedAnatomicalExoReproducesThePresetsRuns) {
  // The main job's scenario (and a sampled subject) on the preset and on its export at the
  // subject's lengths, every controller the comparison runs. The export fixes the cuff frames at
  // the preset's distances and URDF has no segment lengths, so both sides place the cuffs there
  // and leave the nominal model's length errors out; everything else is the default.
  const std::vector<std::string> common = {"cuff_placement.upper_arm=0.14", "cuff_placement.forearm=0.16",
                                           "nominal_model_errors.upper_arm_length=0",
                                           "nominal_model_errors.forearm_length=0"};
  const human::PopulationSampler sampler(1);
  for (const human::HumanParams& subject : {human::makeSubject("male50"), sampler.sample(3)}) {
    const fs::path urdf = tempDir() / ("anatomical_" + subject.name + ".urdf");
    writeExoUrdf(urdf, makeExoParams(KinematicPreset::kAnatomical, subject.upper_arm.length, subject.forearm.length));
    const Scenario preset = withSubject(loadScenario(sourceFile("scenarios/paper_scenario1.yaml"), common), subject);
    std::vector<std::string> sets = common;
    sets.push_back("exo={urdf: " + urdf.string() + "}");
    const Scenario imported = withSubject(loadScenario(sourceFile("scenarios/paper_scenario1.yaml"), sets), subject);
    ASSERT_EQ(imported.exoPreset, KinematicPreset::kUrdf);
    const RunResult baseA = runHumanOnly(preset), baseB = runHumanOnly(imported);
    for (const char* c : {"none", "gravity", "smc", "itsmc", "passivity", "aitsmc"}) {
      const RunResult a = runController(preset, findControllerSpec(preset, c));
      const RunResult b = runController(imported, findControllerSpec(imported, c));
      ASSERT_EQ(a.status, "ok") << c;
      ASSERT_EQ(b.status, "ok") << c << ": " << b.message;
      EXPECT_EQ(a.series.exoJoints, b.series.exoJoints);
      std::string where;
      const double w = worstRelative(metrics(a, baseA), metrics(b, baseB), c, where);
      std::printf("%s %s: largest relative difference %.2e (%s)\n", subject.name.c_str(), c, w, where.c_str());
      EXPECT_LT(w, 1e-12) << subject.name << " " << where;
    }
  }
}

TEST(UrdfScenario, TheShippedUrdfScenariosRunEveryControllerTheyList) {
  for (const char* file : {"scenarios/urdf_shoulder_elbow_4dof.yaml", "scenarios/urdf_self_aligning.yaml"}) {
    const Scenario s = loadScenario(sourceFile(file));
    ASSERT_TRUE(s.exoUrdfParams.has_value());
    for (const ControllerSpec& c : s.controllers) {
      const RunResult r = runController(s, c, 2.0);
      EXPECT_EQ(r.status, "ok") << file << " " << c.name << ": " << r.message;
      EXPECT_EQ(r.series.exoJoints, s.exoUrdfParams->jointNames);
      ASSERT_TRUE(r.initialPosture.has_value());
      const json j = calcRunSummary(r, runHumanOnly(s, 2.0));
      for (const std::string& joint : s.exoUrdfParams->jointNames)
        EXPECT_TRUE(j["initial_posture"]["exo_q"].contains(joint)) << joint;
    }
  }
}

TEST(UrdfScenario, TheResolvedScenarioOfAUrdfRunReloadsToTheSameNumbers) {
  const Scenario s = loadScenario(sourceFile("scenarios/urdf_self_aligning.yaml"));
  const Scenario again = loadScenarioString(toJson(s).dump(), "resolved.json");
  for (const char* c : {"itsmc", "passivity"}) {
    const RunResult a = runController(s, findControllerSpec(s, c), 1.0);
    const RunResult b = runController(again, findControllerSpec(again, c), 1.0);
    ASSERT_EQ(a.series.exoQ.size(), b.series.exoQ.size());
    for (std::size_t k = 0; k < a.series.exoQ.size(); ++k) ASSERT_EQ(a.series.exoQ[k], b.series.exoQ[k]) << c << " " << k;
  }
}

TEST(UrdfScenario, MeshInertiaOfABoxLinkIsTheBoxs) {
  // A link with no <inertial> and a box mesh (2 cm x 30 cm x 4 cm, off the link origin, turned
  // 90 deg about z) takes rho a b c and m (b^2 + c^2) / 12 ... about its centre, in link axes.
  const fs::path dir = tempDir() / "mesh_link";
  fs::create_directories(dir / "meshes");
  meshes::BoxParams box;
  box.size = Vector3(0.02, 0.30, 0.04);
  meshes::writeBinaryStl(dir / "meshes" / "box.stl", meshes::makeBox(box), "box");
  writeFileAtomically(dir / "arm.urdf",
                "<robot name=\"r\"><link name=\"base\"/>"
                "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>"
                "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>"
                "<link name=\"arm\"><visual><origin xyz=\"0.1 -0.15 0\" rpy=\"0 0 1.5707963267948966\"/>"
                "<geometry><mesh filename=\"meshes/box.stl\"/></geometry></visual></link></robot>");
  UrdfExoSpec spec{dir / "arm.urdf", {}, {}, {}};
  EXPECT_THROW(makeUrdfExoParams(spec), Error);  // no <inertial> and no overlay
  spec.links["arm"].source = ExoLinkOverlay::Source::kMesh;
  spec.links["arm"].density = 1200.0;
  const LinkInertia L = makeUrdfExoParams(spec).links[0];
  // Binary STL stores float32 vertices (relative round-off ~6e-8): tolerances 1e-6 relative.
  const double a = 0.02, b = 0.30, c = 0.04, m = 1200.0 * a * b * c;
  EXPECT_NEAR(L.mass, m, 1e-6 * m);
  EXPECT_LT((L.com - Vector3(0.1, -0.15, 0)).norm(), 1e-7);
  // Turned 90 deg about z: the box's x (a) lies along the link's y and its y (b) along x.
  const Vector3 expected(m * (a * a + c * c) / 12, m * (b * b + c * c) / 12, m * (a * a + b * b) / 12);
  EXPECT_LT((L.inertiaCom.diagonal() - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.maxCoeff());
  EXPECT_LT((L.inertiaCom - Matrix3(L.inertiaCom.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 1e-6 * expected.maxCoeff());
}

std::string errorOf(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    const Scenario s = loadScenarioString(text, "bad.yaml", sets);
    runController(s, findControllerSpec(s, "itsmc"), 0.01);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(UrdfScenario, MalformedUrdfKeysGiveOneLineNamingTheKey) {
  const std::string exo = "exo:\n  urdf: " + sourceFile("exos/shoulder_elbow_4dof.urdf").string() + "\n";
  const std::string cuffs =
      "cuffs:\n  upper_arm: {exo_link: upper_arm_cuff, segment: upper_arm, distance: 0.14}\n"
      "  forearm: {exo_link: forearm_cuff, segment: forearm, distance: 0.16}\n  handle: none\n";
  const struct {
    std::string text, what;
  } cases[] = {
      {"exo:\n  urdf: no_such.urdf\n", "bad.yaml:2:9: key 'exo.urdf': URDF file 'no_such.urdf' not found"},
      {exo + "  preset: anatomical\n", "key 'exo.preset': a URDF exo takes its geometry from its file"},
      {exo + "  joints:\n    wrist: {gear_ratio: 50}\n", "key 'exo.joints.wrist': the URDF chain has no joint 'wrist' (its joints: shoulder_flexion"},
      {exo + "  joints:\n    elbow_flexion: {gear_ratio: -1}\n", "key 'exo.joints.elbow_flexion.gear_ratio'"},
      {exo + "  joints:\n    elbow_flexion: {passive: true, torque_limit: 5}\n", "a passive joint has no drive"},
      {exo + "  links:\n    elbow_flexion_link: {inertia: mesh}\n", "needs either density"},
      {exo + "  links:\n    nowhere: {inertia: urdf}\n", "no moving link 'nowhere'"},
      {"exo:\n  joints: {a: {}}\n", "key 'exo.joints': expected exo.urdf with this key"},
      {exo, "cuff upper_arm: the exo has no frame 'upper_arm' (mount it with cuffs.upper_arm.exo_link, or remove it"},
      {exo + "cuffs:\n  upper_arm: {exo_link: nowhere, segment: upper_arm, distance: 0.14}\n  forearm: none\n  handle: none\n",
       "cuffs.upper_arm.exo_link: the exo has no link or frame 'nowhere'"},
      {exo + "cuffs:\n  upper_arm: {exo_link: upper_arm_cuff}\n  forearm: none\n  handle: none\n",
       "the initial posture of an exo of 4 joints cannot be copied"},
      {"exo:\n  urdf: " + sourceFile("exos/anatomical_self_aligning.urdf").string() + "\n",
       "cuff upper_arm: the exo has no frame 'upper_arm'"},
      {exo + "cuffs:\n  upper_arm: {segment: upper_arm}\n", "key 'cuffs.upper_arm': a cuff placed on a segment needs its distance"},
      {exo + "cuffs:\n  upper_arm: none\n  forearm: none\n  handle: none\n", "key 'cuffs': expected 1 to 4 cuffs, got 0"},
      {exo + cuffs + "nominal_model_errors: {upper_arm_length: 0.01}\n",
       "nominal_model_errors.upper_arm_length and forearm_length do not apply to a URDF exo"},
      {exo + cuffs + "nominal_model_errors: {joint_offset: [0, 0, 0, 0, 0]}\n",
       "key 'nominal_model_errors.joint_offset': expected a list of 4 numbers"},
      {exo + cuffs + "controllers: [{name: itsmc, params: {k1: [1, 2, 3]}}]\n", "key 'controllers[0].params.k1': expected a list of 4 numbers"},
  };
  for (const auto& c : cases) {
    const std::string e = errorOf(c.text);
    EXPECT_NE(e.find(c.what), std::string::npos) << "got: " << e << "\nexpected: " << c.what << "\nfor:\n" << c.text;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

}  // namespace
