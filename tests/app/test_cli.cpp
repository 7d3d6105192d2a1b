// End-to-end checks of the `exozero` program: its JSON output against the library computed
// independently in the test, and its errors (one line, non-zero exit).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "exo_model/exo_builder.h"

namespace {

struct Result {
  int status;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(EXOZERO_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int rc = pclose(pipe);
  return {WEXITSTATUS(rc), out};
}

TEST(Cli, KinematicsJsonMatchesTheLibrary) {
  const Result r = run("kinematics --exo seed-dh --q 0.4,0.4,-0.1,-0.1,0.1 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["preset"], "seed-dh");
  ASSERT_EQ(j["frames"].size(), 5u);
  ASSERT_EQ(j["jacobian"].size(), 3u);
  ASSERT_EQ(j["jacobian"][0].size(), 5u);

  const exo::ExoParams p = exo::makeExoParams(exo::KinematicPreset::kSeedDh);
  exo::ExoSystem sys(p);
  SimTK::State s = sys.defaultState();
  exo::Vector5 q;
  q << 0.4, 0.4, -0.1, -0.1, 0.1;
  sys.exo().setQ(s, q);
  sys.system().realize(s, SimTK::Stage::Position);
  const exo::Vector3 ee = sys.exo().findFrameOrigin(s, "end_effector");
  const exo::Matrix35 J = sys.exo().calcStationJacobian(s, 4, exo::Vector3::Zero());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(j["end_effector"][i].get<double>(), ee[i], 1e-15);
    for (int c = 0; c < 5; ++c) EXPECT_NEAR(j["jacobian"][i][c].get<double>(), J(i, c), 1e-15);
  }
}

TEST(Cli, BadInputGivesOneLineAndNonZeroExit) {
  for (const char* args : {"kinematics --exo anatomical --q 1,2,3", "kinematics --exo exo9000",
                           "exo-sim --exo-file /nonexistent.yaml", "exo-sim --duration -1"}) {
    const Result r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_FALSE(r.out.empty()) << args;
    // One line of diagnosis (CLI11 may add a "Run with --help" hint line).
    EXPECT_LE(std::count(r.out.begin(), r.out.end(), '\n'), 2) << args << ": " << r.out;
  }
  const Result r = run("exo-sim --exo-file /nonexistent.yaml");
  EXPECT_NE(r.out.find("/nonexistent.yaml: file not found"), std::string::npos) << r.out;
}

TEST(Cli, ExoSimIsDeterministic) {
  const char* args = "exo-sim --exo anatomical --q 0.5,0.3,0,1.57,0 --qdot 0,0,0,0,0 --duration 0.2 --json";
  auto strip = [](std::string s) {  // the wall-clock real-time factor legitimately differs
    auto j = nlohmann::json::parse(s);
    j.erase("realtime_factor");
    return j.dump();
  };
  const Result a = run(args), b = run(args);
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_EQ(strip(a.out), strip(b.out));
}

TEST(Cli, CompareJsonHasEveryListedController) {
  const Result r = run(std::string("compare ") + EXOZERO_SOURCE_DIR +
                       "/scenarios/paper_scenario1.yaml --controllers none,gravity --duration 0.2 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["controllers"].size(), 2u);
  EXPECT_EQ(j["controllers"]["gravity"]["status"], "ok");
  // u = 0 for `none`: no control energy, no chattering.
  EXPECT_EQ(j["controllers"]["none"]["CE"].get<double>(), 0.0);
  EXPECT_EQ(j["controllers"]["none"]["chattering"].get<double>(), 0.0);
}

TEST(Cli, ScenarioErrorsAreOneLineWithFileLineAndKey) {
  const std::string file = ::testing::TempDir() + "exozero_bad_scenario.yaml";
  FILE* f = std::fopen(file.c_str(), "w");
  std::fputs("duration: 2\ncontrollers: [smc, pid]\n", f);
  std::fclose(f);
  for (const std::string& cmd : {"scenario check " + file, "compare " + file}) {
    const Result r = run(cmd);
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(r.out, "exozero: error: " + file + ":2:20: key 'controllers[1]': unknown controller "
                     "'pid'; expected one of: none, gravity, smc, itsmc, aitsmc, passivity\n") << cmd;
  }
  std::remove(file.c_str());
}

}  // namespace
