// The aitsmc training environment and the learned-policy binding: the environment's episode is
// the deployed controller's run (same frames, same timing), its state replays exactly, policy
// pins are enforced, training resumes bit-identically and bad configurations give one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"
#include "scenarios/experiments/evaluate.h"
#include "scenarios/run/learned_policy.h"
#include "scenarios/reports/metrics.h"
#include "scenarios/run/runner.h"
#include "scenarios/experiments/training.h"
#include "scenarios/experiments/training_env.h"

namespace {

namespace fs = std::filesystem;
using namespace exo;
using namespace exo::scenarios;

fs::path scenarioFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / name; }

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::shared_ptr<TrainingEnvConfig> smallConfig(double duration = 0.3) {
  auto c = std::make_shared<TrainingEnvConfig>();
  c->scenarios = {loadScenario(scenarioFile("paper_scenario1.yaml"))};
  c->episodeDuration = duration;
  return c;
}

/// Left-rectangle sum_{k<N} |E_k|^2 dt of a recorded run: the environment's ISE definition.
double rectangleIse(const RunResult& r, double dt) {
  double s = 0;
  for (std::size_t k = 0; k + 1 < r.series.t.size(); ++k) s += r.series.tauTrue[k].squaredNorm() * dt;
  return s;
}

TEST(TrainingEnv, CentreActionEpisodeIsTheFixedGainItsmcRun) {
  auto cfg = smallConfig();
  TrainingEnv env(cfg);
  env.resetWithSeed(42);
  const Scenario episode = env.episodeScenario();  // randomised: subject, cuffs, sensors, disturbance
  const learning::ActionMap map(gainActionBounds(itsmcParams(cfg->aitsmc), cfg->layout));
  const Eigen::VectorXd centre = map.apply(Eigen::VectorXd::Zero(3));
  const control::ItsmcParams p = itsmcParams(cfg->aitsmc);
  EXPECT_NEAR(centre[0], p.k1[0], 1e-15);
  EXPECT_NEAR(centre[1], p.k2[0], 1e-15);
  EXPECT_NEAR(centre[2], p.k3[0], 1e-15);
  Rng unused;
  int steps = 0;
  for (;;) {
    const learning::StepResult r = env.step(centre, unused);
    ++steps;
    ASSERT_FALSE(r.terminated);
    if (r.truncated) break;
  }
  EXPECT_EQ(steps, 30);  // 0.3 s / 10 ms
  const EpisodeStats st = env.takeFinishedEpisodes().at(0);
  // The same randomised scenario run by the runner with the fixed-gain itsmc.
  const RunResult run = runController(episode, ControllerSpec{"itsmc", {}, {}, {}}, 0.3);
  ASSERT_EQ(run.status, "ok");
  EXPECT_EQ(st.ise, rectangleIse(run, episode.controlPeriod));  // bitwise: the same simulation
  EXPECT_GT(st.ise, 0.0);
}

TEST(TrainingEnv, DeployedPolicyRunEqualsTheEnvironmentRollout) {
  auto cfg = smallConfig();
  // An untrained network with a visible effect: a random policy of the training architecture.
  learning::NetworkSpec spec;
  spec.inputDim = kPolicyFrameDim;
  spec.actionDim = 3;
  spec.window = 4;
  spec.lstmHidden = 8;
  learning::ActorCritic<double> net(spec, 7);
  net.params() *= 200.0;  // large weights: the gains move far from the centre
  learning::RunningNormalizer norm(kPolicyFrameDim);
  const control::ItsmcParams p = itsmcParams(cfg->aitsmc);
  const Scenario& s0 = cfg->scenarios[0];
  const learning::Policy policy(net, norm, learning::ActionMap(gainActionBounds(p, GainLayout::kShared)),
                                gainPolicyPins(p, s0.controlPeriod, s0.policyPeriod, GainLayout::kShared));
  const fs::path dir = freshDir("deploy");
  policy.save(dir / "p.policy");

  const std::vector<EpisodeStats> env = validatePolicy(cfg, &policy, {42}, 1);
  TrainingEnv probe(cfg);
  probe.resetWithSeed(42);
  Scenario episode = probe.episodeScenario();
  ControllerSpec aitsmc{"aitsmc", {}, {}, (dir / "p.policy").string()};
  const RunResult run = runController(episode, aitsmc, 0.3);
  ASSERT_EQ(run.status, "ok") << run.message;
  EXPECT_EQ(env.at(0).ise, rectangleIse(run, episode.controlPeriod));
  // The policy really changed the gains (else this test would not test the binding).
  double spread = 0;
  for (const auto& k : run.series.gainK1) spread = std::max(spread, std::abs(k[0] - p.k1[0]));
  EXPECT_GT(spread, 0.05);
  const std::vector<EpisodeStats> fixed = validatePolicy(cfg, nullptr, {42}, 1);
  EXPECT_NE(fixed.at(0).ise, env.at(0).ise);
  fs::remove_all(dir);
}

TEST(TrainingEnv, SavedStateReplaysToTheSameEpisode) {
  auto cfg = smallConfig();
  TrainingEnv a(cfg), b(cfg);
  Rng rng = makeRng(3);
  a.reset(rng);
  Rng unused;
  auto action = [](int k) { return Eigen::Vector3d(0.1 + 0.01 * k, 1.0 - 0.02 * k, 2.0 + 0.05 * k); };
  for (int k = 0; k < 7; ++k) a.step(action(k), unused);
  b.loadState(a.saveState());
  for (int k = 7; k < 30; ++k) {
    const learning::StepResult ra = a.step(action(k), unused), rb = b.step(action(k), unused);
    ASSERT_EQ(ra.reward, rb.reward) << k;
    ASSERT_TRUE(ra.observation == rb.observation) << k;
    ASSERT_EQ(ra.truncated, rb.truncated);
  }
  EXPECT_THROW(b.loadState("garbage"), Error);
}

TEST(LearnedPolicy, PinsMismatchIsOneLineNamingTheFileAndTheKey) {
  const fs::path dir = freshDir("pins");
  learning::NetworkSpec spec;
  spec.inputDim = kPolicyFrameDim;
  spec.actionDim = 3;
  control::ItsmcParams p;
  const learning::Policy policy(learning::ActorCritic<double>(spec, 1), learning::RunningNormalizer(kPolicyFrameDim),
                                learning::ActionMap(gainActionBounds(p, GainLayout::kShared)),
                                gainPolicyPins(p, 0.001, 0.01, GainLayout::kShared));
  policy.save(dir / "p.policy");
  EXPECT_NO_THROW(loadGainPolicy(dir / "p.policy", p, 0.001, 0.01));
  control::ItsmcParams other = p;
  other.alpha1 = 2.0;
  try {
    loadGainPolicy(dir / "p.policy", other, 0.001, 0.01);
    ADD_FAILURE() << "a policy with other pins was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("p.policy"), std::string::npos) << m;
    EXPECT_NE(m.find("alpha1"), std::string::npos) << m;
    EXPECT_EQ(m.find("gamma"), std::string::npos) << m;  // only what differs
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_THROW(loadGainPolicy(dir / "p.policy", p, 0.001, 0.02), Error);
  fs::remove_all(dir);
}

std::string trainingYaml(int updates) {
  return fmt::format(R"(seed: 3
scenarios: [{}]
episode_duration: 0.2
network: {{window: 3, lstm_hidden: 6, dense: []}}
ppo: {{workers: 2, steps_per_worker: 15, updates: {}, epochs: 2, minibatch: 10}}
checkpoint_every: 1
validation: {{episodes: 1, every: 1}}
)", scenarioFile("paper_scenario1.yaml").string(), updates);
}

TEST(Training, ResumedRunEqualsAnUninterruptedOne) {
  const fs::path dir = freshDir("train_resume");
  writeFileAtomically(dir / "c.yaml", trainingYaml(3));
  const TrainingConfig cfg = loadTrainingConfig(dir / "c.yaml");
  TrainingOptions o;
  o.out = dir / "full";
  runTraining(cfg, o);
  o.out = dir / "split";
  std::atomic<bool> stop{true};  // as SIGINT does: stop after the current update, checkpointed
  o.stop = &stop;
  EXPECT_TRUE(runTraining(cfg, o).interrupted);
  stop = false;
  o.resume = true;
  const TrainingOutcome r = runTraining(cfg, o);
  EXPECT_EQ(r.updatesDone, 3);
  const learning::Policy a = learning::Policy::load(dir / "full" / "policy.policy");
  const learning::Policy b = learning::Policy::load(dir / "split" / "policy.policy");
  EXPECT_TRUE(a.network().params() == b.network().params());
  EXPECT_EQ(readFile(dir / "full" / "ppo.csv").size() > 0, true);
  // The progress logs agree row by row except the wall-clock column.
  auto strip = [](const std::string& csv) {
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  };
  EXPECT_EQ(strip(readFile(dir / "full" / "progress.csv")), strip(readFile(dir / "split" / "progress.csv")));
  // A second fresh run into a used directory is refused instead of overwriting it.
  o.resume = false;
  EXPECT_THROW(runTraining(cfg, o), Error);
  fs::remove_all(dir);
}

TEST(Training, BadConfigurationsGiveOneLineWithFileLineAndKey) {
  const fs::path dir = freshDir("train_bad");
  struct Case {
    std::string text, expect;
  };
  const std::string scen = scenarioFile("paper_scenario1.yaml").string();
  const std::vector<Case> cases = {
      {"scenarios: [" + scen + "]\nbogus: 1\n", "bogus"},
      {"scenarios: []\n", "scenarios"},
      {"scenarios: [missing.yaml]\n", "missing.yaml"},
      {"scenarios: [" + scen + "]\nepisode_duration: -1\n", "episode_duration"},
      {"scenarios: [" + scen + "]\naction_layout: diagonal\n", "action_layout"},
      {"scenarios: [" + scen + "]\nppo: {workers: 0}\n", "ppo.workers"},
      {"scenarios: [" + scen + "]\nrandomization: {cuff_stiffness: [2, 3]}\n", "randomization.cuff_stiffness"},
      {"scenarios: [" + scen + "]\ncontroller: {name: smc}\n", "controller.name"},
      {"scenarios: [" + scen + "]\ncontroller: {name: aitsmc, params: {alpha1: -1}}\n", "alpha1"},
  };
  for (const Case& c : cases) {
    writeFileAtomically(dir / "bad.yaml", c.text);
    try {
      loadTrainingConfig(dir / "bad.yaml");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("bad.yaml"), std::string::npos) << m;
      EXPECT_NE(m.find(c.expect), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(ShippedPolicy, LoadsWithTheDefaultAitsmcPinsAndCompareUsesIt) {
  const fs::path file = defaultPolicyPath();
  ASSERT_TRUE(fs::exists(file)) << file;
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  const ControllerSpec spec = findControllerSpec(s, "aitsmc");
  ASSERT_NO_THROW(loadGainPolicy(file, itsmcParams(spec), s.controlPeriod, s.policyPeriod));
  const RunResult r = runController(s, spec, 0.2);
  ASSERT_EQ(r.status, "ok");
  EXPECT_NE(r.gainSource.find("PPO policy"), std::string::npos) << r.gainSource;
  // The gains follow the policy's bounds: K1 in (0, 2 K1*), K3 in (1, 2 K3* - 1) clamped to k3_max.
  const control::ItsmcParams p = itsmcParams(spec);
  for (const auto& k : r.series.gainK1) EXPECT_TRUE(k[0] > 0 && k[0] < 2 * p.k1[0]);
  for (const auto& k : r.series.gainK3) EXPECT_TRUE(k[0] >= 1 && k[0] <= p.k3Max);
  // Those bounds hold by construction (sigmoid maps), so they pass for a policy that outputs
  // only the centre (the fixed gains). The trained policy must move the gains away from the
  // centre and over time: K1 leaves K1* by more than 1 % and spans more than 1 % of K1*.
  ASSERT_FALSE(r.series.gainK1.empty());
  double lo = 1e300, hi = -1e300, farthest = 0;
  for (const auto& k : r.series.gainK1) {
    lo = std::min(lo, k[0]);
    hi = std::max(hi, k[0]);
    farthest = std::max(farthest, std::abs(k[0] - p.k1[0]));
  }
  EXPECT_GT(farthest, 0.01 * p.k1[0]);
  EXPECT_GT(hi - lo, 0.01 * p.k1[0]);
}

TEST(Evaluate, PairedTableAgreesWithTheSingleRunsAndResumes) {
  const fs::path dir = freshDir("evaluate");
  EvaluateOptions o;
  o.scenarios = {scenarioFile("paper_scenario1.yaml")};
  o.sampledSubjects = 1;
  o.presets = false;
  o.controllers = {"itsmc", "aitsmc"};
  o.duration = 0.3;
  o.threads = 2;
  o.out = dir / "eval";
  const EvaluateReport a = runEvaluate(o, nullptr);
  const auto& sc = a.summary["scenarios"]["paper_scenario1"];
  // Independent: the same subject run directly.
  Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  s.subjectParams = human::PopulationSampler(o.seed).sample(0);
  const RunResult itsmc = runController(s, findControllerSpec(s, "itsmc"), 0.3);
  const double ise = calcErrorMetrics(itsmc.series.t, itsmc.series.tauTrue).ise;
  EXPECT_EQ(sc["controllers"]["itsmc"]["ISE"]["mean"].get<double>(), ise);
  const double diff = sc["paired"]["itsmc"]["ISE"]["diff_mean"].get<double>();
  EXPECT_DOUBLE_EQ(diff, sc["controllers"]["aitsmc"]["ISE"]["mean"].get<double>() - ise);
  EXPECT_EQ(sc["wins"]["itsmc"].get<int>() + sc["wins"]["aitsmc"].get<int>(), 1);
  // Issue 16 item 6: with one paired subject the bootstrap interval is the difference itself and
  // the exact two-sided signed-rank p-value is 1 (one sign pattern of two on each side).
  EXPECT_EQ(sc["paired"]["itsmc"]["ISE"]["ci95"], nlohmann::json::array({diff, diff}));
  EXPECT_EQ(sc["paired"]["itsmc"]["ISE"]["wilcoxon_p"].get<double>(), 1.0);
  EXPECT_TRUE(sc["paired"]["itsmc"]["ISE"]["wilcoxon_exact"].get<bool>());
  EXPECT_EQ(sc["paired"]["itsmc"]["cuff_rms"]["finished"]["ci95"].size(), 2u);
  // A rerun finds every job on disk and gives the same summary.
  const EvaluateReport b = runEvaluate(o, nullptr);
  EXPECT_EQ(a.summary["scenarios"].dump(), b.summary["scenarios"].dump());
  // Other options into the same directory are refused.
  o.seed = 1;
  EXPECT_THROW(runEvaluate(o, nullptr), Error);
  fs::remove_all(dir);
}

TEST(Evaluate, RunsPastTheEvaluationLimitAreCountedAsNotOk) {
  // Issue 17: a scenario whose runs all need more than max_evaluations_per_period (3 < the 5 of
  // RK-Merson) gives every run the status evaluation_limit; the evaluation finishes and counts them.
  const fs::path dir = freshDir("evaluate_limit");
  fs::create_directories(dir);
  writeFileAtomically(dir / "limited.yaml", readFile(scenarioFile("elbow_sinusoid_1hz.yaml")) +
                                               "\nmax_evaluations_per_period: 3\n");
  EvaluateOptions o;
  o.scenarios = {dir / "limited.yaml"};
  o.sampledSubjects = 1;
  o.presets = false;
  o.controllers = {"none", "itsmc"};
  o.duration = 0.05;
  const EvaluateReport r = runEvaluate(o, nullptr);
  for (const char* c : {"none", "itsmc"}) {
    ASSERT_EQ(r.summary["scenarios"].size(), 1u);
    const auto& cj = r.summary["scenarios"].begin().value()["controllers"][c];
    EXPECT_EQ(cj["runs_not_ok"].get<int>(), 1) << c << " " << cj.dump();
    EXPECT_TRUE(cj["ISE"]["values"][0].is_null()) << c;
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(ScenarioPolicyKey, BadPolicyEntriesAreOneLineErrorsWithTheLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"controllers:\n  - {name: smc, policy: fixed}\n", "only aitsmc takes a gain policy"},
      {"controllers:\n  - {name: aitsmc, policy: no_such.policy}\n", "does not exist"},
  };
  for (const auto& [text, expect] : cases) {
    try {
      loadScenarioString(text, "mem.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("mem.yaml:2:"), std::string::npos) << m;
      EXPECT_NE(m.find(expect), std::string::npos) << m;
    }
  }
  const Scenario s = loadScenarioString("controllers:\n  - {name: aitsmc, policy: fixed}\n", "mem.yaml");
  const RunResult r = runController(s, s.controllers.at(0), 0.05);
  EXPECT_NE(r.gainSource.find("fixed"), std::string::npos) << r.gainSource;
  for (const auto& k : r.series.gainK1) EXPECT_EQ(k[0], control::ItsmcParams{}.k1[0]);
}

}  // namespace
