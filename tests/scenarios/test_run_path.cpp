// The run path (docs/architecture.md "Design decisions"): a scenario compiled once into a plan that runs without
// its files, one loop, one truth snapshot per period, and exo-only replays read through a
// virtual load cell.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "scenarios/run/episode.h"
#include "scenarios/run/plan.h"
#include "scenarios/run/runner.h"

namespace {

namespace fs = std::filesystem;
using namespace exo;
using namespace exo::scenarios;

fs::path scenarioFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / name; }

TEST(RunPlan, RunsAfterItsPolicyFileIsGone) {
  // The plan holds the loaded policy: running it opens no file.
  const fs::path policy = fs::temp_directory_path() / fmt::format("exozero_plan_policy_{}.policy", ::getpid());
  fs::copy_file(fs::path(EXOZERO_SOURCE_DIR) / "policies" / "aitsmc_default.policy", policy,
                fs::copy_options::overwrite_existing);
  Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  ControllerSpec spec = findControllerSpec(s, "aitsmc");
  spec.policy = policy.string();
  PlanOptions po;
  po.controller = spec;
  po.duration = 0.1;
  RunPlan plan = compilePlan(s, std::move(po));
  fs::remove(policy);
  const RunResult r = runPlan(std::move(plan));
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_NE(r.gainSource.find("PPO policy"), std::string::npos) << r.gainSource;
  EXPECT_EQ(r.series.t.size(), 101u);
}

// human.command_period: the plan refreshes the human's command every that many control periods
// and holds it in between, so its controls change only at those instants; the key round-trips
// and a period that is not a whole multiple of the control period is refused with its line.
TEST(RunPlan, HumanCommandPeriodHoldsTheMotorCommand) {
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"), {"human.command_period=0.005"});
  EXPECT_EQ(s.humanCommandPeriod, 0.005);
  PlanOptions po;
  po.duration = 0.05;
  RunPlan plan = compilePlan(s, std::move(po));
  ASSERT_TRUE(plan.human.has_value());
  EXPECT_EQ(plan.human->commandEvery, 5);
  Episode e(std::move(plan));
  int changes = 0;
  human::MuscleVector last = e.truth().activations;
  std::vector<long> refreshed;
  while (!e.finished()) {
    const long k = e.index();
    const human::StaticOptimizationResult so0 = e.human()->lastSolution();
    e.advance();
    if (e.human()->lastSolution().muscle_activation != so0.muscle_activation) refreshed.push_back(k);
    changes += e.truth().activations != last;
    last = e.truth().activations;
  }
  ASSERT_FALSE(refreshed.empty());
  for (long k : refreshed) EXPECT_EQ(k % 5, 0) << k;  // the plan changes only every 5th period
  EXPECT_GT(changes, 10);  // the activations themselves evolve every period (their dynamics)
  EXPECT_EQ(loadScenarioString(toJson(s).dump(), "resolved").humanCommandPeriod, 0.005);
  try {
    loadScenarioString("human:\n  command_period: 0.0025\n", "cp.yaml");
    FAIL() << "a command period of 2.5 control periods was accepted";
  } catch (const exo::Error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("cp.yaml:2:"), std::string::npos) << m;
    EXPECT_NE(m.find("whole multiple of control_period"), std::string::npos) << m;
  }
}

TEST(RunPlan, BadPlansFailWhenCompiledOrValidated) {
  Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  s.disturbances[0].force[1] = "sin(";  // compiled with the plan, not when the run reaches it
  PlanOptions po;
  po.controller = findControllerSpec(s, "itsmc");
  EXPECT_THROW(compilePlan(s, po), exo::Error);
  s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  RunPlan p = compilePlan(s, po);
  p.human->commandEvery = 0;
  EXPECT_THROW(validate(p), exo::Error);
}

TEST(RunPlan, TheSamePlanTwiceGivesBitIdenticalSeries) {
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  auto run = [&] {
    PlanOptions po;
    po.controller = findControllerSpec(s, "itsmc");
    po.duration = 0.3;
    return runPlan(compilePlan(s, std::move(po)));
  };
  const RunResult a = run(), b = run();
  ASSERT_EQ(a.series.t.size(), b.series.t.size());
  for (std::size_t k = 0; k < a.series.t.size(); ++k) {
    ASSERT_EQ(a.series.tauTrue[k], b.series.tauTrue[k]) << k;
    ASSERT_EQ(a.series.uCommand[k], b.series.uCommand[k]) << k;
    ASSERT_EQ(a.series.humanQ[k], b.series.humanQ[k]) << k;
  }
}

TEST(TruthSnapshot, IsTheStateOfTheCurrentInstant) {
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  PlanOptions po;
  po.controller = findControllerSpec(s, "itsmc");
  po.duration = 0.05;
  Episode e(compilePlan(s, std::move(po)));
  while (!e.finished()) {
    const coupling::TruthSnapshot& tr = e.truth();
    const coupling::World& w = e.world();
    ASSERT_EQ(tr.t, w.time());
    ASSERT_EQ(tr.exoQ, w.exoQ());
    ASSERT_EQ(tr.humanQDot, w.humanQDot());
    EXPECT_NEAR(tr.kineticEnergy, w.calcKineticEnergy(), 1e-12 * std::max(1.0, tr.kineticEnergy));
    ASSERT_EQ(tr.cuffs.size(), 3u);
    double dmax = 0;
    for (const auto& c : tr.cuffs) dmax = std::max(dmax, c.deflection_G.norm());
    EXPECT_EQ(tr.maxStrapDeflection, dmax);
    e.advance();
  }
}

/// The exo-only replay of paper scenario 1 with `sensors` (0.5 s).
RunResult exoOnly(const coupling::SensorParams& sensors) {
  Scenario s = loadScenario(scenarioFile("paper_scenario1_exo_only.yaml"));
  s.sensors = sensors;
  s.nominalErrors = NominalModelErrors{};  // the sensor layer maps with the exact kinematics
  s.initialVelocityScale = 0;  // at rest: the exo moves little, the load fast
  for (auto& d : s.disturbances) d.force = {"5*sin(60*t)", "3*cos(50*t)", "2*sin(70*t)"};  // loaded from t = 0
  return runController(s, findControllerSpec(s, "gravity"), 0.5);
}

TEST(ExoOnly, AnIdealVirtualLoadCellReadsJTransposeF) {
  // Ideal sensors: the load cell at the end effector reads the applied force in the link frame,
  // the sensor layer maps it with its own kinematics at the (unquantised) q: tau = J^T F, which
  // the world computes independently from the plant's Jacobian.
  const RunResult r = exoOnly(coupling::idealSensors());
  ASSERT_EQ(r.status, "ok") << r.message;
  double peak = 0;
  for (std::size_t k = 0; k < r.series.t.size(); ++k) {
    peak = std::max(peak, r.series.tauTrue[k].norm());
    EXPECT_LT((r.series.tauMeasured[k] - r.series.tauTrue[k]).norm(), 1e-12 * std::max(1.0, r.series.tauTrue[k].norm()))
        << "t = " << r.series.t[k];
  }
  EXPECT_GT(peak, 0.1);  // the check is not vacuous
}

TEST(ExoOnly, ALoadCellDelayDelaysTheControllersE) {
  // A 5 ms load-cell delay: the controller's E lags the truth by 5 periods, as a cuff's does.
  coupling::SensorParams delayed = coupling::idealSensors();
  delayed.loadCell.delay = 0.005;
  const RunResult r = exoOnly(delayed);
  ASSERT_EQ(r.status, "ok") << r.message;
  double lagged = 0, direct = 0;
  for (std::size_t k = 5; k < r.series.t.size(); ++k) {
    lagged = std::max(lagged, (r.series.tauMeasured[k] - r.series.tauTrue[k - 5]).norm());
    direct = std::max(direct, (r.series.tauMeasured[k] - r.series.tauTrue[k]).norm());
  }
  // The measured torque is the delayed wrench through the current Jacobian: close to the truth
  // 5 periods ago (the exo moves little in 5 ms), far from the truth now.
  EXPECT_LT(lagged, 0.1 * direct);
  EXPECT_GT(direct, 1e-3);
}

}  // namespace
