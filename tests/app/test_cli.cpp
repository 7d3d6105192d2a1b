// End-to-end checks of the `exozero` program: its JSON output against the library computed
// independently in the test, and its errors (one line, non-zero exit).
#include <gtest/gtest.h>

#include <array>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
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

std::string readText(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kSource = EXOZERO_SOURCE_DIR;

TEST(Cli, SetErrorsNameTheSetAndLeaveNoOutput) {
  const std::string out = ::testing::TempDir() + "exozero_set_error_run";
  std::filesystem::remove_all(out);
  const Result r = run("run " + kSource + "/scenarios/paper_scenario1.yaml --set duration=0.2 --set "
                       "cuffs.forearm.stiffness=[4000,4000] --out " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "exozero: error: --set cuffs.forearm.stiffness=[4000,4000]: key 'cuffs.forearm.stiffness': "
                   "expected a list of 3 numbers, got a list of 2\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Cli, SweepResumesToTheSameSummaryAndAnalyzeReadsIt) {
  const std::string out = ::testing::TempDir() + "exozero_cli_sweep";
  std::filesystem::remove_all(out);
  const std::string cmd = "sweep " + kSource + "/scenarios/elbow_sinusoid_1hz.yaml --subjects 3 --seed 4 "
                          "--controllers none --set duration=0.3 --threads 2 --out " + out;
  EXPECT_NE(run(cmd + " --resume").status, 0);  // nothing to resume yet
  const Result first = run(cmd);
  ASSERT_EQ(first.status, 0) << first.out;
  EXPECT_NE(first.out.find("sweep: 3/3 subjects"), std::string::npos) << first.out;  // plain progress lines
  const std::string summary = readText(out + "/summary.json");
  // As if killed after two subjects: one checkpoint and the final outputs missing.
  std::filesystem::remove(out + "/checkpoints/job_00001.json");
  std::filesystem::remove(out + "/summary.json");
  const Result second = run(cmd + " --resume");
  ASSERT_EQ(second.status, 0) << second.out;
  EXPECT_NE(second.out.find("(2 resumed)"), std::string::npos) << second.out;
  EXPECT_EQ(readText(out + "/summary.json"), summary);
  const auto csv = readText(out + "/subjects.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 subjects x 1 controller

  const Result a = run("analyze " + out + " --json --no-plots");
  ASSERT_EQ(a.status, 0) << a.out;
  const auto j = nlohmann::json::parse(a.out.substr(a.out.find('{')));
  EXPECT_EQ(j["kind"], "sweep");
  EXPECT_EQ(j["correlations"]["none"]["forearm"]["rms"]["body_mass"]["n"], 3);
  std::filesystem::remove_all(out);
}

TEST(Cli, AnalyzeOfARunAgreesWithItsSummary) {
  const std::string out = ::testing::TempDir() + "exozero_cli_analyze";
  std::filesystem::remove_all(out);
  ASSERT_EQ(run("run " + kSource + "/scenarios/spastic_hold.yaml --controller none --duration 1.2 --no-plots --out " + out).status, 0);
  const Result a = run("analyze " + out + " --json --threshold 5 --cutoff 3 --no-plots");
  ASSERT_EQ(a.status, 0) << a.out;
  const auto j = nlohmann::json::parse(a.out);
  const auto s = nlohmann::json::parse(readText(out + "/summary.json"));
  for (const char* c : {"upper_arm", "forearm", "handle"}) {
    // The CSV keeps 9 significant digits; the summary the full doubles.
    const double rms = s["controllers"]["none"]["cuffs"][c]["rms"].get<double>();
    EXPECT_NEAR(j["controllers"]["none"][c]["rms"].get<double>(), rms, 1e-7 * rms) << c;
    EXPECT_NEAR(j["controllers"]["none"][c]["peak"].get<double>(), s["controllers"]["none"]["cuffs"][c]["peak"].get<double>(), 1e-6) << c;
    EXPECT_GE(j["controllers"]["none"][c]["hf_share"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["threshold"], 5.0);
  EXPECT_TRUE(std::filesystem::exists(out + "/analysis/analysis.json"));
  std::filesystem::remove_all(out);
}

}  // namespace
