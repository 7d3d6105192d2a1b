// The scenario format beyond the basics: subjects (preset, population, file, params), cuffs,
// sensors, exo-only mode, `--set` overrides with their errors, and the round trip: the resolved
// scenario written to summary.json re-runs to bit-identical numbers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/format/scenario.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;
using nlohmann::json;

fs::path scenarioFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / name; }

std::string errorOf(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    loadScenarioString(text, "bad.yaml", sets);
  } catch (const exo::Error& e) {
    return e.what();
  }
  return "no error";
}

struct Bad {
  const char* text;
  int line;
  const char* key;
  const char* what;
};

// Each new key wrong in turn: one line, the file, the 1-based line, the key, what was expected.
TEST(ScenarioFormat, MalformedNewKeysNameFileLineAndKey) {
  const Bad cases[] = {
      {"subject:\n  population: {seed: 1}\n", 2, "subject.population", "missing required key 'index'"},
      {"subject:\n  population: {seed: 1, index: -2}\n", 2, "subject.population.index", "integer in"},
      {"subject:\n  population: {seed: 1, index: 0, spasticity_probability: 2}\n", 2,
       "subject.population.spasticity_probability", "[0, 1]"},
      {"subject: {file: no_such_subject.yaml}\n", 1, "subject.file", "not found"},
      {"subject: {file: a.yaml, population: {seed: 1, index: 0}}\n", 1, "subject", "exactly one of"},
      {"subject:\n  params: {sex: male, body_mass: 500, height: 1.8}\n", 2, "subject.params.body_mass", "[20, 250]"},
      {"cuffs:\n  wrist: {stiffness: 3000}\n", 2, "cuffs.wrist", "a new cuff needs exo_link, segment and distance"},
      {"cuffs:\n  forearm:\n    stiffness: [3000, 3000]\n", 3, "cuffs.forearm.stiffness", "list of 3 numbers"},
      {"cuffs:\n  forearm:\n    stiffness: [3000, -1, 3000]\n", 3, "cuffs.forearm.stiffness[1]", "expected a number in"},
      {"cuffs:\n  forearm: {damping: lots}\n", 2, "cuffs.forearm.damping", "finite number"},
      {"cuffs:\n  handle: {model: quadratic}\n", 2, "cuffs.handle.model", "linear, exponential"},
      {"cuffs:\n  handle: {free_play: 0.2}\n", 2, "cuffs.handle.free_play", "[0, 0.05] m"},
      {"cuffs:\n  upper_arm: {rotational_stiffness: -5}\n", 2, "cuffs.upper_arm.rotational_stiffness", "N m/rad"},
      {"sensors:\n  encoder: {resolution: -1}\n", 2, "sensors.encoder.resolution", "rad"},
      {"sensors:\n  encoder: {velocity_cuttoff: 100}\n", 2, "sensors.encoder.velocity_cuttoff", "unknown key"},
      {"sensors:\n  load_cell:\n    bias: [0, 0, 0]\n", 3, "sensors.load_cell.bias", "list of 6 numbers"},
      {"sensors:\n  load_cell: {delay: 1}\n", 2, "sensors.load_cell.delay", "[0, 0.1] s"},
      {"sensors:\n  load_cell: {force_noise: -1}\n", 2, "sensors.load_cell.force_noise", "N"},
      {"mode: replay\n", 1, "mode", "cosim, exo_only"},
      {"exo: {preset: seed-dh}\n", 1, "exo.preset", "mode: exo_only"},
      {"mode: exo_only\nexo: {preset: seed-dh, upper_arm_length: 0.3}\n", 2, "exo.upper_arm_length", "seed-dh"},
      {"mode: exo_only\ndisturbances:\n  - body: human_hand\n    force: [\"0\", \"0\", \"0\"]\n", 3,
       "disturbances[0].body", "exo body"},
      {"mode: exo_only\ncuffs: {forearm: {stiffness: 3000}}\n", 2, "cuffs", "no cuffs"},
      {"mode: exo_only\ntask:\n  - hold: 1\n", 3, "task", "no task"},  // the list starts on line 3
  };
  for (const Bad& b : cases) {
    const std::string msg = errorOf(b.text);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(fmt::format("bad.yaml:{}:", b.line), 0), 0u) << b.text << " -> " << msg;
    EXPECT_NE(msg.find(fmt::format("key '{}'", b.key)), std::string::npos) << b.text << " -> " << msg;
    EXPECT_NE(msg.find(b.what), std::string::npos) << b.text << " -> " << msg;
  }
}

// Inputs the loader's fuzz target found: each is a one-line exo::Error, not another exception.
TEST(ScenarioFormat, FuzzFindingsAreOneLineErrors) {
  const std::pair<std::string, std::string> cases[] = {
      {"duration: 1\n? [a, b]\n: 2\n", "bad.yaml:2:3: expected a key name (UTF-8 text), got a list of 2"},
      {"name: caf\xe9\n", "bad.yaml:1: not valid UTF-8"},
      {"name: \"a\\_b\"\n", "bad.yaml:1:7: key 'name': yaml-cpp and the YAML 1.2 grammar read this node differently"},
      {"subject: |\n  male\n  50\n", "bad.yaml:1:10: key 'subject': expected a subject preset"},
  };
  for (const auto& [text, want] : cases) {
    const std::string msg = errorOf(text);
    EXPECT_EQ(msg.rfind(want, 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(ScenarioFormat, SubjectFormsGiveTheSameParamsAsHumanModel) {
  const Scenario p = loadScenarioString("subject:\n  population: {seed: 7, index: 3}\n", "s.yaml");
  ASSERT_TRUE(p.subjectParams);
  EXPECT_TRUE(*p.subjectParams == exo::human::PopulationSampler(7).sample(3));
  EXPECT_EQ(p.subject, "sample:7:3");
  const Scenario spastic = loadScenarioString(
      "subject:\n  population: {seed: 7, index: 3, spasticity_probability: 1}\n", "s.yaml");
  EXPECT_TRUE(spastic.subjectParams->reflex.enabled);
  // A file relative to the scenario file.
  const Scenario f = loadScenario(scenarioFile("spastic_hold.yaml"));
  EXPECT_TRUE(*f.subjectParams ==
              exo::human::loadSubjectFile(scenarioFile("subjects/spastic_male50.yaml")));
  const Scenario preset = loadScenarioString("subject: female05\n", "s.yaml");
  EXPECT_FALSE(preset.subjectParams);
  EXPECT_TRUE(resolveSubject(preset) == exo::human::makeSubject("female05"));
}

TEST(ScenarioFormat, CuffsAndSensorsReachTheParameterStructs) {
  const Scenario s = loadScenarioString(
      "cuffs:\n  forearm: {stiffness: [4000, 3500, 2000], damping: 40, rotational_stiffness: 6,\n"
      "            rotational_damping: 0.1, model: exponential, exponential_scale: 0.02, free_play: 0.002}\n"
      "sensors:\n  encoder: {resolution: 1.0e-4, velocity_cutoff: 100}\n"
      "  load_cell: {force_noise: 0.5, torque_noise: 0.01, bias: [0, 0, 0, 1, 0, -1], bandwidth: 200, delay: 0.002}\n",
      "s.yaml");
  const auto& fa = s.straps[1];
  ASSERT_EQ(fa.name, "forearm");
  EXPECT_EQ(fa.stiffness, exo::Vector3(4000, 3500, 2000));
  EXPECT_EQ(fa.damping, exo::Vector3::Constant(40));
  EXPECT_EQ(fa.rotationalStiffness, exo::Vector3::Constant(6));
  EXPECT_EQ(fa.rotationalDamping, 0.1);
  EXPECT_EQ(fa.model, exo::coupling::StrapModel::kExponential);
  EXPECT_EQ(fa.exponentialScale, 0.02);
  EXPECT_EQ(fa.freePlay, 0.002);
  EXPECT_EQ(s.straps[0].stiffness, exo::coupling::defaultStraps()[0].stiffness);  // untouched
  EXPECT_EQ(s.sensors.encoder.resolution, 1e-4);
  EXPECT_EQ(s.sensors.encoder.velocityCutoffHz, 100);
  EXPECT_EQ(s.sensors.loadCell.forceNoiseSd, 0.5);
  EXPECT_EQ(s.sensors.loadCell.torqueNoiseSd, 0.01);
  EXPECT_EQ(s.sensors.loadCell.bias[3], 1);
  EXPECT_EQ(s.sensors.loadCell.bias[5], -1);
  EXPECT_EQ(s.sensors.loadCell.bandwidthHz, 200);
  EXPECT_EQ(s.sensors.loadCell.delay, 0.002);
}

TEST(ScenarioFormat, SetOverridesAnyKeyByDottedPath) {
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"),
                                  {"duration=2", "cuffs.forearm.stiffness=[4000,4000,4000]", "task.0.hold=3",
                                   "controllers=[gravity, smc]", "controllers[1]=itsmc", "subject={population: {seed: 1, index: 2}}",
                                   "sensors.load_cell.force_noise=0.2", "duration=3"});
  EXPECT_EQ(s.duration, 3.0);  // the last --set of a key wins
  EXPECT_EQ(s.straps[1].stiffness, exo::Vector3::Constant(4000));
  EXPECT_EQ(s.task.at(0).duration, 3.0);
  ASSERT_EQ(s.controllers.size(), 2u);
  EXPECT_EQ(s.controllers.at(1).name, "itsmc");
  EXPECT_EQ(s.subject, "sample:1:2");
  EXPECT_EQ(s.sensors.loadCell.forceNoiseSd, 0.2);
}

TEST(ScenarioFormat, SetErrorsNameTheSetNotTheFile) {
  const std::string base = "duration: 1\ntask:\n  - hold: 1\n";
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"duration=-2"}, "--set duration=-2: key 'duration': expected a number in [0.001, 3600] s, got -2"},
      {{"durration=2"}, "--set durration=2: key 'durration': unknown key"},
      {{"cuffs.forearm.stiffness=[1,2]"}, "--set cuffs.forearm.stiffness=[1,2]: key 'cuffs.forearm.stiffness': expected a list of 3 numbers"},
      {{"cuffs.wrist.stiffness=3000"}, "--set cuffs.wrist.stiffness=3000: key 'cuffs.wrist': a new cuff needs exo_link, segment and distance"},
      {{"task.3.hold=2"}, "--set task.3.hold=2: key 'task' is not a list with an entry 3"},
      {{"duration.x=2"}, "--set duration.x=2: key 'duration' is not a map"},
      {{"nodelimiter"}, "--set nodelimiter: expected KEY=VALUE"},
      {{"duration=[1, 2"}, "--set duration=[1, 2: YAML syntax error in the value"},
  };
  for (const auto& [sets, want] : cases) {
    const std::string msg = errorOf(base, sets);
    EXPECT_EQ(msg.rfind(want, 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // An error elsewhere in the file still names the file.
  EXPECT_EQ(errorOf("duration: 1\nseed: x\n", {"duration=2"}).rfind("bad.yaml:2:", 0), 0u);
}

// The resolved scenario (toJson, as in summary.json) is a scenario document: loading it gives
// the same resolved form and a run of it gives bit-identical metrics.
TEST(ScenarioFormat, ResolvedScenarioReRunsToBitIdenticalMetrics) {
  for (const auto& [file, sets] : std::vector<std::pair<const char*, std::vector<std::string>>>{
           {"paper_scenario1.yaml",
            {"subject={population: {seed: 3, index: 1}}", "cuffs.forearm.stiffness=[4000,3000,2500]",
             "cuffs.handle.model=exponential", "sensors.load_cell.force_noise=0.3", "sensors.load_cell.delay=0.002",
             "sensors.encoder.velocity_cutoff=150", "controllers=[{name: itsmc, params: {alpha1: 1.5, k1: [0.2, 0.2, 0.2, 0.3, 0.1]}}]"}},
           {"spastic_hold.yaml", {}},
           {"paper_scenario2_exo_only.yaml", {"controllers=[smc]"}}}) {
    const Scenario a = loadScenario(scenarioFile(file), sets);
    const json resolved = toJson(a);
    const Scenario b = loadScenarioString(resolved.dump(), "summary.json");
    EXPECT_EQ(toJson(b), resolved) << file;
    const ControllerSpec ca = a.controllers.front(), cb = b.controllers.front();
    const RunResult ra = runController(a, ca, 0.3), rb = runController(b, cb, 0.3);
    const RunResult ha = runHumanOnly(a, 0.3), hb = runHumanOnly(b, 0.3);
    json sa = calcRunSummary(ra, ha), sb = calcRunSummary(rb, hb);
    sa.erase("wall_time");
    sb.erase("wall_time");
    EXPECT_EQ(sa.dump(), sb.dump()) << file;
    ASSERT_EQ(ra.series.t.size(), rb.series.t.size());
    for (std::size_t k = 0; k < ra.series.t.size(); ++k) ASSERT_EQ(ra.series.tauTrue[k], rb.series.tauTrue[k]) << file << k;
  }
}

}  // namespace
