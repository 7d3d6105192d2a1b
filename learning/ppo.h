#pragma once
/// Proximal policy optimisation (eq. 35) with GAE, minibatches of windows, epochs, KL early stop,
/// the eq. 37 Lyapunov cost as a per-step reward term (docs/architecture.md correction 5:
/// r_t -= beta (1/2 |s_{t+1}|^2 + lambda |s_{t+1}|_1)), parallel rollouts in worker threads,
/// MPI gradient averaging through a Communicator, CSV logging and atomic checkpoints.
///
/// Reproducibility: worker w of rank r draws from stream (seed, 1000 + r N + w), minibatch
/// shuffles from (seed, 7 + r); workers write disjoint slices of the rollout buffer and every
/// reduction runs in a fixed order, so the same seed and worker count give the same run.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "learning/action_map.h"
#include "learning/communicator.h"
#include "learning/environment.h"
#include "learning/network.h"
#include "learning/normalizer.h"
#include "learning/optim.h"
#include "learning/policy.h"
#include "learning/ppo_loss.h"

namespace exo::learning {

/// The scalar type of the optimisation (the network's forward and backward passes, Adam). Rollouts
/// always act in fp64; in fp32 the trainer keeps fp32 parameters and Adam moments as the master
/// copy and hands the rollout network their exact fp64 images after every update.
enum class Precision : std::uint8_t { kFloat32, kFloat64 };
const char* toString(Precision p);    ///< "fp32" | "fp64"
Precision parsePrecision(const std::string& name);  ///< throws exo::Error on anything else

/// Every hyper-parameter of a run, and its seed (CleanRL style). validate() names bad fields.
struct PpoConfig {
  std::uint64_t seed{1};
  NetworkSpec network;
  std::vector<ActionBound> actionBounds;  ///< empty = identity for every action
  // rollouts
  int numWorkers{1};        ///< threads per process, each with its own environment
  int stepsPerWorker{256};  ///< policy steps per worker per update
  int totalUpdates{100};    ///< for the learning-rate schedule and train()
  double gamma{0.99}, gaeLambda{0.95};
  double rewardScale{1.0};  ///< rewards (after the cost) are multiplied by this
  // eq. 37 Lyapunov cost on StepResult::lyapunovState
  double lyapunovBeta{0.0}, lyapunovLambda{0.0};
  // optimisation
  int epochs{10};
  int minibatchSize{64};  ///< windows per minibatch
  /// Threads computing one minibatch's gradient (contiguous shards of the minibatch). Results
  /// are identical for a given count; different counts differ by summation rounding only.
  int optimizerThreads{1};
  PpoLossConfig loss;
  bool normalizeAdvantages{true};
  double learningRate{3e-4};
  bool linearLrDecay{true};
  AdamConfig adam;
  /// fp32 by default: 1.8x faster updates than fp64 on this machine (bench/ppo_vs_pytorch.sh),
  /// and the gradient checks and learning tests hold in both (tests/learning/).
  Precision precision{Precision::kFloat32};
  double maxGradNorm{0.5};  ///< <= 0: no clipping
  double targetKl{0.0};     ///< > 0: stop the epochs when a minibatch's approx_kl > 1.5 targetKl
  // observations
  bool normalizeObservations{true};
  double observationClip{10.0};
  // output
  std::filesystem::path csvLog;          ///< empty: no CSV
  std::filesystem::path checkpointPath;  ///< empty: no checkpoints
  int checkpointEvery{0};                ///< updates between checkpoints (0: never)

  void validate() const;
};

/// One row of the training log.
struct UpdateStats {
  std::int64_t update{0};      ///< 1-based index of this update
  std::int64_t totalSteps{0};  ///< environment steps so far, all workers and ranks
  double learningRate{0};
  int episodes{0};  ///< episodes finished during this rollout (this rank)
  double meanEpisodeReturn{0}, meanEpisodeLength{0};  ///< env reward, before the cost
  double meanReward{0};    ///< per step, env reward
  double meanStepCost{0};  ///< per step, eq. 37 cost subtracted from the reward
  int diverged{0};
  double policyLoss{0}, valueLoss{0}, entropy{0}, totalLoss{0};
  double approxKl{0}, clipFraction{0}, explainedVariance{0}, gradNorm{0};
  double meanStd{0};
  int epochsDone{0}, minibatches{0};
  bool earlyStopped{false};
  double rolloutSeconds{0}, optimizeSeconds{0};
  /// The fields that must be identical between equal runs (everything but timings).
  std::vector<double> deterministicFields() const;
  static std::string csvHeader();
  std::string csvRow() const;
};

/// GAE(gamma, lambda) over one worker's segment of T steps: delta_t = r_t + gamma V_{t+1}
/// (1 - done_t) - V_t, A_t = delta_t + gamma lambda (1 - done_t) A_{t+1}; V_T = lastValue.
/// done_t marks the last step of an episode (truncations carry their bootstrap in r_t).
void computeGae(const double* rewards, const std::uint8_t* dones, const double* values,
                double lastValue, int T, double gamma, double lambda, double* advantages);

/// A rollout ready for optimisation: S samples of windows in the minibatch layout.
template <typename T>
struct RolloutBatch {
  int size{0}, window{1};
  MatX<T> obs;  ///< D x (W*S): sample s occupies columns s*W .. s*W + W-1, oldest first
  MatX<T> u;    ///< A x S
  VecX<T> logp, values, advantages, returns;
};

struct OptimizeStats {
  PpoLossTerms mean;  ///< averaged over the minibatches run
  double gradNorm{0};
  int epochsDone{0}, minibatches{0};
  bool earlyStopped{false};
};

/// The optimisation half of PPO (epochs of shuffled minibatches, Adam, clipping, KL stop).
/// Templated so the fp32 benchmark runs the same code as fp64 training.
template <typename T>
class PpoOptimizer {
 public:
  PpoOptimizer(const PpoConfig& cfg, Communicator& comm);
  /// Runs the epochs on `batch` (advantages normalised here if configured).
  OptimizeStats optimize(ActorCritic<T>& net, Adam<T>& adam, RolloutBatch<T>& batch, double lr,
                         Rng& shuffleRng);

 private:
  PpoConfig m_cfg;
  Communicator& m_comm;
  struct Shard {
    PpoMinibatch<T> mb;
    PpoLossWorkspace<T> ws;
    VecX<T> grad;
    PpoLossTerms terms;
    double weight{1};
  };
  std::vector<Shard> m_shards;
  VecX<T> m_grad;
  std::vector<int> m_perm;
};

class PpoTrainer {
 public:
  /// comm = nullptr: single process. Environments are made at construction, one per worker.
  PpoTrainer(PpoConfig cfg, EnvironmentFactory factory, Communicator* comm = nullptr);
  ~PpoTrainer();
  PpoTrainer(const PpoTrainer&) = delete;
  PpoTrainer& operator=(const PpoTrainer&) = delete;

  /// Replaces the default eq. 37 cost (lyapunovBeta, lyapunovLambda on lyapunovState). It is
  /// called from the worker threads concurrently, so it must be thread-safe.
  void setStepCost(std::function<double(const StepResult&)> cost);

  /// One rollout and one optimisation; appends to the CSV and checkpoints when due.
  UpdateStats update();
  /// Runs update() until totalUpdates are done; returns the stats of the updates run.
  std::vector<UpdateStats> train();

  std::int64_t updatesDone() const { return m_updates; }
  const PpoConfig& config() const { return m_cfg; }
  const ActorCritic<double>& network() const { return m_net; }
  const RunningNormalizer& normalizer() const { return m_norm; }
  ActionMap actionMap() const { return m_map; }
  /// The deployable policy with the caller's pins.
  Policy policy(Pins pins = {}) const;

  /// Atomic; everything needed to resume bit-identically (parameters, Adam, normaliser, RNG
  /// streams, worker windows and, when the environment supports it, its episode state).
  /// Under MPI every rank writes its own file: rank 0 `path`, rank r `path.rank<r>`.
  void saveCheckpoint(const std::filesystem::path& path) const;
  /// Throws exo::Error naming the file when it is corrupt or was written by another config.
  /// Rows of the CSV log after the checkpoint's update (a crashed run's) are removed.
  void loadCheckpoint(const std::filesystem::path& path);

  /// Mean env return of `episodes` deterministic (mean-action) episodes on a fresh environment
  /// from the factory (worker index 10000 + k), seeded with `seed`.
  double evaluate(int episodes, std::uint64_t seed, int maxSteps = 100000) const;

 private:
  struct Worker;
  void collect(Worker& w, int index);
  double stepCost(const StepResult& r) const;

  PpoConfig m_cfg;
  EnvironmentFactory m_factory;
  LocalCommunicator m_local;
  Communicator* m_comm;
  ActionMap m_map;
  ActorCritic<double> m_net;
  Adam<double> m_adam;
  RunningNormalizer m_norm;
  PpoOptimizer<double> m_optimizer;
  // fp32 training (PpoConfig::precision): the master parameters and Adam state, and the batch.
  ActorCritic<float> m_net32;
  Adam<float> m_adam32;
  PpoOptimizer<float> m_optimizer32;
  RolloutBatch<float> m_batch32;
  Rng m_shuffleRng;
  std::vector<std::unique_ptr<Worker>> m_workers;
  RolloutBatch<double> m_batch;
  std::vector<double> m_rewards;
  std::vector<std::uint8_t> m_dones;
  std::vector<double> m_lastValue;
  std::function<double(const StepResult&)> m_stepCost;
  std::int64_t m_updates{0}, m_totalSteps{0};
};

}  // namespace exo::learning
