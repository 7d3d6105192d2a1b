// The scenario loader: the shipped files load with the paper's numbers, and malformed files give
// one line naming the file, the line and the key.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "scenarios/format/scenario.h"
#include "scenarios/format/time_function.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;

std::vector<fs::path> shippedScenarios() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(EXOZERO_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ScenarioLoader, ShipsThePaperScenariosAndTheyLoad) {
  const auto files = shippedScenarios();
  ASSERT_GE(files.size(), 3u);
  for (const auto& f : files) EXPECT_NO_THROW(loadScenario(f)) << f;
}

TEST(ScenarioLoader, PaperScenario1KeepsThePapersNumbers) {
  const Scenario s = loadScenario(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "paper_scenario1.yaml");
  const InitialState init = resolveInitialState(s);
  const exo::Vector5 q0(0.9, 0.7, -0.1, 1.47, 0.1), qd0(-0.4, 0.6, -1.5, -1.5, 1.0);
  EXPECT_LT((init.q - q0).norm(), 1e-15);
  EXPECT_LT((init.qdot - qd0).norm(), 1e-15);
  for (bool c : init.clipped) EXPECT_FALSE(c);
  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_EQ(s.disturbances[0].body, "human_hand");
  // F_e(t) = [sin t step(t-2), 0.1 cos t step(t-1), 0.2 sin t step(t)] at t = 0.5, 1.5, 2.5 s.
  for (double t : {0.5, 1.5, 2.5}) {
    const double want[3] = {t >= 2 ? std::sin(t) : 0.0, t >= 1 ? 0.1 * std::cos(t) : 0.0, 0.2 * std::sin(t)};
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(TimeFunction(s.disturbances[0].force[static_cast<std::size_t>(i)])(t), want[i], 1e-15) << t;
  }
  EXPECT_DOUBLE_EQ(s.duration, 10.0);
  EXPECT_DOUBLE_EQ(s.controlPeriod, 0.001);
  EXPECT_DOUBLE_EQ(s.policyPeriod, 0.010);
  EXPECT_EQ(s.controllers.size(), 6u);
  EXPECT_DOUBLE_EQ(s.paperTable.at("smc").ise, 3.6057);
}

TEST(ScenarioLoader, PaperScenario2ClipsTheElbowIntoItsRange) {
  const Scenario s = loadScenario(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "paper_scenario2.yaml");
  const InitialState init = resolveInitialState(s);
  // neutral + offset = [0.1, 1.1, 0.4, -0.13, 1.1]; the exo elbow range starts at 0.
  EXPECT_NEAR(init.q[3], 0.0, 1e-15);
  EXPECT_TRUE(init.clipped[3]);
  EXPECT_NEAR(init.q[1], 1.1, 1e-15);
  EXPECT_LT((init.qdot - exo::Vector5(-0.4, 0.8, 0.4, -1.7, 1.1)).norm(), 1e-15);
}

TEST(TimeFunction, HelpersAndErrors) {
  EXPECT_EQ(TimeFunction("step(t-1)")(1.0), 1.0);
  EXPECT_EQ(TimeFunction("step(t-1)")(0.999), 0.0);
  EXPECT_DOUBLE_EQ(TimeFunction("ramp(t-1)")(3.0), 2.0);
  EXPECT_EQ(TimeFunction("ramp(t-1)")(0.5), 0.0);
  EXPECT_EQ(TimeFunction("pulse(t-1, 0.5)")(1.2), 1.0);
  EXPECT_EQ(TimeFunction("pulse(t-1, 0.5)")(1.5), 0.0);
  EXPECT_THROW(TimeFunction("sin(t"), exo::Error);
  EXPECT_THROW(TimeFunction("stp(t)"), exo::Error);
  EXPECT_THROW(TimeFunction("x + t"), exo::Error);
}

// Each malformed file: the error is one line with the file, the 1-based line and the key.
struct Bad {
  const char* text;
  int line;
  const char* key;
  const char* what;
};

TEST(ScenarioLoader, MalformedFilesNameFileLineAndKey) {
  const Bad cases[] = {
      {"duration: 1\ndurration: 2\n", 2, "durration", "unknown key"},
      {"duration: fast\n", 1, "duration", "expected a finite number"},
      {"duration: -1\n", 1, "duration", "expected a number in"},
      {"control_period: 0.001\npolicy_period: 0.0001\n", 2, "policy_period", "control_period"},
      {"initial_state:\n  qdot: [1, 2, 3]\n", 2, "initial_state.qdot", "list of 5 numbers"},
      {"initial_state:\n  q_offset: [0, 0, 0, 0, zero]\n", 2, "initial_state.q_offset[4]", "number"},
      {"disturbances:\n  - body: human_hand\n    force: [\"sin(t)*stp(t-2)\", \"0\", \"0\"]\n", 3,
       "disturbances[0].force[0]", "bad expression"},
      {"disturbances:\n  - body: human_head\n    force: [\"0\", \"0\", \"0\"]\n", 2,
       "disturbances[0].body", "expected one of"},
      {"disturbances:\n  - force: [\"0\", \"0\"]\n", 2, "disturbances[0].force", "3 expressions"},
      {"controllers:\n  - smc\n  - name: itsmc\n    params: {alpha1: 5, gama: 0.5}\n", 4,
       "controllers[1].params.gama", "unknown key"},
      {"controllers:\n  - name: itsmc\n    params:\n      k3: 0.5\n", 4, "controllers[0].params.k3",
       "expected a number in [1, 10]"},
      {"controllers: [smc, pid]\n", 1, "controllers[1]", "unknown controller 'pid'"},
      {"task:\n  - sinusoid: {joint: knee, amplitude: 0.1, frequency: 1, duration: 1}\n", 2,
       "task[0].sinusoid.joint", "joint name"},
      {"subject: giant\n", 1, "subject", "subject preset"},
      {"exo: {preset: seed-dh}\n", 1, "exo.preset", "anatomical"},
      {"paper_table:\n  rows:\n    pid: {ISE: 1, ITSE: 1, CE: 1, ACM: 1}\n", 3, "paper_table.rows.pid",
       "unknown controller 'pid'"},
      {"integrator:\n  kind: rk-merson\n  dynamics: recursive\n", 3, "integrator.dynamics",
       "heun or midpoint only, not rk-merson"},
      {"integrator: {kind: midpoint, dynamics: mujoco}\n", 1, "integrator.dynamics", "expected one of"},
  };
  for (const Bad& b : cases) {
    try {
      loadScenarioString(b.text, "bad.yaml");
      ADD_FAILURE() << "no error for:\n" << b.text;
    } catch (const exo::Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_EQ(msg.rfind(fmt::format("bad.yaml:{}:", b.line), 0), 0u) << msg;
      EXPECT_NE(msg.find(fmt::format("key '{}'", b.key)), std::string::npos) << msg;
      EXPECT_NE(msg.find(b.what), std::string::npos) << msg;
    }
  }
}

TEST(ScenarioLoader, DynamicsKeyChoosesTheEngine) {
  EXPECT_EQ(loadScenarioString("duration: 1\n", "a.yaml").dynamics, "");  // by the integrator
  EXPECT_EQ(loadScenarioString("integrator: {kind: midpoint, dynamics: simbody}\n", "b.yaml").dynamics, "simbody");
  EXPECT_EQ(loadScenarioString("integrator: {kind: heun, dynamics: recursive}\n", "c.yaml").dynamics, "recursive");
}

TEST(ScenarioLoader, MissingFileIsAnError) {
  EXPECT_THROW(loadScenario("/nonexistent/scenario.yaml"), exo::Error);
}

}  // namespace
