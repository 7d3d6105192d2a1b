#include "scenarios/experiments/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "core/hash.h"
#include "core/parallel.h"
#include "core/error.h"
#include "core/version.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/reports/series_h5.h"
#include "scenarios/run/runner.h"

namespace exo::scenarios {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A checkpoint's fingerprint: FNV-1a 64 of the job's description (it only tells sweeps apart).
std::string fingerprint(const std::string& text) { return fmt::format("{:016x}", fnv1a64(text)); }

fs::path jobSeriesFile(const SweepOptions& opt, std::size_t j) {
  return opt.checkpointDir / "series" / fmt::format("job_{:05d}.h5", j);
}

json runJob(const Scenario& sc, const std::vector<ControllerSpec>& specs, const SweepOptions& opt,
            const human::HumanParams& subject, std::optional<double> frequency, std::size_t j,
            const std::string& fingerprint) {
  // Metrics online; the strap analysis keeps t and the cuff vectors (its spectrum needs the whole
  // |f|); the human's posture goes to disk for the tracking deviation; --keep-series streams every
  // run into the job's series file.
  const std::optional<AtomicDirectory> scratch = makeTraceScratch(sc, std::nullopt);
  std::optional<H5SeriesFile> h5;
  if (!opt.seriesFile.empty()) h5.emplace(jobSeriesFile(opt, j));
  auto recording = [&](const std::string& name, bool strap) {
    RecordPlan rec;
    rec.series = false;
    rec.strapSeries = strap;
    if (scratch) rec.humanTrace = scratch->path() / (name + ".trace");
    if (h5)
      rec.sinks.push_back(
          h5->runWriter(name, outputStride(sc), sc.controlPeriod, CsvColumns{sc.outputColumns}, sc.outputCompression));
    return rec;
  };
  const RunResult base = runHumanOnly(sc, opt.duration, recording("human_only", false));
  json controllers = json::object();
  for (const ControllerSpec& spec : specs) {
    const RunResult r = runController(sc, spec, opt.duration, recording(spec.name, true));
    json m = calcRunSummary(r, base);
    m.erase("wall_time");  // the only number that differs between identical runs
    m["strap_analysis"] = analyzeRun(r, sc, opt.analysis);
    controllers[spec.name] = m;
  }
  json human = humanOnlySummary(base);
  human.erase("status_message");
  if (h5) {
    h5->setAttribute("/", "fingerprint", fingerprint);
    h5->commit();  // before the checkpoint: a checkpointed job's series are on disk
  }
  return {{"subject", subjectFeatures(subject)},
          {"frequency", frequency ? json(*frequency) : json(nullptr)},
          {"human_only", human},
          {"controllers", controllers}};
}

}  // namespace

Scenario makeJobScenario(const Scenario& s, const human::HumanParams& subject, std::optional<double> frequency,
                         int repeat) {
  Scenario out = withSubject(s, subject);
  out.trial = repeat;
  if (frequency)
    for (TaskSegment& seg : out.task)
      if (seg.kind == TaskSegment::Kind::kSinusoid) seg.frequency = *frequency;
  return out;
}

std::vector<SweepJob> runSweep(const Scenario& s, const std::vector<human::HumanParams>& subjects,
                               const SweepOptions& opt) {
  EXO_THROW_UNLESS(!subjects.empty(), "sweep: no subjects");
  EXO_THROW_UNLESS(opt.threads >= 1 && opt.threads <= 64, "--threads must be in [1, 64], got {}", opt.threads);
  EXO_THROW_UNLESS(s.mode == RunMode::kCoSimulation, "sweep: scenario {} is exo-only (no subject to vary)", s.name);
  for (double f : opt.frequencies) EXO_THROW_UNLESS(f > 0 && f <= 20, "--frequencies: each must be in (0, 20] Hz, got {}", f);
  if (!opt.frequencies.empty()) {
    bool sinusoid = false;
    for (const auto& seg : s.task) sinusoid = sinusoid || seg.kind == TaskSegment::Kind::kSinusoid;
    EXO_THROW_UNLESS(sinusoid, "--frequencies: scenario {} has no sinusoid task segment", s.name);
  }
  std::vector<ControllerSpec> specs;
  if (opt.controllers.empty()) specs = s.controllers;
  else
    for (const auto& n : opt.controllers) specs.push_back(findControllerSpec(s, n));
  EXO_THROW_UNLESS(!specs.empty(), "sweep: no controllers to run");
  checkPlans(s, specs, opt.duration);  // every policy verified before a checkpoint or a run exists

  EXO_THROW_UNLESS(opt.repeats >= 1 && opt.repeats <= 1000, "--repeats must be in [1, 1000], got {}", opt.repeats);
  const std::size_t nf = std::max<std::size_t>(1, opt.frequencies.size());
  const auto nr = static_cast<std::size_t>(opt.repeats);
  std::vector<SweepJob> jobs(subjects.size() * nf * nr);
  std::vector<Scenario> scenarios;
  std::vector<std::string> prints;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    jobs[j].subject = j / (nf * nr);
    if (!opt.frequencies.empty()) jobs[j].frequency = opt.frequencies[j / nr % nf];
    jobs[j].repeat = static_cast<int>(j % nr);
    scenarios.push_back(makeJobScenario(s, subjects[jobs[j].subject], jobs[j].frequency, jobs[j].repeat));
    json names = json::array();
    for (const auto& c : specs) names.push_back({{"name", c.name}, {"params", c.params}, {"safety", c.safety}});
    json key = {{"scenario", toJson(scenarios.back())}, {"controllers", names},
                      {"duration", opt.duration ? json(*opt.duration) : json(nullptr)},
                      {"threshold", opt.analysis.threshold}, {"cutoff", opt.analysis.cutoff},
                      {"exozero", kVersion}};
    if (jobs[j].repeat > 0) key["repeat"] = jobs[j].repeat;
    prints.push_back(fingerprint(key.dump()));
  }

  for (std::size_t j = 0; j < jobs.size(); ++j) jobs[j].fingerprint = prints[j];
  EXO_THROW_UNLESS(opt.seriesFile.empty() || !opt.checkpointDir.empty(), "--keep-series needs --out DIR");
  if (!opt.seriesFile.empty()) {
    std::set<std::string> used;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      std::string g = subjects[jobs[j].subject].name;
      if (jobs[j].frequency) g += fmt::format("_{:g}Hz", *jobs[j].frequency);
      if (opt.repeats > 1) g += fmt::format("_r{}", jobs[j].repeat);
      if (g.empty() || g.find('/') != std::string::npos || g == "." || !used.insert(g).second)
        g = fmt::format("job_{:05d}_{}", j, g);
      std::replace(g.begin(), g.end(), '/', '_');
      used.insert(g);
      jobs[j].seriesGroup = g;
    }
  }
  auto seriesPart = [&](std::size_t j) {
    return SeriesPart{jobSeriesFile(opt, j), jobs[j].seriesGroup, prints[j], {}};
  };
  auto checkpointFile = [&](std::size_t j) { return opt.checkpointDir / fmt::format("job_{:05d}.json", j); };
  std::size_t resumed = 0;
  std::vector<bool> pending(jobs.size(), true);
  if (!opt.checkpointDir.empty()) {
    fs::create_directories(opt.checkpointDir);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const fs::path f = checkpointFile(j);
      if (!fs::exists(f)) continue;
      if (!opt.seriesFile.empty() && !haveSeriesPart(seriesPart(j), opt.seriesFile)) continue;  // runs again
      json c;
      try {
        c = json::parse(readFile(f));
      } catch (const json::exception& e) {
        EXO_THROW("{}: unreadable checkpoint ({}); remove it to run that job again", f.string(), e.what());
      }
      EXO_THROW_UNLESS(c.value("fingerprint", "") == prints[j],
                       "{}: checkpoint of a different sweep (scenario, subject, controllers or options "
                       "differ); use another --out or remove the directory", f.string());
      jobs[j].record = c.at("record");
      jobs[j].resumed = true;
      pending[j] = false;
      ++resumed;
    }
  }

  EXO_THROW_UNLESS(opt.shardCount >= 1 && opt.shardRank >= 0 && opt.shardRank < opt.shardCount,
                   "sweep: shard {} of {}", opt.shardRank, opt.shardCount);
  EXO_THROW_UNLESS(opt.shardCount == 1 || !opt.checkpointDir.empty(),
                   "a distributed sweep needs --out DIR (the ranks share its checkpoints)");
  const auto shards = static_cast<std::size_t>(opt.shardCount);
  std::vector<std::size_t> todo;
  for (std::size_t j = 0; j < jobs.size(); ++j)
    if (pending[j] && j % shards == static_cast<std::size_t>(opt.shardRank)) todo.push_back(j);
  std::size_t done = resumed;
  std::mutex mutex;
  if (opt.progress) opt.progress(done, jobs.size(), resumed);
  // On an error no further job starts; the finished ones stay checkpointed.
  parallelFor(todo.size(), opt.threads, [&](std::size_t i) {
    const std::size_t j = todo[i];
    json rec = runJob(scenarios[j], specs, opt, subjects[jobs[j].subject], jobs[j].frequency, j, prints[j]);
    // Through text and back, so a fresh job and a resumed one hold the very same doubles.
    const std::string text = json{{"fingerprint", prints[j]}, {"job", j}, {"record", rec}}.dump();
    if (!opt.checkpointDir.empty()) writeFileAtomically(checkpointFile(j), text + "\n");
    jobs[j].record = json::parse(text).at("record");
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (opt.progress) opt.progress(done, jobs.size(), resumed);
  });
  return jobs;
}

json repeatVariability(const std::vector<SweepJob>& jobs, const std::string& controller, const std::string& pointer) {
  // Groups: the jobs of one (subject, frequency), in job order (repeats are adjacent).
  std::vector<std::vector<double>> groups;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (i == 0 || jobs[i].repeat == 0) groups.emplace_back();
    const json& m = jobs[i].record.at("controllers").at(controller);
    const json::json_pointer p(pointer);
    if (m.contains(p) && m.at(p).is_number() && std::isfinite(m.at(p).get<double>())) groups.back().push_back(m.at(p).get<double>());
  }
  double variance = 0;
  int withSpread = 0;
  std::vector<double> means;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    double mean = 0;
    for (double x : g) mean += x;
    mean /= static_cast<double>(g.size());
    means.push_back(mean);
    if (g.size() < 2) continue;
    double ss = 0;
    for (double x : g) ss += (x - mean) * (x - mean);
    variance += ss / static_cast<double>(g.size() - 1);
    ++withSpread;
  }
  const Distribution between = calcDistribution(means);
  return {{"within_subject_sd", withSpread ? json(std::sqrt(variance / withSpread)) : json(nullptr)},
          {"between_subject_sd", between.n >= 2 ? json(between.sd) : json(nullptr)},
          {"groups", static_cast<int>(means.size())}};
}

std::uint64_t writeSweepSeries(const SweepOptions& opt, const std::vector<SweepJob>& jobs, const json& summary) {
  EXO_DEMAND(!opt.seriesFile.empty(), "writeSweepSeries without SweepOptions::seriesFile");
  std::vector<SeriesPart> parts;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const json& rec = jobs[j].record;
    parts.push_back({jobSeriesFile(opt, j), jobs[j].seriesGroup, jobs[j].fingerprint,
                     {{"subject", rec.at("subject").at("name").get<std::string>()},
                      {"job", std::to_string(j)},
                      {"frequency", jobs[j].frequency ? fmt::format("{:g}", *jobs[j].frequency) : std::string()}}});
  }
  return mergeSeriesParts(opt.seriesFile, parts, summary.at("scenario").dump(2), summary.dump(2) + "\n");
}

std::vector<std::pair<std::string, std::string>> sweepMetricPointers(const std::vector<std::string>& cuffs) {
  std::vector<std::pair<std::string, std::string>> out = {
      {"/ISE", "N^2 m^2 s"}, {"/ITSE", "N^2 m^2 s^2"}, {"/ACM", "N m"}, {"/CE", "N^2 m^2 s"},
      {"/chattering", "N m/s"}, {"/effort_ratio", "-"}, {"/tracking_ratio", "-"},
      {"/reserve_share", "-"}, {"/intention_deviation/max", "rad"}};
  for (const auto& c : cuffs) {
    out.push_back({"/cuffs/" + c + "/rms", "N"});
    out.push_back({"/cuffs/" + c + "/peak", "N"});
    out.push_back({"/strap_analysis/" + c + "/time_above", "s"});
    out.push_back({"/strap_analysis/" + c + "/hf_share", "-"});
  }
  out.push_back({"/tracking_deviation", "rad"});
  out.push_back({"/null_space_force/rms", "N"});
  for (const auto& c : cuffs) {
    out.push_back({"/cuffs/" + c + "/pressure/peak", "kPa"});
    out.push_back({"/cuffs/" + c + "/shear/peak", "kPa"});
  }
  return out;
}

namespace {

double numberAt(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<double>() : std::nan("");
}

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string(); }

}  // namespace

SweepReport makeSweepReport(const Scenario& s, const std::vector<SweepJob>& jobs, const json& info) {
  EXO_THROW_UNLESS(!jobs.empty(), "sweep report: no jobs");
  std::vector<std::string> controllers, cuffs;
  for (const auto& [name, _] : jobs.front().record.at("controllers").items()) controllers.push_back(name);
  const json& recordCuffs = jobs.front().record.at("controllers").at(controllers.front()).at("cuffs");
  for (const auto& st : s.straps)  // the scenario's cuff order (json objects sort their keys)
    if (recordCuffs.contains(st.name)) cuffs.push_back(st.name);
  // Controllers in the scenario's order (json objects are sorted by key).
  std::vector<std::string> ordered;
  for (const auto& c : s.controllers)
    if (std::find(controllers.begin(), controllers.end(), c.name) != controllers.end()) ordered.push_back(c.name);
  for (const auto& c : controllers)
    if (std::find(ordered.begin(), ordered.end(), c) == ordered.end()) ordered.push_back(c);
  const auto metrics = sweepMetricPointers(cuffs);

  SweepReport rep;
  int repeats = 1;
  for (const auto& j : jobs) repeats = std::max(repeats, j.repeat + 1);
  const bool repeated = repeats > 1;
  json dist = json::object();
  std::string table = fmt::format("sweep of {} ({}): {} jobs ({} subjects{}); distribution over jobs per controller; "
                                  "worst = the job with the largest value\n",
                                  s.name, s.file, jobs.size(), info.value("subjects", json(0)).dump(),
                                  info.contains("frequencies") && !info["frequencies"].empty()
                                      ? fmt::format(" x {} frequencies", info["frequencies"].size()) : "");
  json stops = json::object();
  for (const auto& c : ordered) {
    int n = 0;
    for (const auto& j : jobs) n += j.record.at("controllers").at(c).at("status") == "safety_stop";
    stops[c] = n;
    table += fmt::format("\n{} ({} of {} runs ended by a protective stop: their metrics include the damping mode)\n"
                         "{:<40} {:>5} {:>11} {:>11} {:>11} {:>11}  {}\n",
                         c, n, jobs.size(), "metric [unit]", "n", "mean", "sd", "min", "max", "worst subject");
    for (const auto& [ptr, unit] : metrics) {
      std::vector<double> x;
      for (const auto& j : jobs) x.push_back(numberAt(j.record.at("controllers").at(c), ptr));
      const Distribution d = calcDistribution(x);
      const std::string name = ptr.substr(1);
      json worst = nullptr;
      if (d.n > 0) {
        const SweepJob& w = jobs[d.argmax];
        worst = {{"job", d.argmax}, {"subject", w.subject}, {"name", w.record["subject"]["name"]},
                 {"frequency", w.record["frequency"]}, {"value", d.max}};
        if (repeated) worst["repeat"] = w.repeat;
      }
      dist[c][name] = {{"unit", unit}, {"n", d.n}, {"mean", d.n ? json(d.mean) : json(nullptr)},
                       {"sd", d.n ? json(d.sd) : json(nullptr)}, {"min", d.n ? json(d.min) : json(nullptr)},
                       {"max", d.n ? json(d.max) : json(nullptr)}, {"worst", worst}};
      auto g = [](double v) { return std::isfinite(v) ? fmt::format("{:>11.4g}", v) : fmt::format("{:>11}", "-"); };
      table += fmt::format("{:<40} {:>5} {} {} {} {}  {}\n", fmt::format("{} [{}]", name, unit), d.n, g(d.mean),
                           g(d.sd), g(d.min), g(d.max),
                           d.n ? jobs[d.argmax].record["subject"]["name"].get<std::string>() : "-");
    }
  }
  json records = json::array();
  for (const auto& j : jobs) {
    records.push_back(j.record);
    if (!j.seriesGroup.empty()) records.back()["series_group"] = j.seriesGroup;
    if (repeated) records.back()["repeat"] = j.repeat;
  }
  json variability = json::object();
  if (repeated) {
    table += fmt::format("\nrepeats: {} per subject{} (the human's motor noise reseeded); within = the SD over a subject's repeats "
                         "(pooled: sqrt of the mean variance), between = the SD of the subjects' means\n"
                         "{:<10} {:<40} {:>11} {:>11} {:>7}\n",
                         repeats, info.contains("frequencies") && !info["frequencies"].empty() ? " and frequency" : "",
                         "controller", "metric [unit]", "within sd", "between sd", "groups");
    for (const auto& c : ordered)
      for (const auto& [ptr, unit] : metrics) {
        const json v = repeatVariability(jobs, c, ptr);
        variability[c][ptr.substr(1)] = v;
        auto g = [](const json& x) { return x.is_number() ? fmt::format("{:>11.4g}", x.get<double>()) : fmt::format("{:>11}", "-"); };
        table += fmt::format("{:<10} {:<40} {} {} {:>7}\n", c, fmt::format("{} [{}]", ptr.substr(1), unit),
                             g(v["within_subject_sd"]), g(v["between_subject_sd"]), v["groups"].get<int>());
      }
  }
  rep.summary = {{"kind", "sweep"},        {"scenario", toJson(s)}, {"info", info},
                 {"controller_order", ordered}, {"cuff_order", cuffs}, {"distributions", dist},
                 {"protective_stops", stops},
                 {"jobs", records}};
  if (repeated) rep.summary["repeat_variability"] = variability;

  std::string csv = "job,subject_index,frequency [Hz],name,sex";
  for (const auto& k : subjectFeatureKeys()) csv += "," + k;
  csv += ",spastic,controller,status";
  for (const auto& [ptr, unit] : metrics) csv += fmt::format(",{} [{}]", ptr.substr(1), unit);
  for (const auto& c : cuffs) csv += fmt::format(",strap_analysis/{0}/impedance [N s/m],strap_analysis/{0}/phase [deg]", c);
  if (repeated) csv += ",repeat";  // last: the columns before keep their places
  csv += '\n';
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const json& r = jobs[i].record;
    for (const auto& c : ordered) {
      const json& m = r.at("controllers").at(c);
      csv += fmt::format("{},{},{},{},{}", i, jobs[i].subject, jobs[i].frequency ? cell(*jobs[i].frequency) : "",
                         r["subject"]["name"].get<std::string>(), r["subject"]["sex"].get<std::string>());
      for (const auto& k : subjectFeatureKeys()) csv += fmt::format(",{}", cell(r["subject"][k].get<double>()));
      csv += fmt::format(",{},{},{}", r["subject"]["spastic"].get<bool>() ? 1 : 0, c, m["status"].get<std::string>());
      for (const auto& [ptr, unit] : metrics) csv += fmt::format(",{}", cell(numberAt(m, ptr)));
      for (const auto& cu : cuffs)
        csv += fmt::format(",{},{}", cell(numberAt(m, "/strap_analysis/" + cu + "/impedance/magnitude")),
                           cell(numberAt(m, "/strap_analysis/" + cu + "/impedance/phase")));
      if (repeated) csv += fmt::format(",{}", jobs[i].repeat);
      csv += '\n';
    }
  }
  rep.csv = csv;
  rep.table = table;
  return rep;
}

}  // namespace exo::scenarios
