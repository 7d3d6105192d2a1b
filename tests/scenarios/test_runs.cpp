// Runs on the co-simulation world: every shipped scenario runs, `compare` writes a complete
// summary atomically, and the same scenario twice gives identical numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "scenarios/experiments/compare.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;
using nlohmann::json;

fs::path scenarioFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / name; }

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(ScenarioRuns, EveryShippedScenarioRunsOneSecondWithGravityCompensation) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(EXOZERO_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = loadScenario(e.path());
    names.insert(s.name);
    const RunResult r = runController(s, findControllerSpec(s, "gravity"), 1.0);
    EXPECT_EQ(r.status, "ok") << e.path() << ": " << r.message;
    ASSERT_EQ(r.series.t.size(), 1001u) << e.path();
    EXPECT_NEAR(r.series.t.back(), 1.0, 1e-9);
    for (const auto& tau : r.series.tauTrue) ASSERT_TRUE(tau.allFinite());
    // Aligned start (docs/architecture.md "The run path"): same q and q', straps at rest at q(0), so no cuff
    // force and no interaction torque at t = 0.
    if (s.exoUrdf) {  // a URDF exo: its posture is solved, its residual spring force is what the cuffs start with
      ASSERT_TRUE(r.initialPosture.has_value()) << e.path();
      ASSERT_EQ(r.series.cuffNames.size(), s.straps.size()) << e.path();
      for (std::size_t c = 0; c < s.straps.size(); ++c)
        EXPECT_NEAR(r.series.cuffForce[c].front().norm(), r.initialPosture->force[c], 1e-6 * (1 + r.initialPosture->force[c]))
            << e.path() << " cuff " << c;
      EXPECT_EQ(r.series.exoJoints, s.exoUrdfParams->jointNames) << e.path();
      continue;
    }
    for (const auto& f : r.series.cuffForce) EXPECT_LT(f.front().norm(), 1e-9) << e.path();
    EXPECT_LT(r.series.tauTrue.front().norm(), 1e-9) << e.path();
    if (s.mode == RunMode::kCoSimulation) {
      EXPECT_LT((r.series.exoQ.front() - r.series.humanQ.front()).norm(), 1e-12) << e.path();
      EXPECT_EQ(r.series.cuffNames.size(), 3u) << e.path();
    } else {  // the exo alone: no cuffs; E = J^T F_e is nonzero once F_e is
      EXPECT_TRUE(r.series.cuffNames.empty()) << e.path();
      double peak = 0;
      for (const auto& tau : r.series.tauTrue) peak = std::max(peak, tau.norm());
      EXPECT_GT(peak, 1e-3) << e.path();
    }
  }
  // The scenarios issue #8 asks for.
  for (const char* n : {"paper_scenario1", "paper_scenario2", "paper_scenario1_exo_only", "paper_scenario2_exo_only",
                        "elbow_sinusoid_0p5hz", "elbow_sinusoid_1hz", "shoulder_elevation_reach", "drinking_adl",
                        "spastic_hold", "misaligned_cuff", "urdf_shoulder_elbow_4dof", "urdf_self_aligning"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(ScenarioRuns, TheSpasticSubjectsReflexFiresWhenThePushStretchesItsElbow) {
  // Same scenario, the same subject without the reflex: the pushes at 1 s raise the muscle
  // activations more when the stretch reflex is on.
  const Scenario s = loadScenario(scenarioFile("spastic_hold.yaml"));
  ASSERT_TRUE(s.subjectParams && s.subjectParams->reflex.enabled);
  exo::human::HumanParams calm = *s.subjectParams;
  calm.reflex.enabled = false;
  const RunResult spastic = runHumanOnly(s, 1.6);
  const RunResult plain = runHumanOnly(withSubject(s, calm), 1.6);
  ASSERT_EQ(spastic.status, "ok") << spastic.message;
  ASSERT_EQ(plain.status, "ok") << plain.message;
  auto peakAfterPush = [](const RunResult& r) {
    double m = 0;
    for (std::size_t k = 0; k < r.series.t.size(); ++k)
      if (r.series.t[k] > 1.0) m = std::max(m, r.series.activationSq[k]);
    return m;
  };
  EXPECT_GT(peakAfterPush(spastic), 1.2 * peakAfterPush(plain));
}

void expectFiniteNumber(const json& j, const std::string& what) {
  ASSERT_TRUE(j.is_number()) << what << " = " << j.dump();
  EXPECT_TRUE(std::isfinite(j.get<double>())) << what;
}

TEST(Compare, TwoControllersWriteACompleteSummaryAtomically) {
  const fs::path root = freshDir("compare");
  const fs::path out = root / "run";
  // A stale file in an existing target disappears: the directory is replaced as a whole.
  fs::create_directories(out);
  std::ofstream(out / "stale.txt") << "old";

  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  CompareOptions o;
  o.controllers = {"gravity", "itsmc"};
  o.out = out;
  o.duration = 0.5;
  o.threads = 2;
  o.plots = false;  // figures: test_plots.cpp
  const CompareReport rep = runCompare(s, o, nullptr);

  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(root)) entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"run"}) << "temporary directories left behind";
  for (const char* f : {"summary.json", "gravity.csv", "itsmc.csv", "human_only.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  const json j = json::parse(exo::readFile(out / "summary.json"));
  EXPECT_EQ(j, rep.summary);
  for (const char* k : {"definitions", "scenario", "versions", "seed"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["scenario"]["duration"].get<double>(), 0.5);
  ASSERT_EQ(j["controllers"].size(), 2u);
  for (const char* name : {"gravity", "itsmc"}) {
    const json& c = j["controllers"][name];
    EXPECT_EQ(c["status"], "ok") << name << ": " << c["status_message"];
    for (const char* k : {"ISE", "ITSE", "ACM", "CE", "chattering", "effort_ratio", "tracking_ratio"})
      expectFiniteNumber(c[k], fmt::format("{}.{}", name, k));
    for (const char* cuff : {"upper_arm", "forearm", "handle"})
      for (const char* k : {"ISE", "rms", "peak"})
        expectFiniteNumber(c["cuffs"][cuff][k], fmt::format("{}.cuffs.{}.{}", name, cuff, k));
    // ACM is eq. 51 with x_d = 0: sqrt(ISE / T).
    EXPECT_NEAR(c["ACM"].get<double>(), std::sqrt(c["ISE"].get<double>() / 0.5), 1e-12);
  }
  // CSV: a header with units and one row per control instant (0.5 s at 1 ms: 501 rows).
  std::ifstream csv(out / "itsmc.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t [s],exo_q_shoulder_flexion [rad]", 0), 0u) << header;
  EXPECT_NE(header.find("tau_int_measured_elbow_flexion [N m]"), std::string::npos);
  EXPECT_NE(header.find("cuff_forearm_fz [N]"), std::string::npos);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 501);
  // The human-only baseline has no exo columns.
  std::ifstream base(out / "human_only.csv");
  std::getline(base, header);
  EXPECT_EQ(header.rfind("t [s],human_q_shoulder_flexion [rad]", 0), 0u) << header;
  EXPECT_EQ(header.find("exo_q"), std::string::npos) << header;
  fs::remove_all(root);
}

TEST(Compare, AFailedCompareLeavesNoOutput) {
  const fs::path root = freshDir("compare_fail");
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  CompareOptions o;
  o.controllers = {"gravity"};
  o.out = root / "run";
  o.duration = -1.0;  // the runs throw after the temporary directory exists
  EXPECT_THROW(runCompare(s, o, nullptr), exo::Error);
  EXPECT_TRUE(fs::is_empty(root));
  fs::remove_all(root);
}

TEST(Compare, SameScenarioTwiceGivesIdenticalNumbers) {
  const Scenario s = loadScenario(scenarioFile("paper_scenario2.yaml"));
  CompareOptions o;
  o.controllers = {"smc"};
  o.duration = 0.3;
  json a = runCompare(s, o, nullptr).summary["controllers"];
  o.threads = 2;  // the thread count does not change the numbers either
  json b = runCompare(s, o, nullptr).summary["controllers"];
  for (json* j : {&a, &b}) (*j)["smc"].erase("wall_time");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(Compare, ADivergingRunReportsItsStatusAndNoMetrics) {
  // 20 kN on the hand: within the first period a joint speed exceeds the world's divergence
  // limit (50 rad/s) and the run ends as diverged; its metrics are null, never numbers from
  // garbage.
  const Scenario s = loadScenarioString(
      "duration: 0.2\ncontrollers: [gravity]\n"
      "disturbances:\n  - {body: human_hand, force: [\"20000*step(t)\", \"0\", \"0\"]}\n",
      "diverge.yaml");
  CompareOptions o;
  const CompareReport rep = runCompare(s, o, nullptr);
  const json& c = rep.summary["controllers"]["gravity"];
  EXPECT_EQ(c["status"], "diverged") << c.dump();
  EXPECT_NE(c["status_message"].get<std::string>().find("diverged at t = "), std::string::npos) << c.dump();
  EXPECT_LT(c["simulated_time"].get<double>(), 0.2);
  for (const char* k : {"ISE", "ITSE", "ACM", "CE", "chattering", "effort_ratio", "tracking_ratio"})
    EXPECT_TRUE(c[k].is_null()) << k;
  EXPECT_NE(rep.table.find("diverged"), std::string::npos) << rep.table;
}

}  // namespace

namespace {

// The human starts in equilibrium: muscles AND torque actuators at the activations that hold
// q(0) (the torque actuators used to start at zero, a ~19 N m kick in the first ~10 ms). Held
// still with no force, the arm does not move by more than 0.05 deg in the first 0.2 s.
TEST(ScenarioRuns, TheHumanStartsInEquilibriumWithoutAKick) {
  for (const char* subject : {"male50", "female05"}) {
    const Scenario s = loadScenarioString(
        fmt::format("duration: 0.2\nsubject: {}\ninitial_state: {{neutral: [0.9, 0.7, -0.1, 1.47, 0.1]}}\n", subject),
        "equilibrium.yaml");
    const RunResult r = runHumanOnly(s);
    ASSERT_EQ(r.status, "ok") << r.message;
    double dev = 0;
    for (const auto& q : r.series.humanQ) dev = std::max(dev, (q - r.series.humanQ.front()).cwiseAbs().maxCoeff());
    EXPECT_LT(dev, 0.05 * 3.14159265358979323846 / 180) << subject;
  }
}

// A human pushed far from its intention (a 60 N pull on the hand) ends the run early with its
// own status instead of crawling on; within the limit the same push does not.
TEST(ScenarioRuns, AHumanDraggedOffItsIntentionEndsTheRunWithAStatus) {
  const std::string text =
      "duration: 2.0\ndisturbances:\n  - {body: human_hand, force: ['0', '-60*step(t-0.2)', '0']}\n";
  const RunResult r = runHumanOnly(loadScenarioString(text, "pull.yaml"));
  EXPECT_EQ(r.status, "human_off_intention");
  EXPECT_NE(r.message.find("human.deviation_limit 0.5 rad"), std::string::npos) << r.message;
  EXPECT_LT(r.series.t.back(), 1.9);
  double dev = 0;
  for (std::size_t k = 0; k < r.series.t.size(); ++k)
    dev = std::max(dev, (r.series.humanQ[k] - r.series.desiredQ[k]).cwiseAbs().maxCoeff());
  EXPECT_LT(dev, 0.5 + 0.05);  // stopped at the first period beyond the bound
  const RunResult wide = runHumanOnly(loadScenarioString(text + "human: {deviation_limit: 3.0}\n", "pull.yaml"), 0.5);
  EXPECT_NE(wide.status, "human_off_intention");
}

}  // namespace
