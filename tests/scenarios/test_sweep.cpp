// Population sweeps: the numbers do not depend on the thread count, and an interrupted sweep
// resumed from its checkpoints equals an uninterrupted one, job by job and bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "human_model/population.h"
#include "core/atomic_file.h"
#include "scenarios/experiments/evaluate.h"
#include "scenarios/experiments/sweep.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;

Scenario shortScenario() {
  return loadScenario(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml",
                      {"duration=0.4", "controllers=[none, itsmc]"});
}

std::vector<exo::human::HumanParams> subjects(int n) {
  std::vector<exo::human::HumanParams> out;
  const exo::human::PopulationSampler sampler(11);
  for (int i = 0; i < n; ++i) out.push_back(sampler.sample(static_cast<std::uint64_t>(i)));
  return out;
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_sweep_{}_{}", name, ::getpid());
  fs::remove_all(d);
  return d;
}

void expectSameJobs(const std::vector<SweepJob>& a, const std::vector<SweepJob>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].subject, b[j].subject);
    EXPECT_EQ(a[j].record.dump(), b[j].record.dump()) << "job " << j;  // every double, bitwise
  }
}

TEST(Sweep, TwoThreadsEqualOneThreadSubjectBySubject) {
  const Scenario s = shortScenario();
  SweepOptions one;
  SweepOptions two;
  two.threads = 2;
  const auto a = runSweep(s, subjects(3), one);
  const auto b = runSweep(s, subjects(3), two);
  expectSameJobs(a, b);
  // Different subjects give different numbers (the test could fail).
  EXPECT_NE(a[0].record["controllers"]["itsmc"]["ISE"], a[1].record["controllers"]["itsmc"]["ISE"]);
  EXPECT_EQ(a[2].record["subject"]["name"], "sample:11:2");
  EXPECT_TRUE(a[0].record["controllers"]["none"]["strap_analysis"].contains("forearm"));
}

TEST(Sweep, AnInterruptedSweepResumesToTheSameNumbers) {
  const Scenario s = shortScenario();
  const auto people = subjects(4);
  const auto reference = runSweep(s, people, SweepOptions{});

  const fs::path dir = freshDir("resume");
  SweepOptions opt;
  opt.threads = 2;
  opt.checkpointDir = dir;
  // Interrupt after two jobs have finished: the progress callback throws, as a kill would stop it.
  opt.progress = [](std::size_t done, std::size_t, std::size_t) {
    if (done >= 2) throw exo::Error("interrupted");
  };
  EXPECT_THROW(runSweep(s, people, opt), exo::Error);
  std::size_t saved = 0;
  for (const auto& e : fs::directory_iterator(dir)) saved += e.path().extension() == ".json" ? 1 : 0;
  ASSERT_GE(saved, 2u);
  ASSERT_LT(saved, 4u);

  opt.progress = nullptr;
  const auto resumed = runSweep(s, people, opt);
  std::size_t fromCheckpoint = 0;
  for (const auto& j : resumed) fromCheckpoint += j.resumed ? 1 : 0;
  EXPECT_EQ(fromCheckpoint, saved);
  expectSameJobs(reference, resumed);

  // A checkpoint of another sweep is refused, not silently reused.
  SweepOptions other = opt;
  other.duration = 0.3;
  EXPECT_THROW(runSweep(s, people, other), exo::Error);
  fs::remove_all(dir);
}

TEST(Sweep, FrequencySweepSetsEverySinusoidSegment) {
  const Scenario s = shortScenario();
  // Two sinusoid segments around a hold: both get the frequency, the hold keeps its zero.
  Scenario several = s;
  ASSERT_EQ(several.task.size(), 1u);
  ASSERT_EQ(several.task[0].kind, TaskSegment::Kind::kSinusoid);
  several.task.push_back(TaskSegment{});  // a hold
  several.task.push_back(several.task[0]);
  several.task[2].joint = 0;
  const Scenario j = makeJobScenario(several, subjects(1)[0], 2.5);
  ASSERT_EQ(j.task.size(), 3u);
  EXPECT_EQ(j.task[0].frequency, 2.5);
  EXPECT_EQ(j.task[1].kind, TaskSegment::Kind::kHold);
  EXPECT_EQ(j.task[1].frequency, 0.0);
  EXPECT_EQ(j.task[2].frequency, 2.5);
  EXPECT_EQ(j.task[2].joint, 0);
  SweepOptions opt;
  opt.frequencies = {1.0, 2.0};
  const auto jobs = runSweep(s, subjects(1), opt);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[1].frequency.value(), 2.0);
  EXPECT_NE(jobs[0].record["controllers"]["none"]["ISE"], jobs[1].record["controllers"]["none"]["ISE"]);
  const SweepReport rep = makeSweepReport(s, jobs, {{"subjects", 1}, {"frequencies", opt.frequencies}});
  EXPECT_EQ(rep.summary["distributions"]["itsmc"]["ISE"]["n"], 2);
  EXPECT_NE(rep.csv.find("job,subject_index,frequency [Hz]"), std::string::npos);
}

}  // namespace

namespace {

// Issue 17, bounded runs: the scenario key max_evaluations_per_period ends a run that needs more
// dynamics evaluations than that per control period with status "evaluation_limit"; a sweep and
// an evaluation report it as such (null metrics) and finish. The default midpoint scheme needs 2
// evaluations per period (docs/performance.md), so a bound of 1 ends every run, a bound of 100 none.
TEST(Sweep, RunsPastTheEvaluationLimitEndWithTheirStatusAndTheSweepFinishes) {
  const fs::path file = fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml";
  const Scenario limited = loadScenario(file, {"duration=0.1", "controllers=[none, itsmc]", "max_evaluations_per_period=1"});
  const auto jobs = runSweep(limited, subjects(1), SweepOptions{});
  ASSERT_EQ(jobs.size(), 1u);
  const auto& rec = jobs[0].record;
  EXPECT_EQ(rec["human_only"]["status"], "evaluation_limit") << rec["human_only"].dump();
  for (const char* c : {"none", "itsmc"}) {
    EXPECT_EQ(rec["controllers"][c]["status"], "evaluation_limit") << c;
    EXPECT_TRUE(rec["controllers"][c]["ISE"].is_null()) << c;
    EXPECT_NE(rec["controllers"][c]["status_message"].get<std::string>().find("dynamics evaluation limit (100)"),
              std::string::npos) << rec["controllers"][c]["status_message"];
  }
  const Scenario normal = loadScenario(file, {"duration=0.1", "controllers=[none, itsmc]"});
  EXPECT_EQ(normal.maxEvaluationsPerPeriod, 100.0);
  const auto ok = runSweep(normal, subjects(1), SweepOptions{});
  EXPECT_EQ(ok[0].record["controllers"]["itsmc"]["status"], "ok");
  EXPECT_TRUE(ok[0].record["controllers"]["itsmc"]["ISE"].is_number());
}

TEST(Sweep, RepeatsAreTheSubjectsTrialToTrialVariabilitySummarisedPerSubject) {
  // Three repeats of three subjects with motor noise on: repeat 0 is the sweep without repeats,
  // the repeats differ (their noise), the report's pooled within-subject SD is the one computed
  // here from the records, and the whole sweep repeats bit for bit.
  const Scenario sc = loadScenario(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml",
                                   {"duration=0.6", "controllers=[itsmc]", "human.motor_noise=0.05"});
  SweepOptions o;
  o.threads = 2;
  const auto single = runSweep(sc, subjects(3), o);
  o.repeats = 3;
  const auto jobs = runSweep(sc, subjects(3), o);
  ASSERT_EQ(jobs.size(), 9u);
  std::vector<double> within;  // per subject, the sample variance of ISE over its repeats
  std::vector<double> means;
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(jobs[3 * s].record.dump(), single[s].record.dump()) << "repeat 0 of subject " << s;
    std::vector<double> ise;
    for (std::size_t r = 0; r < 3; ++r) {
      EXPECT_EQ(jobs[3 * s + r].subject, s);
      EXPECT_EQ(jobs[3 * s + r].repeat, static_cast<int>(r));
      ise.push_back(jobs[3 * s + r].record["controllers"]["itsmc"]["ISE"].get<double>());
    }
    EXPECT_NE(ise[0], ise[1]);
    EXPECT_NE(ise[1], ise[2]);
    const double m = (ise[0] + ise[1] + ise[2]) / 3;
    within.push_back(((ise[0] - m) * (ise[0] - m) + (ise[1] - m) * (ise[1] - m) + (ise[2] - m) * (ise[2] - m)) / 2);
    means.push_back(m);
  }
  const double pooled = std::sqrt((within[0] + within[1] + within[2]) / 3);
  const double gm = (means[0] + means[1] + means[2]) / 3;
  const double between = std::sqrt(((means[0] - gm) * (means[0] - gm) + (means[1] - gm) * (means[1] - gm) +
                                    (means[2] - gm) * (means[2] - gm)) / 2);
  const SweepReport rep = makeSweepReport(sc, jobs, nlohmann::json{{"subjects", 3}});
  const nlohmann::json& v = rep.summary.at("repeat_variability").at("itsmc").at("ISE");
  EXPECT_NEAR(v.at("within_subject_sd").get<double>(), pooled, 1e-12 * pooled);
  EXPECT_NEAR(v.at("between_subject_sd").get<double>(), between, 1e-12 * between);
  EXPECT_EQ(v.at("groups").get<int>(), 3);
  EXPECT_GT(pooled, 0.0);
  EXPECT_EQ(rep.summary["jobs"][4]["repeat"], 1);
  EXPECT_NE(rep.csv.substr(0, rep.csv.find('\n')).find(",repeat"), std::string::npos);
  EXPECT_FALSE(makeSweepReport(sc, single, nlohmann::json{{"subjects", 3}}).summary.contains("repeat_variability"));
  expectSameJobs(jobs, runSweep(sc, subjects(3), o));
  // Only the human's motor noise is reseeded: without it the repeats are the same run.
  const Scenario quiet = loadScenario(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml",
                                      {"duration=0.3", "controllers=[itsmc]"});
  o.repeats = 2;
  const auto same = runSweep(quiet, subjects(1), o);
  EXPECT_EQ(same[0].record.dump(), same[1].record.dump());
  o.repeats = 0;
  EXPECT_THROW(runSweep(sc, subjects(1), o), exo::Error);
}

TEST(Evaluate, RepeatsAverageEachSubjectAndPriceTheHumansVariability) {
  // Two subjects with motor noise, three repeats, itsmc against aitsmc: the statistics are over
  // the subjects' means of their repeats (recomputed here from the job files), each metric and
  // paired difference carries its pooled within-subject SD, and repeat 0 is the run of an
  // evaluation without repeats.
  const fs::path dir = freshDir("evaluate_repeats"), single = freshDir("evaluate_single");
  EvaluateOptions o;
  o.policy = fs::path(EXOZERO_SOURCE_DIR) / "policies" / "aitsmc_default.policy";
  o.scenarios = {fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml"};
  o.sampledSubjects = 0;
  o.presets = false;
  for (int i = 0; i < 2; ++i) {
    exo::human::HumanParams h = subjects(2)[static_cast<std::size_t>(i)];
    h.motor_noise = 0.05;
    o.extraSubjects.push_back(h);
  }
  o.controllers = {"itsmc", "aitsmc"};
  o.duration = 0.5;
  o.threads = 2;
  o.out = single;
  const auto one = runEvaluate(o, nullptr);
  EXPECT_FALSE(one.summary["scenarios"]["elbow_sinusoid_1hz"]["controllers"]["itsmc"]["ISE"].contains("within_subject_sd"));
  o.out = dir;
  o.repeats = 3;
  const auto rep = runEvaluate(o, nullptr);
  const nlohmann::json& sc = rep.summary.at("scenarios").at("elbow_sinusoid_1hz");
  auto ise = [&](int subject, int r, const char* c) {
    const fs::path f = dir / "jobs" / (r == 0 ? fmt::format("s0_{}.json", subject) : fmt::format("s0_{}_r{}.json", subject, r));
    return nlohmann::json::parse(exo::readFile(f))["metrics"][c]["ISE"].get<double>();
  };
  for (int subject = 0; subject < 2; ++subject)
    EXPECT_EQ(nlohmann::json::parse(exo::readFile(dir / "jobs" / fmt::format("s0_{}.json", subject)))["metrics"].dump(),
              nlohmann::json::parse(exo::readFile(single / "jobs" / fmt::format("s0_{}.json", subject)))["metrics"].dump());
  double meanOfMeans = 0, variance = 0, diffVariance = 0;
  for (int subject = 0; subject < 2; ++subject) {
    double m = 0, md = 0;
    for (int r = 0; r < 3; ++r) m += ise(subject, r, "itsmc") / 3, md += (ise(subject, r, "aitsmc") - ise(subject, r, "itsmc")) / 3;
    double ss = 0, ssd = 0;
    for (int r = 0; r < 3; ++r) {
      ss += std::pow(ise(subject, r, "itsmc") - m, 2);
      ssd += std::pow(ise(subject, r, "aitsmc") - ise(subject, r, "itsmc") - md, 2);
    }
    meanOfMeans += m / 2;
    variance += ss / 2 / 2;
    diffVariance += ssd / 2 / 2;
  }
  const nlohmann::json& itsmc = sc.at("controllers").at("itsmc").at("ISE");
  EXPECT_NEAR(itsmc.at("mean").get<double>(), meanOfMeans, 1e-12 * meanOfMeans);
  EXPECT_NEAR(itsmc.at("within_subject_sd").get<double>(), std::sqrt(variance), 1e-9 * std::sqrt(variance));
  EXPECT_GT(itsmc.at("within_subject_sd").get<double>(), 0.0);
  const nlohmann::json& paired = sc.at("paired").at("itsmc").at("ISE").at("finished");
  const double w = paired.at("within_subject_sd").get<double>();
  EXPECT_NEAR(w, std::sqrt(diffVariance), 1e-9 * std::sqrt(diffVariance));
  EXPECT_EQ(paired.at("smaller_than_variability").get<bool>(), std::abs(paired.at("diff_mean").get<double>()) < w);
  EXPECT_EQ(itsmc.at("values").size(), 2u) << "one value per subject";
  fs::remove_all(dir);
  fs::remove_all(single);
}

}  // namespace
