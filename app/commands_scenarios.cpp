// `exozero sweep` and `exozero analyze`: the work behind the subcommands main.cpp defines.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "app/distributed.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "scenarios/reports/analyze.h"
#include "scenarios/experiments/fault_campaign.h"
#include "scenarios/experiments/sweep.h"
#include "scenarios/run/plan.h"
#include "scenarios/reports/report_html.h"
#include "scenarios/reports/series_h5.h"

namespace exo::app {

namespace fs = std::filesystem;

namespace {

/// Subjects done / total and the ETA on stderr: one redrawn bar on a terminal, plain lines
/// otherwise (logs, CI).
class ProgressBar {
 public:
  explicit ProgressBar(std::string what) : m_what(std::move(what)), m_tty(::isatty(2) != 0) {}

  void update(std::size_t done, std::size_t total, std::size_t resumed) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_t0).count();
    const std::size_t ran = done - resumed;
    const std::string eta = ran == 0 ? "?" : fmt::format("{:.0f} s", elapsed / static_cast<double>(ran) *
                                                                         static_cast<double>(total - done));
    const std::string tail = fmt::format("{}/{} {}{}, elapsed {:.0f} s, ETA {}", done, total, m_what,
                                         resumed ? fmt::format(" ({} resumed)", resumed) : "", elapsed, eta);
    if (m_tty) {
      const int width = 30;
      const int fill = total ? static_cast<int>(width * done / total) : width;
      std::cerr << "\r[" << std::string(static_cast<std::size_t>(fill), '#')
                << std::string(static_cast<std::size_t>(width - fill), '.') << "] " << tail << "   " << std::flush;
      if (done == total) std::cerr << '\n';
    } else {
      std::cerr << "sweep: " << tail << '\n' << std::flush;
    }
  }

 private:
  std::string m_what;
  bool m_tty;
  std::chrono::steady_clock::time_point m_t0{std::chrono::steady_clock::now()};
};

/// A resumable command's jobs over the launch's ranks (`mpirun -np N`): each rank runs its share
/// of the pending jobs into the shared checkpoints; then rank 0 (or a process alone) runs once
/// more unsharded, every job loaded from its checkpoint or run here, and gets the results; the
/// other ranks get nothing. The progress bar shows only without ranks (one rank's would mislead).
template <class Options, class Run>
auto runShardedWithProgress(Options opt, ProgressBar& bar, Run&& run) -> std::optional<decltype(run(opt))> {
  opt.progress = [&bar](std::size_t done, std::size_t total, std::size_t resumed) { bar.update(done, total, resumed); };
  const std::unique_ptr<learning::Communicator> comm = makeLaunchCommunicator();
  if (comm && comm->size() > 1) opt.progress = nullptr;
  if (!runShares(comm.get(), [&](int rank, int ranks) {
        Options share = opt;
        share.shardRank = rank;
        share.shardCount = ranks;
        run(share);
      }))
    return std::nullopt;
  return run(opt);
}

/// `--subjects N` (sampled) or a file listing one subject per line (preset, sample:SEED:INDEX or
/// a subject .yaml relative to the list; '#' starts a comment).
std::vector<human::HumanParams> readSubjects(const std::string& spec, std::uint64_t seed, nlohmann::json& info) {
  std::vector<human::HumanParams> out;
  const bool count = !spec.empty() && spec.find_first_not_of("0123456789") == std::string::npos;
  if (count) {
    const long n = std::strtol(spec.c_str(), nullptr, 10);
    EXO_THROW_UNLESS(n >= 1 && n <= 100000, "--subjects: expected a count in [1, 100000] or a file, got '{}'", spec);
    const human::PopulationSampler sampler(seed);
    for (long i = 0; i < n; ++i) out.push_back(sampler.sample(static_cast<std::uint64_t>(i)));
    info["subjects"] = n;
    info["population"] = {{"seed", seed}, {"indices", fmt::format("0..{}", n - 1)}};
    return out;
  }
  const fs::path file(spec);
  EXO_THROW_UNLESS(fs::exists(file), "--subjects {}: expected a count or a subject list file (not found)", spec);
  std::istringstream in(readFile(file));
  int lineNo = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNo;
    line = line.substr(0, line.find('#'));
    const auto b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
    if (b == std::string::npos) continue;
    std::string item = line.substr(b, e - b + 1);
    const fs::path p(item);
    if ((p.extension() == ".yaml" || p.extension() == ".yml") && p.is_relative()) item = (file.parent_path() / p).string();
    try {
      out.push_back(human::resolveSubject(item));
    } catch (const Error& err) {
      EXO_THROW("{}:{}: {}", file.string(), lineNo, err.what());
    }
  }
  EXO_THROW_UNLESS(!out.empty(), "{}: no subjects listed", file.string());
  info["subjects"] = out.size();
  info["subject_file"] = file.string();
  return out;
}

/// OUT/checkpoints of a resumable command (empty without --out), checked against --resume; says
/// on stderr when it resumes.
fs::path checkpointsOf(const std::string& out, bool resume, const char* command) {
  if (out.empty()) {
    EXO_THROW_UNLESS(!resume, "--resume needs --out DIR (the checkpoints live there)");
    return {};
  }
  const fs::path dir = fs::path(out) / "checkpoints";
  const bool have = fs::exists(dir) && !fs::is_empty(dir);
  EXO_THROW_UNLESS(!resume || have, "--resume: {} holds no checkpoints to resume from", dir.string());
  if (have) std::cerr << command << ": resuming from the checkpoints in " << dir.string() << '\n';
  return dir;
}

}  // namespace

/// The scenario with --set overrides and the output options (overrides of output.period and
/// output.format, reported as the option when a value is bad).
scenarios::Scenario loadScenarioWithOutput(const std::string& file, std::vector<std::string> sets,
                                                const std::string& outputPeriod, const std::string& outputFormat) {
  std::vector<std::pair<std::string, std::string>> options;  // (option, its --set)
  if (!outputPeriod.empty()) options.emplace_back("--output-period " + outputPeriod, "output.period=" + outputPeriod);
  if (!outputFormat.empty()) options.emplace_back("--output-format " + outputFormat, "output.format=" + outputFormat);
  for (const auto& [option, set] : options) sets.push_back(set);
  try {
    return scenarios::loadScenario(file, sets);
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const auto& [option, set] : options) {
      const std::string prefix = "--set " + set;
      if (msg.rfind(prefix, 0) == 0) throw Error(option + msg.substr(prefix.size()));
    }
    throw;
  }
}

int runSweepCommand(const SweepCommandOptions& o) {
  // Everything is read and checked before any output exists.
  const scenarios::Scenario sc = loadScenarioWithOutput(o.scenario, o.sets, o.outputPeriod, "");
  nlohmann::json info;
  const auto subjects = readSubjects(o.subjects, o.seed, info);
  scenarios::SweepOptions so;
  so.controllers = o.controllers;
  so.threads = o.threads;
  so.duration = o.duration;
  so.frequencies = o.frequencies;
  so.repeats = o.repeats;
  if (o.threshold) so.analysis.threshold = *o.threshold;
  if (o.cutoff) so.analysis.cutoff = *o.cutoff;
  EXO_THROW_UNLESS(so.analysis.threshold >= 0 && so.analysis.cutoff > 0, "--threshold must be >= 0 N and --cutoff > 0 Hz");
  if (o.duration) EXO_THROW_UNLESS(*o.duration > 0 && *o.duration <= 3600, "--duration must be in (0, 3600] s, got {}", *o.duration);
  const fs::path out(o.out);
  so.checkpointDir = checkpointsOf(o.out, o.resume, "sweep");
  if (o.keepSeries) {
    EXO_THROW_UNLESS(!o.out.empty(), "--keep-series needs --out DIR (the series go to DIR/{})", scenarios::kSeriesFile);
    so.seriesFile = out / scenarios::kSeriesFile;
  }
  ProgressBar bar(o.frequencies.empty() ? "subjects" : "subject x frequency runs");
  const auto t0 = std::chrono::steady_clock::now();
  const auto ran = runShardedWithProgress(so, bar, [&](const scenarios::SweepOptions& x) {
    return scenarios::runSweep(sc, subjects, x);
  });
  if (!ran) return 0;  // rank 0 writes the report
  const auto& jobs = *ran;
  info["controllers"] = so.controllers.empty() ? nlohmann::json(nullptr) : nlohmann::json(so.controllers);
  info["duration"] = o.duration ? nlohmann::json(*o.duration) : nlohmann::json(sc.duration);
  info["frequencies"] = o.frequencies;
  info["threshold"] = so.analysis.threshold;
  info["cutoff"] = so.analysis.cutoff;
  info["set"] = o.sets;
  if (o.repeats > 1) info["repeats"] = o.repeats;
  if (o.keepSeries) info["series"] = {{"file", scenarios::kSeriesFile}, {"output_period", sc.outputPeriod > 0 ? sc.outputPeriod : sc.controlPeriod}};
  const auto rep = scenarios::makeSweepReport(sc, jobs, info);
  std::size_t resumed = 0;
  for (const auto& j : jobs) resumed += j.resumed ? 1 : 0;
  if (!o.out.empty()) {
    nlohmann::json summary = rep.summary;
    writeFileAtomically(out / "summary.json", summary.dump(2) + "\n");
    writeFileAtomically(out / "subjects.csv", rep.csv);
    writeFileAtomically(out / "table.txt", rep.table);
    if (o.keepSeries) {
      const std::uint64_t bytes = scenarios::writeSweepSeries(so, jobs, summary);
      std::cerr << fmt::format("sweep: kept series in {} ({:.1f} MB)\n", so.seriesFile.string(), static_cast<double>(bytes) / 1e6);
    }
    scenarios::writeReport(out);
  }
  if (o.json) std::cout << rep.summary.dump(2) << '\n';
  else std::cout << rep.table;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << fmt::format("sweep: {} jobs ({} from checkpoints) in {:.1f} s wall, {} threads\n", jobs.size(), resumed,
                           wall, o.threads);
  if (!o.out.empty() && !o.json)
    std::cout << "wrote " << o.out << "/summary.json, subjects.csv, table.txt, report.html (checkpoints in " << o.out
              << "/checkpoints)\n";
  return 0;
}

int runFaultsCommand(const FaultsCommandOptions& o) {
  // Everything is read and checked before any output exists (a bad policy file too: compilePlan).
  const scenarios::Scenario sc = scenarios::loadScenario(o.scenario, o.sets);
  nlohmann::json info;
  std::vector<human::HumanParams> subjects;
  if (o.subjects.empty()) {
    subjects.push_back(scenarios::resolveSubject(sc));
    info["subjects"] = 1;
    info["subject"] = sc.subject;
  } else {
    subjects = readSubjects(o.subjects, o.seed, info);
  }
  scenarios::FaultCampaignOptions fo;
  if (!o.controllers.empty()) fo.controllers = o.controllers;
  for (const std::string& k : o.kinds) {
    fo.kinds.push_back(coupling::parseFaultKind(k));
    EXO_THROW_UNLESS(fo.kinds.back() != coupling::FaultKind::kNone, "--kinds: 'none' is the reference, always run");
  }
  fo.onsets = o.onsets;
  fo.cuff = o.cuff;
  fo.joint = o.joint;
  fo.duration = o.duration;
  fo.threads = o.threads;
  for (const std::string& c : fo.controllers) {
    scenarios::PlanOptions po;
    po.controller = scenarios::findControllerSpec(sc, c);
    po.duration = 0.01;  // compiling the plan checks the controller (its policy file) before any run
    (void)scenarios::compilePlan(sc, po);
  }
  const fs::path out(o.out);
  fo.checkpointDir = checkpointsOf(o.out, o.resume, "faults");
  ProgressBar bar("fault runs (subject x case)");
  const auto t0 = std::chrono::steady_clock::now();
  const auto ran = runShardedWithProgress(fo, bar, [&](const scenarios::FaultCampaignOptions& x) {
    return scenarios::runFaultCampaign(sc, subjects, x);
  });
  if (!ran) return 0;  // rank 0 writes the report
  const auto& cases = *ran;
  info["controllers"] = fo.controllers;
  info["duration"] = o.duration ? nlohmann::json(*o.duration) : nlohmann::json(sc.duration);
  info["set"] = o.sets;
  const auto rep = scenarios::makeFaultCampaignReport(sc, cases, fo, info);
  if (!o.out.empty()) {
    writeFileAtomically(out / "summary.json", rep.summary.dump(2) + "\n");
    writeFileAtomically(out / "faults.csv", rep.csv);
    writeFileAtomically(out / "table.txt", rep.table);
    if (!o.noPlots) scenarios::writeFaultCampaignPlots(out, cases, fo);
  }
  if (o.json) std::cout << rep.summary.dump(2) << '\n';
  else std::cout << rep.table;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << fmt::format("faults: {} cases x {} subjects in {:.1f} s wall, {} threads\n", cases.size(), subjects.size(),
                           wall, o.threads);
  if (!o.out.empty() && !o.json)
    std::cout << "wrote " << o.out << "/summary.json, faults.csv, table.txt, plots/ (checkpoints in " << o.out
              << "/checkpoints)\n";
  return 0;
}

int runAnalyzeCommand(const AnalyzeCommandOptions& o) {
  scenarios::AnalyzeOptions ao;
  ao.threshold = o.threshold;
  ao.cutoff = o.cutoff;
  ao.plots = !o.noPlots;
  const auto rep = scenarios::analyzeDirectory(o.dir, ao);
  if (o.json) std::cout << rep.result.dump(2) << '\n';
  else std::cout << rep.table << "wrote " << o.dir << "/analysis/ (analysis.json, table.txt"
                 << (o.noPlots ? ")" : ", plots/)") << '\n';
  if (rep.result.contains("plots") && !rep.result["plots"]["rendered"].get<bool>())
    std::cerr << "plots not rendered: " << rep.result["plots"]["reason"].get<std::string>() << '\n';
  return 0;
}

}  // namespace exo::app
