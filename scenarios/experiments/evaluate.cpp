#include "scenarios/experiments/evaluate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numeric>
#include <ostream>
#include <tuple>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/statistics.h"
#include "human_model/population.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/reports/series_h5.h"
#include "scenarios/run/learned_policy.h"
#include "scenarios/run/runner.h"
#include "scenarios/reports/report_html.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string>& evaluateMetrics() {
  static const std::vector<std::string> m = {"ISE", "ITSE", "ACM", "CE", "chattering", "cuff_rms",
                                             "cuff_peak", "effort_ratio", "tracking_ratio",
                                             "reserve_share", "intention_deviation", "tracking_deviation",
                                             "null_space_force"};
  return m;
}

namespace {

struct Subject {
  human::HumanParams params;
  std::string source;
};

double numberOr(const json& j, double fallback) { return j.is_number() ? j.get<double>() : fallback; }

/// The report's metrics of one run (null when the run did not complete).
json reduceRun(const json& run) {
  json m;
  for (const char* k : {"ISE", "ITSE", "ACM", "CE", "chattering", "effort_ratio", "tracking_ratio", "reserve_share"})
    m[k] = run.value(k, json(nullptr));
  m["intention_deviation"] = run.contains("intention_deviation") ? run["intention_deviation"]["max"] : json(nullptr);
  m["tracking_deviation"] = run.value("tracking_deviation", json(nullptr));
  m["null_space_force"] = run.contains("null_space_force") ? run["null_space_force"]["rms"] : json(nullptr);
  double rms = 0, peak = 0;
  bool ok = !run["cuffs"].empty();
  for (const auto& [name, c] : run["cuffs"].items()) {
    ok = ok && c["rms"].is_number() && c["peak"].is_number();
    rms += numberOr(c["rms"], 0) / static_cast<double>(run["cuffs"].size());
    peak = std::max(peak, numberOr(c["peak"], 0));
  }
  m["cuff_rms"] = ok ? json(rms) : json(nullptr);
  m["cuff_peak"] = ok ? json(peak) : json(nullptr);
  m["status"] = run["status"];
  return m;
}

struct Stats {
  double mean{NAN}, sd{NAN}, min{NAN}, max{NAN};
  int n{0};
};
Stats calcStats(const std::vector<double>& v) {
  Stats s;
  std::vector<double> x;
  for (double a : v)
    if (std::isfinite(a)) x.push_back(a);
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  s.mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double ss = 0;
  for (double a : x) ss += (a - s.mean) * (a - s.mean);
  s.sd = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0.0;
  s.min = *std::min_element(x.begin(), x.end());
  s.max = *std::max_element(x.begin(), x.end());
  return s;
}
json toJson(const Stats& s) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"mean", num(s.mean)}, {"sd", num(s.sd)}, {"min", num(s.min)}, {"max", num(s.max)}, {"n", s.n}};
}
/// The 95 % percentile-bootstrap interval of the mean difference (10 000 resamples, seed 1) and
/// the two-sided Wilcoxon signed-rank p-value, over the finite differences.
json pairedTests(const std::vector<double>& d) {
  std::vector<double> x;
  for (double v : d)
    if (std::isfinite(v)) x.push_back(v);
  if (x.empty()) return {{"ci95", nullptr}, {"wilcoxon_p", nullptr}, {"wilcoxon_exact", nullptr}};
  const Interval ci = bootstrapMeanInterval(x, 0.95, 10000, 1);
  const WilcoxonResult w = wilcoxonSignedRank(x);
  return {{"ci95", {ci.lo, ci.hi}}, {"wilcoxon_p", w.p}, {"wilcoxon_exact", w.exact}};
}

std::vector<double> column(const std::vector<json>& jobs, const std::string& ctrl, const std::string& metric) {
  std::vector<double> v;
  for (const json& j : jobs) v.push_back(numberOr(j["metrics"][ctrl].value(metric, json(nullptr)), NAN));
  return v;
}

/// One (scenario, subject)'s repeats as one job: every metric's mean over the repeats (null when
/// a repeat lacks it), status "ok" only when every repeat finished (else the first other
/// status), and each metric's values per repeat under "repeats" (for pooledSd).
json collapseRepeats(const std::vector<json>& reps, const std::vector<std::string>& controllers) {
  json out = reps.front();
  out.erase("repeat");
  for (const auto& c : controllers) {
    json& m = out["metrics"][c];
    for (const auto& metric : evaluateMetrics()) {
      double sum = 0;
      bool all = true;
      json values = json::array();
      for (const json& r : reps) {
        const double v = numberOr(r["metrics"][c].value(metric, json(nullptr)), NAN);
        all = all && std::isfinite(v);
        sum += v;
        values.push_back(std::isfinite(v) ? json(v) : json(nullptr));
      }
      m[metric] = all ? json(sum / static_cast<double>(reps.size())) : json(nullptr);
      m["repeats"][metric] = values;
    }
    for (const json& r : reps)
      if (r["metrics"][c]["status"] != "ok") {
        m["status"] = r["metrics"][c]["status"];
        break;
      }
  }
  return out;
}

/// sqrt of the mean over subjects of the sample variance over their repeats of metric `m` of
/// controller `a` (of a - b with `b`), over the subjects where every repeat has the value(s);
/// null with fewer than one such subject.
json pooledSd(const std::vector<json>& jobs, const std::string& a, const std::string& m, const std::string& b = "") {
  double variance = 0;
  int n = 0;
  for (const json& j : jobs) {
    const json& ra = j["metrics"][a]["repeats"][m];
    const json* rb = b.empty() ? nullptr : &j["metrics"][b]["repeats"][m];
    std::vector<double> v;
    bool all = ra.is_array() && ra.size() >= 2 && (!rb || (rb->is_array() && rb->size() == ra.size()));
    for (std::size_t r = 0; all && r < ra.size(); ++r) {
      all = ra[r].is_number() && (!rb || (*rb)[r].is_number());
      if (all) v.push_back(ra[r].get<double>() - (rb ? (*rb)[r].get<double>() : 0.0));
    }
    if (!all) continue;
    double mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    variance += ss / static_cast<double>(v.size() - 1);
    ++n;
  }
  return n > 0 ? json(std::sqrt(variance / n)) : json(nullptr);
}

}  // namespace

bool finished(const json& job, const std::string& ctrl) { return job["metrics"][ctrl]["status"] == "ok"; }

PairedOutcome comparePaired(const std::vector<json>& jobs, const std::string& a, const std::string& b,
                            const std::string& metric) {
  PairedOutcome o;
  for (const json& j : jobs) {
    const bool fa = finished(j, a), fb = finished(j, b);
    o.notFinishedA += !fa;
    o.notFinishedB += !fb;
    if (fa && fb) {
      const double x = numberOr(j["metrics"][a][metric], NAN), y = numberOr(j["metrics"][b][metric], NAN);
      if (x < y) ++o.wins;
      else if (y < x) ++o.losses;
      else ++o.ties;
    } else if (fa) {
      ++o.wins;  // b stopped or failed: a loss for b
    } else if (fb) {
      ++o.losses;
    } else {
      ++o.ties;
    }
  }
  return o;
}

namespace {

/// Subjects (job indices) on which every compared controller finished.
std::vector<bool> allFinished(const std::vector<json>& jobs, const std::vector<std::string>& ctrls) {
  std::vector<bool> out;
  for (const json& j : jobs) {
    bool all = true;
    for (const auto& c : ctrls) all = all && finished(j, c);
    out.push_back(all);
  }
  return out;
}

}  // namespace

EvaluateReport runEvaluate(const EvaluateOptions& o, std::ostream* progress) {
  EXO_THROW_UNLESS(!o.scenarios.empty(), "evaluate needs at least one scenario (--scenarios)");
  EXO_THROW_UNLESS(!o.controllers.empty(), "evaluate needs at least one controller");
  const fs::path policy = o.policy.empty() ? defaultPolicyPath() : o.policy;
  const bool withAitsmc = std::find(o.controllers.begin(), o.controllers.end(), "aitsmc") != o.controllers.end();
  if (withAitsmc) EXO_THROW_UNLESS(fs::exists(policy), "policy file '{}' does not exist", policy.string());

  std::vector<Scenario> scenarios;
  for (const auto& p : o.scenarios) scenarios.push_back(loadScenario(p));
  auto specFor = [&](const Scenario& s, const std::string& c) {
    ControllerSpec spec = findControllerSpec(s, c);
    if (c == "aitsmc") {
      spec.policy = policy.string();
      spec.policyKey = o.policy.empty() ? "" : "--policy";
    }
    return spec;
  };
  // Every plan compiles (the policy read and verified) before any output exists or any run starts.
  for (const Scenario& s : scenarios) {
    std::vector<ControllerSpec> specs;
    for (const std::string& c : o.controllers) specs.push_back(specFor(s, c));
    checkPlans(s, specs, o.duration);
  }
  std::vector<Subject> subjects;
  const human::PopulationSampler sampler(o.seed);
  for (int i = 0; i < o.sampledSubjects; ++i) {
    human::HumanParams h = sampler.sample(static_cast<std::uint64_t>(i));
    subjects.push_back({h, h.name});
  }
  if (o.presets)
    for (const char* p : human::subjectPresetNames()) subjects.push_back({human::makeSubject(p), std::string("preset ") + p});
  for (const auto& h : o.extraSubjects) subjects.push_back({h, h.name});
  EXO_THROW_UNLESS(!subjects.empty(), "evaluate needs at least one subject");

  json optionsJson = {{"policy", withAitsmc ? fs::absolute(policy).lexically_normal().string() : ""},
                      {"policy_bytes", withAitsmc ? readFile(policy).size() : 0},
                      {"scenarios", json::array()}, {"sampled_subjects", o.sampledSubjects},
                      {"seed", o.seed}, {"presets", o.presets}, {"controllers", o.controllers},
                      {"duration", o.duration ? json(*o.duration) : json(nullptr)}};
  if (o.repeats > 1) optionsJson["repeats"] = o.repeats;  // absent at 1: earlier evaluations resume
  for (const auto& p : o.scenarios) optionsJson["scenarios"].push_back(fs::absolute(p).lexically_normal().string());
  for (const auto& s : subjects) optionsJson["subjects"].push_back(s.source);
  const fs::path jobsDir = o.out / "jobs";
  if (!o.out.empty()) {
    fs::create_directories(jobsDir);
    const fs::path optFile = o.out / "evaluate_options.json";
    if (fs::exists(optFile)) {
      EXO_THROW_UNLESS(json::parse(readFile(optFile)) == optionsJson,
                       "{} holds an evaluation with other options (evaluate_options.json); use another --out",
                       o.out.string());
    } else {
      writeFileAtomically(optFile, optionsJson.dump(2) + "\n");
    }
  }

  EXO_THROW_UNLESS(o.repeats >= 1 && o.repeats <= 1000, "--repeats must be in [1, 1000], got {}", o.repeats);
  const auto nr = static_cast<std::size_t>(o.repeats);
  // Jobs: scenario-major, then subject, then repeat (the human's motor noise reseeded).
  const std::size_t nJobs = scenarios.size() * subjects.size() * nr;
  std::vector<json> jobs(nJobs);
  auto indices = [&](std::size_t k) {
    const std::size_t r = k % nr, sj = k / nr;
    return std::tuple{sj / subjects.size(), sj % subjects.size(), r};
  };
  auto jobName = [&](std::size_t k) {
    const auto [si, ji, r] = indices(k);
    return r == 0 ? fmt::format("s{}_{}", si, ji) : fmt::format("s{}_{}_r{}", si, ji, r);
  };
  std::atomic<std::size_t> done{0};
  std::mutex printMutex;
  const auto wall0 = std::chrono::steady_clock::now();
  EXO_THROW_UNLESS(o.shardCount >= 1 && o.shardRank >= 0 && o.shardRank < o.shardCount, "evaluate: shard {} of {}",
                   o.shardRank, o.shardCount);
  EXO_THROW_UNLESS(o.shardCount == 1 || !o.out.empty(),
                   "a distributed evaluation needs --out DIR (the ranks share its jobs/ files)");
  const auto shards = static_cast<std::size_t>(o.shardCount);
  EXO_THROW_UNLESS(!o.keepSeries || !o.out.empty(), "--keep-series needs --out DIR (the series go to DIR/{})", kSeriesFile);
  const fs::path seriesFile = o.out / kSeriesFile;
  // A job's group in series.h5 and its identity (its scenario and subject; the options are
  // checked as a whole by evaluate_options.json).
  auto seriesPart = [&](std::size_t k) {
    const auto [si, ji, r] = indices(k);
    std::string subject = subjects[ji].source;
    std::replace(subject.begin(), subject.end(), '/', '_');
    const std::string group = scenarios[si].name + "/" + subject + (nr > 1 ? fmt::format("_r{}", r) : "");
    return SeriesPart{jobsDir / (jobName(k) + ".h5"), group, group,
                      {{"scenario", scenarios[si].file}, {"subject", subjects[ji].source},
                       {"job_file", "jobs/" + jobName(k) + ".json"}}};
  };
  parallelFor(nJobs, o.threads, [&](std::size_t k) {
    if (k % shards != static_cast<std::size_t>(o.shardRank)) return;  // another rank's job
    const auto [si, ji, r] = indices(k);
    const fs::path jobFile = jobsDir / (jobName(k) + ".json");
    if (!o.out.empty() && fs::exists(jobFile) && (!o.keepSeries || haveSeriesPart(seriesPart(k), seriesFile))) {
      jobs[k] = json::parse(readFile(jobFile));
    } else {
      Scenario s = scenarios[si];
      s.trial = static_cast<int>(r);
      s.subject = subjects[ji].params.name;
      s.subjectParams = subjects[ji].params;
      // Metrics online, the human's posture on disk for the tracking deviation.
      const std::optional<AtomicDirectory> scratch = makeTraceScratch(s, std::nullopt);
      std::optional<H5SeriesFile> h5;
      if (o.keepSeries) h5.emplace(seriesPart(k).file);
      auto recording = [&](const std::string& name) {
        RecordPlan rec;
        rec.series = false;
        if (scratch) rec.humanTrace = scratch->path() / (name + ".trace");
        if (h5)
          rec.sinks.push_back(
              h5->runWriter(name, outputStride(s), s.controlPeriod, CsvColumns{s.outputColumns}, s.outputCompression));
        return rec;
      };
      const RunResult base = runHumanOnly(s, o.duration, recording("human_only"));
      json metrics;
      for (const std::string& c : o.controllers) {
        const RunResult r = runController(s, specFor(s, c), o.duration, recording(c));
        metrics[c] = reduceRun(calcRunSummary(r, base));
        if (c == "aitsmc") metrics[c]["gain_source"] = r.gainSource;
      }
      jobs[k] = {{"scenario", s.name}, {"subject", subjects[ji].source}, {"metrics", metrics}};
      if (nr > 1) jobs[k]["repeat"] = r;
      if (h5) h5->commit();  // before the job's file: a finished job's series are on disk
      if (!o.out.empty()) writeFileAtomically(jobFile, jobs[k].dump() + "\n");
    }
    const std::size_t n = ++done;
    if (progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::lock_guard<std::mutex> lock(printMutex);
      *progress << fmt::format("[{}/{}] {} / {}  ({:.0f} s, ETA {:.0f} s)\n", n, nJobs, scenarios[si].name,
                               subjects[ji].source, el, el / static_cast<double>(n) * static_cast<double>(nJobs - n));
    }
  });

  if (o.shardCount > 1) return {};  // rank 0 aggregates once every rank has finished

  // Aggregation, over subjects: with repeats, each subject's repeats as one job (collapseRepeats).
  const std::vector<json> runsByRepeat = std::move(jobs);
  jobs.clear();
  for (std::size_t k = 0; k < nJobs; k += nr)
    jobs.push_back(nr == 1 ? runsByRepeat[k]
                           : collapseRepeats(std::vector<json>(runsByRepeat.begin() + static_cast<long>(k),
                                                               runsByRepeat.begin() + static_cast<long>(k + nr)),
                                             o.controllers));
  EvaluateReport rep;
  json& sum = rep.summary;
  sum["options"] = optionsJson;
  sum["metric_definitions"] = metricDefinitions();
  std::string& t = rep.table;
  for (std::size_t si = 0; si < scenarios.size(); ++si) {
    const Scenario& sc = scenarios[si];
    std::vector<json> js(jobs.begin() + static_cast<long>(si * subjects.size()),
                         jobs.begin() + static_cast<long>((si + 1) * subjects.size()));
    json sj;
    std::map<std::string, int> wins;
    for (const json& j : js) {
      std::string best;
      double bestIse = INFINITY;
      for (const auto& c : o.controllers) {
        // A run that stopped or failed cannot win: its numbers include the damping mode.
        const double v = finished(j, c) ? numberOr(j["metrics"][c]["ISE"], INFINITY) : INFINITY;
        if (v < bestIse) bestIse = v, best = c;
      }
      if (!best.empty()) ++wins[best];
    }
    const std::vector<bool> complete = allFinished(js, o.controllers);
    const int nComplete = static_cast<int>(std::count(complete.begin(), complete.end(), true));
    sj["complete_subjects"] = nComplete;
    t += fmt::format("\n{} ({} subjects: {} sampled with seed {}{}; {} s each)\n", sc.name, subjects.size(),
                     o.sampledSubjects, o.seed, o.presets ? " + the 4 presets" : "",
                     o.duration.value_or(sc.duration));
    t += fmt::format("means over the {} of {} subjects on which every controller finished (no protective stop, "
                     "no failure); stops = runs ended by a protective stop\n", nComplete, js.size());
    t += fmt::format("{:<10} {:>21} {:>21} {:>10} {:>10} {:>9} {:>9} {:>8} {:>9} {:>5} {:>5}\n", "controller",
                     "ISE mean (sd)", "ITSE mean (sd)", "CE", "chatter", "cuff rms", "cuff pk", "effort", "track_dev",
                     "wins", "stops");
    for (const auto& c : o.controllers) {
      json cj;
      for (const auto& m : evaluateMetrics()) {
        const std::vector<double> v = column(js, c, m);
        cj[m] = toJson(calcStats(v));
        json values = json::array();
        for (double x : v) values.push_back(std::isfinite(x) ? json(x) : json(nullptr));
        cj[m]["values"] = values;
      }
      int failed = 0, stops = 0;
      for (const json& j : js) {
        failed += j["metrics"][c]["status"] != "ok";
        stops += j["metrics"][c]["status"] == "safety_stop";
      }
      cj["runs_not_ok"] = failed;
      cj["stops"] = stops;
      // Over the subjects where every compared run finished (what the table shows).
      for (const auto& m : evaluateMetrics()) {
        const std::vector<double> v = column(js, c, m);
        std::vector<double> fin;
        for (std::size_t i = 0; i < v.size(); ++i)
          if (complete[i]) fin.push_back(v[i]);
        const Stats st = calcStats(fin);
        cj[m]["finished"] = {{"mean", std::isfinite(st.mean) ? json(st.mean) : json(nullptr)},
                             {"sd", std::isfinite(st.sd) ? json(st.sd) : json(nullptr)}, {"n", st.n}};
      }
      if (nr > 1)
        for (const auto& m : evaluateMetrics()) cj[m]["within_subject_sd"] = pooledSd(js, c, m);
      cj.update(describeController(findControllerSpec(sc, c)));  // params, safety_params, tuning
      sj["controllers"][c] = cj;
      sj["wins"][c] = wins[c];
      auto mean = [&](const char* m) {
        return cj[m]["finished"]["mean"].is_number() ? cj[m]["finished"]["mean"].get<double>() : NAN;
      };
      auto sd = [&](const char* m) {
        return cj[m]["finished"]["sd"].is_number() ? cj[m]["finished"]["sd"].get<double>() : NAN;
      };
      t += fmt::format("{:<10} {:>21} {:>21} {:>10.4g} {:>10.4g} {:>9.4g} {:>9.4g} {:>8.4g} {:>9.4g} {:>5} {:>5}{}\n", c,
                       fmt::format("{:.4g} ({:.2g})", mean("ISE"), sd("ISE")),
                       fmt::format("{:.4g} ({:.2g})", mean("ITSE"), sd("ITSE")), mean("CE"), mean("chattering"),
                       mean("cuff_rms"), mean("cuff_peak"), mean("effort_ratio"), mean("tracking_deviation"), wins[c],
                       stops, failed > stops ? fmt::format("  ({} runs failed)", failed - stops) : "");
    }
    if (withAitsmc) {
      t += "paired vs aitsmc (aitsmc - other over the subjects where both finished: mean [95% bootstrap interval] "
           "Wilcoxon signed-rank p; negative = aitsmc lower; a protective stop or failure is a loss for the "
           "controller that stopped):\n";
      for (const auto& c : o.controllers) {
        if (c == "aitsmc") continue;
        json pj;
        const PairedOutcome po = comparePaired(js, "aitsmc", c, "ISE");
        const int winsA = po.wins, lossesA = po.losses, ties = po.ties, stopsA = po.notFinishedA, stopsB = po.notFinishedB;
        pj["ISE_outcome"] = {{"aitsmc_wins", winsA}, {"aitsmc_losses", lossesA}, {"ties", ties},
                             {"aitsmc_not_finished", stopsA}, {"other_not_finished", stopsB}};
        for (const char* m : {"ISE", "CE", "chattering", "cuff_rms"}) {
          const std::vector<double> a = column(js, "aitsmc", m), b = column(js, c, m);
          std::vector<double> d;
          int better = 0;
          for (std::size_t i = 0; i < a.size(); ++i) {
            d.push_back(a[i] - b[i]);
            better += a[i] < b[i];
          }
          const Stats st = calcStats(d);
          std::vector<double> dFin;
          for (std::size_t i = 0; i < js.size(); ++i)
            if (finished(js[i], "aitsmc") && finished(js[i], c)) dFin.push_back(d[i]);
          const Stats sf = calcStats(dFin);
          pj[m] = {{"diff_mean", std::isfinite(st.mean) ? json(st.mean) : json(nullptr)},
                   {"diff_sd", std::isfinite(st.sd) ? json(st.sd) : json(nullptr)},
                   {"aitsmc_lower", better}, {"n", st.n},
                   {"finished", {{"diff_mean", std::isfinite(sf.mean) ? json(sf.mean) : json(nullptr)},
                                 {"diff_sd", std::isfinite(sf.sd) ? json(sf.sd) : json(nullptr)}, {"n", sf.n}}}};
          pj[m].update(pairedTests(d));
          pj[m]["finished"].update(pairedTests(dFin));
          if (nr > 1) {
            // The human's own variability of the difference: its SD over a subject's repeats,
            // pooled over the subjects where both finished every repeat.
            const json w = pooledSd(js, "aitsmc", m, c);
            pj[m]["finished"]["within_subject_sd"] = w;
            pj[m]["finished"]["smaller_than_variability"] =
                w.is_number() && std::isfinite(sf.mean) ? json(std::abs(sf.mean) < w.get<double>()) : json(nullptr);
          }
        }
        sj["paired"][c] = pj;
        auto num = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
        auto f = [&](const char* m) {
          const json& x = pj[m]["finished"];
          const bool ci = x["ci95"].is_array();
          return fmt::format("{:+.3g} [{:+.3g}, {:+.3g}] p {:.2g} (n {})", num(x["diff_mean"]),
                             ci ? num(x["ci95"][0]) : NAN, ci ? num(x["ci95"][1]) : NAN, num(x["wilcoxon_p"]),
                             x["n"].get<int>());
        };
        t += fmt::format("  vs {:<10} ISE {}  aitsmc wins {} / loses {} / ties {} (stops: aitsmc {}, {} {})\n"
                         "  {:13} cuff_rms {}  CE {}  chattering {}\n",
                         c, f("ISE"), winsA, lossesA, ties, stopsA, c, stopsB, "", f("cuff_rms"), f("CE"),
                         f("chattering"));
      }
    }
    // The paper's reductions, as ratios only (absolute values are not comparable, docs/architecture.md correction 8).
    auto meanIse = [&](const std::string& c) {  // over the subjects where every run finished
      return sj["controllers"].contains(c) && sj["controllers"][c]["ISE"]["finished"]["mean"].is_number()
                 ? sj["controllers"][c]["ISE"]["finished"]["mean"].get<double>() : NAN;
    };
    if (withAitsmc && !sc.paperTable.empty()) {
      json pj = {{"table", sc.paperTableName}, {"note", "relative ISE reductions 1 - ISE(aitsmc)/ISE(other), means over the subjects where "
                                                        "every run finished; the "
                                                        "paper's absolute values are not comparable (docs/architecture.md correction 8)"}};
      for (const char* other : {"smc", "passivity", "itsmc"}) {
        const auto pa = sc.paperTable.find("aitsmc"), po = sc.paperTable.find(other);
        const double paper = pa != sc.paperTable.end() && po != sc.paperTable.end() ? 1.0 - pa->second.ise / po->second.ise : NAN;
        const double ours = 1.0 - meanIse("aitsmc") / meanIse(other);
        pj[other] = {{"ours", std::isfinite(ours) ? json(ours) : json(nullptr)},
                     {"paper", std::isfinite(paper) ? json(paper) : json(nullptr)}};
        if (std::isfinite(ours) || std::isfinite(paper))
          t += fmt::format("  ISE reduction of aitsmc vs {:<9}: ours {:+.1f}%, paper ({}) {:+.1f}%\n", other,
                           100 * ours, sc.paperTableName, 100 * paper);
      }
      sj["paper"] = pj;
    }
    sj["subjects"] = optionsJson["subjects"];
    sum["scenarios"][sc.name] = sj;
  }
  for (const auto& c : o.controllers)
    for (const auto& m : evaluateMetrics()) {
      const Stats st = calcStats(column(jobs, c, m));
      sum["controllers"][c][m] = {{"mean", std::isfinite(st.mean) ? json(st.mean) : json(nullptr)},
                                  {"sd", std::isfinite(st.sd) ? json(st.sd) : json(nullptr)}, {"n", st.n}};
    }
  sum["subjects"] = json::array();
  for (const auto& s : subjects) sum["subjects"].push_back({{"name", s.params.name}, {"source", s.source},
                                                            {"mass", s.params.body_mass}, {"height", s.params.height}});
  if (o.keepSeries) sum["series"] = {{"file", kSeriesFile}, {"groups", "<scenario>/<subject source>/<run>"}};
  if (!o.out.empty()) {
    writeFileAtomically(o.out / "summary.json", sum.dump(2) + "\n");
    if (o.keepSeries) {
      std::vector<SeriesPart> parts;
      for (std::size_t k = 0; k < nJobs; ++k) parts.push_back(seriesPart(k));
      const std::uint64_t bytes = mergeSeriesParts(seriesFile, parts, json(o.scenarios).dump(), sum.dump(2) + "\n");
      if (progress) *progress << fmt::format("kept series in {} ({:.1f} MB)\n", seriesFile.string(), static_cast<double>(bytes) / 1e6);
    }
    writeReport(o.out);
  }
  return rep;
}

}  // namespace exo::scenarios
