#pragma once
/// `exozero train CONFIG.yaml`: PPO (learning/) trains the aitsmc gain policy in the training
/// environment (scenarios/training_env.h). The configuration file holds every setting and the
/// seed (keys: docs/experiments.md; the shipped example is policies/aitsmc_default.train.yaml).
///
/// Outputs in OUT (each file written atomically, rank 0 only under MPI):
///   config.yaml           the configuration as given; training.json the resolved settings
///   ppo.csv               every PPO diagnostic per update (learning::UpdateStats)
///   progress.csv          per update: episodes, mean J, interaction-torque RMS, cuff-force RMS,
///                         failures, validation J and ISE of the policy and of the fixed-gain itsmc,
///                         wall time
///   checkpoint.ckpt       every checkpoint_every updates and on SIGINT/SIGTERM (resume: --resume)
///   policy.policy         the last policy; best.policy the best on the validation episodes
///   plots/learning_curves.{png,svg} (+ .gp script) when gnuplot is available
#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/communicator.h"
#include "learning/ppo.h"
#include "scenarios/experiments/training_env.h"

namespace exo::scenarios {

struct TrainingConfig {
  std::string file;
  std::string text;                        ///< the file as read (copied to OUT/config.yaml)
  std::vector<std::string> scenarioFiles;  ///< as resolved (relative to the config file)
  TrainingEnvConfig env;
  learning::PpoConfig ppo;                 ///< csvLog and checkpointPath are set by runTraining
  int validationEpisodes{4};
  std::uint64_t validationSeed{5000};      ///< validation episodes use population seed + 1
  int validateEvery{10};                   ///< updates between validations (0: never)
  nlohmann::json resolved;                 ///< every setting with its value
};

/// Reads and checks a training configuration; errors are one line FILE:LINE:COL: key ...
TrainingConfig loadTrainingConfig(const std::filesystem::path& path);

struct TrainingOptions {
  std::filesystem::path out;
  bool resume{false};
  std::optional<int> updates;   ///< overrides ppo.updates
  std::optional<int> workers;   ///< overrides ppo.workers
  std::ostream* progress{nullptr};
  bool progressIsTty{false};
  const std::atomic<bool>* stop{nullptr};   ///< set by a signal handler: checkpoint and return
  learning::Communicator* comm{nullptr};    ///< MPI (null: one process)
};

struct TrainingOutcome {
  int updatesDone{0};
  bool interrupted{false};
  double wallSeconds{0};
  double lastValidationJ{0}, bestValidationJ{0}, baselineValidationJ{0};
  /// Wall seconds (this run) until the validation ISE first went below the fixed-gain itsmc's; < 0: never.
  double secondsToBaseline{-1};
};

TrainingOutcome runTraining(const TrainingConfig& config, const TrainingOptions& options);

/// Mean J (and per-episode values) of `policy` on validation episodes `seeds` of the environment
/// config, deterministic actions, in `threads` threads. policy == null: the fixed gains (the
/// centre of the action bounds = aitsmc's fixed gains, i.e. the itsmc baseline).
std::vector<EpisodeStats> validatePolicy(std::shared_ptr<const TrainingEnvConfig> env,
                                         const learning::Policy* policy,
                                         const std::vector<std::uint64_t>& seeds, int threads);

}  // namespace exo::scenarios
