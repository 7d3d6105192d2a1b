// `exozero train` and `exozero evaluate`: the aitsmc gain policy (scenarios/training.h).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/commands.h"
#include "core/error.h"
#include "scenarios/experiments/evaluate.h"
#include "scenarios/experiments/training.h"
#include "app/distributed.h"

namespace exo::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop.store(true); }

}  // namespace

int runTrain(const TrainArgs& a) {
  const scenarios::TrainingConfig cfg = scenarios::loadTrainingConfig(a.config);
  scenarios::TrainingOptions o;
  o.out = a.out.empty() ? std::filesystem::path("runs") / ("train_" + std::filesystem::path(a.config).stem().string())
                        : std::filesystem::path(a.out);
  o.resume = a.resume;
  if (a.updates > 0) o.updates = a.updates;
  if (a.workers > 0) o.workers = a.workers;
  const std::unique_ptr<learning::Communicator> comm = makeLaunchCommunicator();
  o.comm = comm.get();
  const bool rank0 = !o.comm || o.comm->rank() == 0;
  o.progress = rank0 ? &std::cerr : nullptr;
  o.progressIsTty = isatty(STDERR_FILENO) != 0;
  g_stop = false;
  o.stop = &g_stop;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  if (rank0)
    std::cerr << "exozero train: " << a.config << " -> " << o.out.string() << " ("
              << o.workers.value_or(cfg.ppo.numWorkers) << " worker threads"
              << (o.comm ? fmt::format(" x {} MPI ranks", o.comm->size()) : std::string()) << ", "
              << o.updates.value_or(cfg.ppo.totalUpdates) << " updates)\n";
  const scenarios::TrainingOutcome r = scenarios::runTraining(cfg, o);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (rank0) {
    std::cout << fmt::format(
        "{} after {} updates in {:.1f} s; validation J: policy {:.6g} (best {:.6g}), fixed-gain itsmc {:.6g}{}\n"
        "wrote {}/policy.policy, best.policy, checkpoint.ckpt, ppo.csv, progress.csv, plots/\n",
        r.interrupted ? "interrupted (checkpoint saved; continue with --resume)" : "done", r.updatesDone,
        r.wallSeconds, r.lastValidationJ, r.bestValidationJ, r.baselineValidationJ,
        r.secondsToBaseline >= 0 ? fmt::format("; validation ISE below itsmc's after {:.1f} s", r.secondsToBaseline) : "",
        o.out.string());
  }
  return r.interrupted ? 130 : 0;
}

int runEvaluateCommand(const EvaluateArgs& a) {
  scenarios::EvaluateOptions o;
  o.policy = a.policy;
  for (const auto& s : a.scenarios) o.scenarios.emplace_back(s);
  o.sampledSubjects = a.subjects;
  o.seed = a.seed;
  o.presets = !a.noPresets;
  if (!a.controllers.empty()) {
    o.controllers.clear();
    std::stringstream ss(a.controllers);
    for (std::string c; std::getline(ss, c, ',');) o.controllers.push_back(c);
  }
  if (a.duration > 0) o.duration = a.duration;
  o.threads = a.threads;
  o.out = a.out;
  o.keepSeries = a.keepSeries;
  o.repeats = a.repeats;
  const std::unique_ptr<learning::Communicator> comm = makeLaunchCommunicator();
  const bool report = runShares(comm.get(), [&](int rank, int ranks) {
    scenarios::EvaluateOptions share = o;
    share.shardRank = rank;
    share.shardCount = ranks;
    scenarios::runEvaluate(share, rank == 0 && !a.json ? &std::cerr : nullptr);
  });
  if (!report) return 0;  // rank 0 writes the report
  const scenarios::EvaluateReport r = scenarios::runEvaluate(o, a.json || comm ? nullptr : &std::cerr);
  if (a.json) std::cout << r.summary.dump(2) << '\n';
  else std::cout << r.table;
  if (!a.out.empty() && !a.json) std::cout << "wrote " << a.out << "/summary.json\n";
  return 0;
}

}  // namespace exo::app
