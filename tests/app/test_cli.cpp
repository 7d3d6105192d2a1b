// End-to-end checks of the `exozero` program: its JSON output against the library computed
// independently in the test, and its errors (one line, non-zero exit).
#include <gtest/gtest.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <tuple>
#include <vector>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exo_model/exo_builder.h"
#include "exo_model/urdf_import.h"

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

TEST(Cli, KinematicsOfAUrdfChainMatchesItsTransformsWorkedByHand) {
  // base -> j1 (revolute about z, 0.1 m up) -> l1 -> j2 (prismatic along x, 0.3 m out) -> l2,
  // and a tool fixed 5 cm along y of l2 (merged into l2, still a frame).
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "exozero_cli_two_joint.urdf";
  std::ofstream(file) << R"(<robot name="two">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.1" upper="0.1" effort="50" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0 0.05 0"/></joint>
</robot>)";
  const double th = 0.7, d = 0.04, r = 0.3 + d, c = std::cos(th), sn = std::sin(th);
  const Result res = run("kinematics --exo " + file.string() + " --q 0.7,0.04 --json");
  ASSERT_EQ(res.status, 0) << res.out;
  const auto j = nlohmann::json::parse(res.out);
  const std::map<std::string, std::array<double, 3>> expected = {
      {"base", {0, 0, 0}}, {"l1", {0, 0, 0.1}}, {"l2", {r * c, r * sn, 0.1}},
      {"tool", {r * c - 0.05 * sn, r * sn + 0.05 * c, 0.1}}};
  ASSERT_EQ(j["frames"].size(), expected.size()) << res.out;
  for (const auto& [name, p] : expected)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(j["frames"][name][i].get<double>(), p[static_cast<std::size_t>(i)], 1e-15) << name;
  EXPECT_EQ(j["end_effector"]["frame"], "l2");
  // d p_l2 / d theta = z x (p - o_1), d p_l2 / d d = R_z(theta) x.
  const double J[3][2] = {{-r * sn, c}, {r * c, sn}, {0, 0}};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 2; ++col) EXPECT_NEAR(j["jacobian"][row][col].get<double>(), J[row][col], 1e-15);
  EXPECT_NEAR(j["spatial_jacobian"][2][0].get<double>(), 1.0, 1e-15);  // omega_z of the revolute joint
  EXPECT_NEAR(j["spatial_jacobian"][2][1].get<double>(), 0.0, 1e-15);  // a prismatic joint does not turn
  const Result wrong = run("kinematics --exo " + file.string() + " --q 0.7");
  EXPECT_NE(wrong.status, 0);
  EXPECT_NE(wrong.out.find("has 2 movable joints (j1, j2), got 1 numbers"), std::string::npos) << wrong.out;
  std::filesystem::remove(file);
}

TEST(Cli, InfoOfAUrdfPrintsTheChainTheReaderReads) {
  const std::string file = std::string(EXOZERO_SOURCE_DIR) + "/tests/exo_model/urdf/self_aligning_cuff.urdf";
  const Result r = run("info --exo " + file + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const exo::ExoChainDescription d = exo::readUrdfChain(file);
  ASSERT_EQ(j["joints"].size(), d.joints.size());
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    EXPECT_EQ(j["joints"][i]["name"], d.joints[i].name);
    EXPECT_EQ(j["joints"][i]["type"], exo::toString(d.joints[i].type));
    EXPECT_EQ(j["joints"][i]["limit"].is_null(), !d.joints[i].limit.has_value());
    EXPECT_EQ(j["links"][i]["mass_properties"]["mass"].get<double>(), d.links[i].inertia->mass);
  }
  EXPECT_EQ(j["joints"][2]["type"], "prismatic");   // the cuff's passive pair
  EXPECT_EQ(j["joints"][3]["type"], "continuous");
  EXPECT_EQ(j["frames"].size(), d.frames.size());
}

std::string readAll(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Cli, ExportUrdfRegeneratesTheShippedAnatomicalExoByteForByteAndReadsBack) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "exozero_cli_export_urdf";
  std::filesystem::remove_all(dir);
  const std::filesystem::path file = dir / "anatomical.urdf";
  const Result r = run("export-urdf --exo anatomical --out " + file.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find(file.string()), std::string::npos) << r.out;
  // The shipped file is this command's output (regenerate it with the same command).
  EXPECT_EQ(readAll(file), readAll(std::string(EXOZERO_SOURCE_DIR) + "/exos/anatomical.urdf"));
  // Written atomically: nothing else is left in the folder.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  const exo::ExoChainDescription d = exo::readUrdfChain(file);
  ASSERT_EQ(d.numJoints(), 5);
  for (const char* frame : {"upper_arm", "forearm", "handle", "end_effector"}) EXPECT_TRUE(d.findFrame(frame)) << frame;
  EXPECT_EQ(d.joints[3].X_PJ.p, exo::Vector3(0, -0.28, 0));  // the elbow, one upper arm below the shoulder
  EXPECT_EQ(d.joints[4].X_PJ.p, exo::Vector3::Zero());       // pronation turns about the forearm's axis

  // --subject: the subject's segment lengths (as `exozero human` reports them); a length option
  // overrides the subject's.
  const Result h = run("human --subject female05 --json");
  ASSERT_EQ(h.status, 0) << h.out;
  const auto hj = nlohmann::json::parse(h.out);
  const double Lu = hj["segments"]["upper_arm"]["length"].get<double>(), Lf = hj["segments"]["forearm"]["length"].get<double>();
  const std::filesystem::path fitted = dir / "female05.urdf";
  ASSERT_EQ(run("export-urdf --exo anatomical --subject female05 --out " + fitted.string()).status, 0);
  const exo::ExoChainDescription f = exo::readUrdfChain(fitted);
  EXPECT_EQ(f.joints[3].X_PJ.p, exo::Vector3(0, -Lu, 0));
  EXPECT_EQ(f.frames[static_cast<std::size_t>(*f.findFrame("handle"))].X_LF.p, exo::Vector3(0, -(Lf + 0.07), 0));
  ASSERT_EQ(run("export-urdf --exo anatomical --subject female05 --upper-arm-length 0.3 --out " + fitted.string()).status, 0);
  const exo::ExoChainDescription g = exo::readUrdfChain(fitted);
  EXPECT_EQ(g.joints[3].X_PJ.p, exo::Vector3(0, -0.3, 0));
  EXPECT_EQ(g.frames[static_cast<std::size_t>(*g.findFrame("handle"))].X_LF.p, exo::Vector3(0, -(Lf + 0.07), 0));
  std::filesystem::remove_all(dir);
}

TEST(Cli, BadInputGivesOneLineAndNonZeroExit) {
  for (const char* args : {"kinematics --exo anatomical --q 1,2,3", "kinematics --exo exo9000",
                           "exo-sim --exo-file /nonexistent.yaml", "exo-sim --duration -1",
                           "kinematics --exo /nonexistent.urdf --q 0", "info --exo /nonexistent.urdf"}) {
    const Result r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_FALSE(r.out.empty()) << args;
    // Exactly one line of diagnosis.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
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

TEST(Cli, EveryWrongOptionValueIsOneLineNamingTheOptionAndWhy) {
  // Issue 17: negative durations, unknown controllers, non-numeric lists, bad counts... each
  // exits non-zero with one line "exozero: error: OPTION: why" (also with --json).
  const std::string sc = kSource + "/scenarios/paper_scenario1.yaml";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"exo-sim --duration -1", "--duration: expected a number in (0, 3600] s, got -1"},
      {"exo-sim --duration abc --json", "--duration: expected a number, got 'abc'"},
      {"exo-sim --controller pid", "--controller"},
      {"compare " + sc + " --duration -2 --json", "--duration: expected a number in (0, 3600] s, got -2"},
      {"compare " + sc + " --controllers smc,pid", "--controllers: unknown controller 'pid'; expected a list of: none, gravity"},
      {"compare " + sc + " --threads 0", "--threads: expected a whole number >= 1, got 0"},
      {"run " + sc + " --controller itsmc,smc", "--controller: expected one controller, got 'itsmc,smc'"},
      {"sweep " + sc + " --subjects 2 --frequencies 1,x,2", "--frequencies: expected numbers separated by commas, got 'x'"},
      {"sweep " + sc + " --subjects 2 --frequencies 1,-2", "--frequencies: expected numbers > 0 Hz, got -2"},
      {"sweep " + sc + " --subjects 2 --cutoff 0", "--cutoff: expected a number > 0 Hz, got 0"},
      {"sweep " + sc + " --subjects 2 --seed -1 --json", "--seed: expected a whole number >= 0, got -1"},
      {"analyze /tmp --threshold -1", "--threshold: expected a number >= 0 N, got -1"},
      {"train x.yaml --updates 1.5", "--updates: expected a whole number, got '1.5'"},
      {"evaluate --scenarios " + sc + " --controllers itsmc,foo", "--controllers: unknown controller 'foo'"},
      {"mesh-inertia x.stl --density -3", "--density: expected a number > 0 kg/m^3, got -3"},
      {"tune --controller smc --out /tmp/x --evaluations 1", "--evaluations: expected a whole number >= 2, got 1"},
      {"tune --controller pid --out /tmp/x", "--controller"},
      {"tune --controller smc --out /tmp/x --per-joint each", "--per-joint"},
      {"export-gltf r --out x.glb --fps 0", "--fps: expected a number > 0 1/s, got 0"},
      {"export-urdf --exo seed-dh --out /tmp/x.urdf", "--exo: expected anatomical"},
      {"export-urdf --exo robot9 --out /tmp/x.urdf --upper-arm-length 0.3", "--exo: expected anatomical"},
      {"export-urdf --exo anatomical --out /tmp/x.urdf --upper-arm-length 0.9",
       "--upper-arm-length: expected a number in [0.15, 0.45] m, got 0.9"},
      {"export-urdf --exo anatomical --out /tmp/x.urdf --forearm-length x", "--forearm-length: expected a number, got 'x'"},
      {"compare " + sc + " --bogus", "--bogus"},
      {"run " + sc + " --output-period 0.0015",
       "--output-period 0.0015: key 'output.period': expected a whole multiple of control_period (0.001 s), got 0.0015 s"},
      {"compare " + sc + " --output-period abc", "--output-period abc: key 'output.period': expected a finite number, got 'abc'"},
  };
  for (const auto& [args, expect] : cases) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.out;
    EXPECT_EQ(r.out.rfind("exozero: error: ", 0), 0u) << args << ": " << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
  }
}

// Issue 33: --output-period thins the CSV rows, not the metrics (summary.json as without it).
TEST(Cli, OutputPeriodThinsTheCsvRowsNotTheMetrics) {
  const std::string sc = kSource + "/scenarios/paper_scenario1.yaml";
  const std::string a = ::testing::TempDir() + "exozero_output_period_a", b = ::testing::TempDir() + "exozero_output_period_b";
  for (const auto& d : {a, b}) std::filesystem::remove_all(d);
  ASSERT_EQ(run("run " + sc + " --controller itsmc --duration 0.2 --no-plots --out " + a).status, 0);
  ASSERT_EQ(run("run " + sc + " --controller itsmc --duration 0.2 --no-plots --output-period 0.02 --out " + b).status, 0);
  auto lines = [](const std::string& text) { return std::count(text.begin(), text.end(), '\n'); };
  EXPECT_EQ(lines(readText(a + "/itsmc.csv")), 1 + 201);
  EXPECT_EQ(lines(readText(b + "/itsmc.csv")), 1 + 11);  // t = 0, 0.02, ..., 0.2
  EXPECT_EQ(lines(readText(b + "/human_only.csv")), 1 + 11);
  const auto ja = nlohmann::json::parse(readText(a + "/summary.json")), jb = nlohmann::json::parse(readText(b + "/summary.json"));
  EXPECT_EQ(ja["controllers"]["itsmc"]["ISE"], jb["controllers"]["itsmc"]["ISE"]);
  EXPECT_EQ(ja["controllers"]["itsmc"]["cuffs"].dump(), jb["controllers"]["itsmc"]["cuffs"].dump());
  EXPECT_EQ(jb["scenario"]["output"]["period"], 0.02);
  for (const auto& d : {a, b}) std::filesystem::remove_all(d);
}

/// A scenario beside `policy` whose only controller is aitsmc with that policy file.
std::string writeAitsmcScenario(const std::filesystem::path& dir, const std::string& policy) {
  const std::string file = (dir / "aitsmc.yaml").string();
  std::ofstream(file) << "duration: 0.2\ncontrollers:\n  - {name: aitsmc, policy: " << policy << "}\n";
  return file;
}

// Issue 27 item 5: `scenario check` accepted an aitsmc policy file that was truncated, corrupt or
// had a wrong checksum, and `run` refused it only after the human-alone baseline had run. Now
// check refuses it naming the scenario key, and compare, sweep and evaluate refuse it before any
// run (no progress line) and before any output directory exists.
TEST(Cli, ABadPolicyFileIsRefusedByCheckAndBeforeAnyRunByCompareSweepAndEvaluate) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "exozero_bad_policy";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string good = readText(kSource + "/policies/aitsmc_default.policy");
  const std::string stored = good.substr(good.rfind(' ') + 1, 16);  // the checksum line's digits
  std::string truncated = good.substr(0, good.size() / 2), corrupt = good, wrongSum = good;
  if (truncated.back() == '\n') truncated.pop_back();  // cut inside a line
  corrupt[good.find("0x1.", good.find("\nparams ")) + 2] = '0';    // one parameter halved, near enough
  wrongSum[good.size() - 2] = good[good.size() - 2] == '0' ? '1' : '0';
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"truncated.policy", truncated, ": truncated (no final checksum line)"},
      {"corrupt.policy", corrupt, ": checksum mismatch (stored " + stored + ", computed "},
      {"wrong_sum.policy", wrongSum, ": checksum mismatch (stored " + wrongSum.substr(wrongSum.size() - 17, 16)}};
  // The positive control: the intact file passes the same check.
  std::ofstream(dir / "good.policy") << good;
  const Result ok = run("scenario check " + writeAitsmcScenario(dir, "good.policy"));
  EXPECT_EQ(ok.status, 0) << ok.out;
  for (const auto& [name, text, reason] : cases) {
    std::ofstream(dir / name) << text;
    const std::string sc = writeAitsmcScenario(dir, name);
    const std::string policy = "file '" + (dir / name).lexically_normal().string() + "'";  // as the reader names it
    // Line 3, the value of `policy:` (column counted in the line written above).
    const std::string line3 = "  - {name: aitsmc, policy: " + name + "}";
    const std::string where = fmt::format("{}:3:{}: key 'controllers[0].policy': ", sc, line3.find(name) + 1);
    const Result check = run("scenario check " + sc);
    EXPECT_EQ(check.status, 1) << check.out;
    EXPECT_EQ(check.out.rfind("exozero: error: " + where + policy + reason, 0), 0u) << check.out;
    EXPECT_EQ(std::count(check.out.begin(), check.out.end(), '\n'), 1) << check.out;
    const fs::path out = dir / "out";
    for (const std::string& cmd : {"compare " + sc + " --out " + out.string(),
                                   "run " + sc + " --out " + out.string(),
                                   "sweep " + sc + " --subjects 1 --out " + out.string(),
                                   "evaluate --scenarios " + sc + " --policy " + (dir / name).string() +
                                       " --controllers aitsmc --subjects 1 --no-presets --out " + out.string()}) {
      const Result r = run(cmd);
      EXPECT_EQ(r.status, 1) << cmd << ": " << r.out;
      // One line: the error. A run would have printed its progress line first (human_only, 1/1 ...).
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << cmd << ": " << r.out;
      EXPECT_EQ(r.out.rfind("exozero: error: ", 0), 0u) << cmd << ": " << r.out;
      EXPECT_NE(r.out.find(policy + reason), std::string::npos) << cmd << ": " << r.out;
      EXPECT_FALSE(fs::exists(out)) << cmd;
    }
  }
  fs::remove_all(dir);
}

// The default policy (aitsmc without a policy key) applies only where its pins match, else the
// fixed gains run; a default file that cannot be read is an error, not a silent fall-back.
TEST(Cli, AnUnreadableDefaultPolicyIsAnErrorNotTheFixedGains) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "exozero_bad_default_policy";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string good = readText(kSource + "/policies/aitsmc_default.policy");
  std::string truncated = good.substr(0, good.size() / 2);
  if (truncated.back() == '\n') truncated.pop_back();  // cut inside a line
  std::ofstream(dir / "truncated.policy") << truncated;
  const std::string sc = (dir / "aitsmc.yaml").string();
  std::ofstream(sc) << "name: default_policy\nduration: 0.2\ncontrollers: [aitsmc]\n";
  const std::string env = "EXOZERO_POLICY=" + (dir / "truncated.policy").string() + " ";
  const std::string cmd = env + EXOZERO_BINARY + " scenario check " + sc + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  EXPECT_EQ(WEXITSTATUS(pclose(pipe)), 1) << out;
  EXPECT_EQ(out, "exozero: error: scenario default_policy: aitsmc without a policy key uses the default gain policy, "
                 "which cannot be read: file '" + (dir / "truncated.policy").string() +
                 "': truncated (no final checksum line) (policy: fixed runs the fixed gains)\n");
  // The shipped default is readable: the same scenario checks.
  const Result r = run("scenario check " + sc);
  EXPECT_EQ(r.status, 0) << r.out;
  fs::remove_all(dir);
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

/// Columns of a CSV the program writes, by name without the unit ("cuff_forearm_fx [N]" ->
/// "cuff_forearm_fx").
std::map<std::string, std::vector<double>> readCsvColumns(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::istringstream header(line);
  for (std::string h; std::getline(header, h, ',');) names.push_back(h.substr(0, h.find(' ')));
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (std::size_t i = 0; i < names.size() && std::getline(row, cell, ','); ++i) cols[names[i]].push_back(std::stod(cell));
  }
  return cols;
}

/// hf_share as the analysis documents it, by a direct DFT (independent of the program's radix-2
/// FFT): the one-sided power of the Hann-windowed, mean-removed x, zero-padded to a power of two,
/// above the cut-off over every bin above 0 Hz.
double powerShareAbove(const std::vector<double>& x, double dt, double cutoffHz) {
  const std::size_t n = x.size();
  std::size_t m = 1;
  while (m < n) m <<= 1;
  double mean = 0;
  for (double v : x) mean += v / static_cast<double>(n);
  std::vector<double> y(n);
  for (std::size_t k = 0; k < n; ++k)
    y[k] = 0.5 * (1 - std::cos(2 * M_PI * static_cast<double>(k) / static_cast<double>(n - 1))) * (x[k] - mean);
  double total = 0, above = 0;
  for (std::size_t i = 1; i <= m / 2; ++i) {
    double re = 0, im = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double a = 2 * M_PI * static_cast<double>((i * k) % m) / static_cast<double>(m);
      re += y[k] * std::cos(a);
      im -= y[k] * std::sin(a);
    }
    const double power = re * re + im * im;
    total += power;
    if (static_cast<double>(i) / (static_cast<double>(m) * dt) > cutoffHz) above += power;
  }
  return above / total;
}

TEST(Cli, AnalyzeOfARunAgreesWithItsSummary) {
  const std::string out = ::testing::TempDir() + "exozero_cli_analyze";
  std::filesystem::remove_all(out);
  ASSERT_EQ(run("run " + kSource + "/scenarios/spastic_hold.yaml --controller none --duration 1.2 --no-plots --out " + out).status, 0);
  const Result a = run("analyze " + out + " --json --threshold 5 --cutoff 3 --no-plots");
  ASSERT_EQ(a.status, 0) << a.out;
  const auto j = nlohmann::json::parse(a.out);
  const auto s = nlohmann::json::parse(readText(out + "/summary.json"));
  const auto csv = readCsvColumns(readText(out + "/none.csv"));
  const std::vector<double>& t = csv.at("t");
  ASSERT_EQ(t.size(), 1201u);  // 1.2 s at 1 ms
  for (const char* c : {"upper_arm", "forearm", "handle"}) {
    // The CSV keeps 9 significant digits; the summary the full doubles.
    const double rms = s["controllers"]["none"]["cuffs"][c]["rms"].get<double>();
    EXPECT_NEAR(j["controllers"]["none"][c]["rms"].get<double>(), rms, 1e-7 * rms) << c;
    EXPECT_NEAR(j["controllers"]["none"][c]["peak"].get<double>(), s["controllers"]["none"]["cuffs"][c]["peak"].get<double>(), 1e-6) << c;
    // hf_share from the run's CSV (9 significant digits), by the direct DFT above.
    std::vector<double> mag;
    for (std::size_t k = 0; k < t.size(); ++k)
      mag.push_back(std::sqrt(std::pow(csv.at(std::string("cuff_") + c + "_fx")[k], 2) +
                              std::pow(csv.at(std::string("cuff_") + c + "_fy")[k], 2) +
                              std::pow(csv.at(std::string("cuff_") + c + "_fz")[k], 2)));
    const double share = powerShareAbove(mag, (t.back() - t.front()) / static_cast<double>(t.size() - 1), 3.0);
    std::printf("%s: hf_share %.9f, direct DFT of the CSV %.9f, difference %.2e\n", c, j["controllers"]["none"][c]["hf_share"].get<double>(), share, j["controllers"]["none"][c]["hf_share"].get<double>() - share);
    EXPECT_GT(share, 0.05) << c;  // measured 0.19-0.37: a share, neither 0 nor 1
    EXPECT_LT(share, 0.95) << c;
    EXPECT_NEAR(j["controllers"]["none"][c]["hf_share"].get<double>(), share, 1e-13) << c;  // measured 1e-15 to 5e-15
  }
  EXPECT_EQ(j["threshold"], 5.0);
  EXPECT_TRUE(std::filesystem::exists(out + "/analysis/analysis.json"));
  std::filesystem::remove_all(out);
}

}  // namespace

namespace {

// `bench world --json`: the default world's real-time factors and metric error, one entry per
// configuration with its integrator statistics and metric error, the Simbody floor and thread
// scaling. RK-Merson makes at least 5 dynamics evaluations per step (Merson's method has 5
// stages), which the bench counts from Simbody's realisations, not from its own bookkeeping.
TEST(Cli, BenchWorldJsonReportsTheDefaultWorldEveryConfigurationAndMersonsStages) {
  const Result r = run("bench world --quick --duration 0.05 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["default_realtime_factor"].get<double>(), 0.0);
  EXPECT_GT(j["default_realtime_factor_wall"].get<double>(), 0.0);
  EXPECT_GE(j["default_metric_error"].get<double>(), 0.0);
  EXPECT_LT(j["default_metric_error"].get<double>(), 5e-3);  // measured 5.5e-4
  for (const char* c : {"none", "gravity", "itsmc"})
    EXPECT_EQ(j["default_metrics"][c]["default"].size(), 4u) << c;  // ISE + three cuffs' RMS
  ASSERT_GE(j["configurations"].size(), 8u);
  // max |q - q_ref| after 0.05 s against Simbody dynamics with RK-Merson at 1e-9, per
  // configuration: about 10x the measured error (in the comments). The motor command held over
  // 5 or 10 ms is a modelling lever, not an integration error: it must show, above the 1 ms
  // command's error, and stay within 1e-2 rad.
  const std::map<std::string, double> bound = {
      {"full world/rk-merson", 3e-6},                     // 2.8e-7
      {"full world/rk3", 5e-5},                           // 5.3e-6
      {"full world/verlet", 2e-4},                        // 1.8e-5
      {"full world/semi-explicit-euler2", 5e-3},          // 4.6e-4
      {"full world/heun", 6e-5},                          // 5.6e-6
      {"full world, Simbody dynamics/heun", 6e-5},        // 5.6e-6
      {"full world/midpoint", 6e-5},                      // 6.0e-6
      {"full world, Simbody dynamics/midpoint", 6e-5},    // 6.0e-6
      {"full world/arkode-heun", 8e-4},                   // 7.3e-5
      {"full world, Simbody nominal/midpoint", 6e-5},     // 6.0e-6
      {"full world, motor command every 5 ms/midpoint", 1e-2},   // 2.0e-3
      {"full world, motor command every 10 ms/midpoint", 1e-2},  // 3.5e-3
      {"exo alone (F_e at the handle)/midpoint", 3e-5}};  // 2.3e-6
  std::map<std::string, double> err;
  bool sawMerson = false, sawMidpoint = false;
  for (const auto& c : j["configurations"]) {
    EXPECT_EQ(c["status"], "ok") << c["configuration"];
    EXPECT_GT(c["realtime_factor_cpu"].get<double>(), 0.0);
    const std::string key = c["configuration"].get<std::string>() + "/" + c["integrator"].get<std::string>();
    err[key] = c["error_rad"].get<double>();
    const auto b = bound.find(key);
    if (b == bound.end()) ADD_FAILURE() << "no error bound for configuration " << key;
    else EXPECT_LT(err[key], b->second) << key;
    if (c["integrator"] == "rk-merson" && c["accuracy"] == 1e-5 && c["strap_stiffness"] == "scenario") {
      sawMerson = true;
      EXPECT_GE(c["steps_per_period"].get<double>(), 1.0);
      EXPECT_GE(c["evaluations_per_period"].get<double>(), 5.0 * c["steps_per_period"].get<double>() - 1e-9);
    }
    if (c["integrator"] == "midpoint" && c["strap_stiffness"] == "scenario") {  // 2 stages per step
      sawMidpoint = true;
      EXPECT_GE(c["steps_per_period"].get<double>(), 1.0);
      EXPECT_GE(c["evaluations_per_period"].get<double>(), 2.0 * c["steps_per_period"].get<double>() - 1e-9);
    }
  }
  EXPECT_TRUE(sawMerson);
  EXPECT_TRUE(sawMidpoint);
  EXPECT_EQ(err.size(), bound.size());
  const double every1 = err["full world/midpoint"], every5 = err["full world, motor command every 5 ms/midpoint"],
               every10 = err["full world, motor command every 10 ms/midpoint"];
  EXPECT_GT(every5, 10 * every1);  // measured 2.0e-3 against 6.0e-6
  EXPECT_GT(every10, every5);      // measured 3.5e-3
  EXPECT_GT(j["simbody_floor"]["cpu_us_per_evaluation"].get<double>(), 0.0);
  ASSERT_EQ(j["thread_scaling"].size(), 2u);
  EXPECT_EQ(j["thread_scaling"][1]["threads"], 2);
}

// `bench mjcf`: the exo's bodies carry the parameter structs' masses and armatures, and the
// model has the human's 5 hinges, 3 cuff site pairs and 6 muscles on 6 tendons.
TEST(Cli, BenchMjcfCarriesTheDefaultWorldsMassesArmaturesAndMuscles) {
  const Result r = run("bench mjcf");
  ASSERT_EQ(r.status, 0) << r.out;
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t pos = r.out.find(what); pos != std::string::npos; pos = r.out.find(what, pos + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<joint name=\"exo_"), 5u);
  EXPECT_EQ(count("<joint name=\"human_"), 5u);
  EXPECT_EQ(count("<site name=\"exo_"), 3u);
  EXPECT_EQ(count("<site name=\"hum_"), 3u);
  EXPECT_EQ(count("<spatial name="), 6u);
  EXPECT_EQ(count("<muscle name="), 6u);
  // Exo link masses and armatures, read back from the XML, against makeExoParams.
  const exo::ExoParams p = exo::makeExoParams(exo::KinematicPreset::kAnatomical, 0.2817, 0.2689);
  double mass = 0, armature = 0, expectedMass = 0, expectedArmature = 0;
  for (std::size_t pos = r.out.find("<body name=\"exo_link"); pos != std::string::npos;
       pos = r.out.find("<body name=\"exo_link", pos + 1)) {
    const std::size_t a = r.out.find("armature=\"", pos) + 10, m = r.out.find("mass=\"", pos) + 6;
    armature += std::stod(r.out.substr(a));
    mass += std::stod(r.out.substr(m));
  }
  for (int k = 0; k < exo::kNumJoints; ++k) {
    expectedMass += p.links[static_cast<std::size_t>(k)].mass;
    expectedArmature += p.actuators[static_cast<std::size_t>(k)].reflectedInertia();
  }
  EXPECT_NEAR(mass, expectedMass, 1e-9);
  EXPECT_NEAR(armature, expectedArmature, 1e-9);
  EXPECT_NE(r.out.find("</mujoco>"), std::string::npos);
}

}  // namespace
