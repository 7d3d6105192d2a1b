#include "learning/ppo.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <numeric>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"

namespace exo::learning {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;
constexpr const char* kCheckpointMagic = "exozero-checkpoint";
constexpr int kCheckpointVersion = 1;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string rngState(const Rng& rng) {
  std::ostringstream os;
  os << rng;
  return os.str();
}

void setRngState(Rng& rng, const std::string& s, const std::string& source, const char* key) {
  std::istringstream is(s);
  is >> rng;
  EXO_THROW_UNLESS(!is.fail(), "{}: key '{}' is not a random-generator state", source, key);
}

/// Rank 0 uses the path as given; rank r > 0 its own file "<path>.rank<r>" (its workers differ).
std::filesystem::path rankPath(const std::filesystem::path& p, int rank) {
  if (rank == 0) return p;
  std::filesystem::path q = p;
  q += fmt::format(".rank{}", rank);
  return q;
}

std::string hexEncode(const std::string& s) {
  std::string out;
  out.reserve(2 * s.size());
  for (unsigned char c : s) out += fmt::format("{:02x}", c);
  return out.empty() ? "-" : out;
}

std::string hexDecode(const std::string& s) {
  if (s == "-") return {};
  std::string out;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2)
    out += static_cast<char>(std::stoi(s.substr(i, 2), nullptr, 16));
  return out;
}
}  // namespace

const char* toString(Precision p) { return p == Precision::kFloat32 ? "fp32" : "fp64"; }

Precision parsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "fp64") return Precision::kFloat64;
  EXO_THROW("unknown precision '{}'; expected fp32 or fp64", name);
}

void PpoConfig::validate() const {
  network.validate();
  EXO_THROW_UNLESS(actionBounds.empty() ||
                       static_cast<int>(actionBounds.size()) == network.actionDim,
                   "ppo.action_bounds has {} entries, network.action_dim is {}",
                   actionBounds.size(), network.actionDim);
  EXO_THROW_UNLESS(numWorkers >= 1, "ppo.num_workers must be >= 1, got {}", numWorkers);
  EXO_THROW_UNLESS(stepsPerWorker >= 1, "ppo.steps_per_worker must be >= 1, got {}",
                   stepsPerWorker);
  EXO_THROW_UNLESS(totalUpdates >= 1, "ppo.total_updates must be >= 1, got {}", totalUpdates);
  EXO_THROW_UNLESS(gamma > 0 && gamma <= 1, "ppo.gamma must be in (0, 1], got {}", gamma);
  EXO_THROW_UNLESS(gaeLambda >= 0 && gaeLambda <= 1, "ppo.gae_lambda must be in [0, 1], got {}",
                   gaeLambda);
  EXO_THROW_UNLESS(epochs >= 1, "ppo.epochs must be >= 1, got {}", epochs);
  EXO_THROW_UNLESS(minibatchSize >= 1, "ppo.minibatch_size must be >= 1, got {}", minibatchSize);
  EXO_THROW_UNLESS(optimizerThreads >= 1, "ppo.optimizer_threads must be >= 1, got {}",
                   optimizerThreads);
  EXO_THROW_UNLESS(loss.clipEps > 0, "ppo.clip_eps must be > 0, got {}", loss.clipEps);
  EXO_THROW_UNLESS(learningRate > 0, "ppo.learning_rate must be > 0, got {}", learningRate);
  EXO_THROW_UNLESS(lyapunovBeta >= 0 && lyapunovLambda >= 0,
                   "ppo.lyapunov_beta and lyapunov_lambda must be >= 0");
  EXO_THROW_UNLESS(checkpointEvery == 0 || !checkpointPath.empty(),
                   "ppo.checkpoint_every is {} but no checkpoint path is set", checkpointEvery);
}

// -------------------------------------------------------------------------------- UpdateStats

std::vector<double> UpdateStats::deterministicFields() const {
  return {static_cast<double>(update), static_cast<double>(totalSteps), learningRate,
          static_cast<double>(episodes), meanEpisodeReturn, meanEpisodeLength, meanReward,
          meanStepCost, static_cast<double>(diverged), policyLoss, valueLoss, entropy,
          totalLoss, approxKl, clipFraction, explainedVariance, gradNorm, meanStd,
          static_cast<double>(epochsDone), static_cast<double>(minibatches),
          earlyStopped ? 1.0 : 0.0};
}

std::string UpdateStats::csvHeader() {
  return "update,total_steps,learning_rate,episodes,mean_episode_return,mean_episode_length,"
         "mean_reward,mean_step_cost,diverged,policy_loss,value_loss,entropy,total_loss,"
         "approx_kl,clip_fraction,explained_variance,grad_norm,mean_std,epochs_done,"
         "minibatches,early_stopped,rollout_seconds,optimize_seconds";
}

std::string UpdateStats::csvRow() const {
  return fmt::format("{},{},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},"
                     "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{:.6f},{:.6f}",
                     update, totalSteps, learningRate, episodes, meanEpisodeReturn,
                     meanEpisodeLength, meanReward, meanStepCost, diverged, policyLoss,
                     valueLoss, entropy, totalLoss, approxKl, clipFraction, explainedVariance,
                     gradNorm, meanStd, epochsDone, minibatches, earlyStopped ? 1 : 0,
                     rolloutSeconds, optimizeSeconds);
}

void computeGae(const double* rewards, const std::uint8_t* dones, const double* values,
                double lastValue, int T, double gamma, double lambda, double* advantages) {
  double next = 0;
  for (int t = T - 1; t >= 0; --t) {
    const double nonTerminal = dones[t] ? 0.0 : 1.0;
    const double nextValue = t == T - 1 ? lastValue : values[t + 1];
    const double delta = rewards[t] + gamma * nextValue * nonTerminal - values[t];
    next = delta + gamma * lambda * nonTerminal * next;
    advantages[t] = next;
  }
}

// ------------------------------------------------------------------------------ PpoOptimizer

template <typename T>
PpoOptimizer<T>::PpoOptimizer(const PpoConfig& cfg, Communicator& comm)
    : m_cfg(cfg),
      m_comm(comm),
      m_shards(static_cast<std::size_t>(std::max(1, cfg.optimizerThreads))) {}

template <typename T>
OptimizeStats PpoOptimizer<T>::optimize(ActorCritic<T>& net, Adam<T>& adam,
                                        RolloutBatch<T>& batch, double lr, Rng& shuffleRng) {
  const int S = batch.size, W = batch.window, D = net.spec().inputDim,
            A = net.spec().actionDim;
  const int M = std::min(m_cfg.minibatchSize, S);
  if (m_cfg.normalizeAdvantages && S > 1) {
    const double mean = static_cast<double>(batch.advantages.mean());
    const double var =
        static_cast<double>((batch.advantages.array() - T(mean)).square().sum()) / (S - 1);
    batch.advantages.array() =
        (batch.advantages.array() - T(mean)) / T(std::sqrt(var) + 1e-8);
  }
  m_perm.resize(static_cast<std::size_t>(S));
  m_grad.resize(net.numParams());
  OptimizeStats out;
  double gradNormSum = 0;
  const double ranks = m_comm.size();
  for (int epoch = 0; epoch < m_cfg.epochs && !out.earlyStopped; ++epoch) {
    std::iota(m_perm.begin(), m_perm.end(), 0);
    for (int i = S - 1; i > 0; --i)  // Fisher-Yates with our own draws (portable)
      std::swap(m_perm[static_cast<std::size_t>(i)],
                m_perm[static_cast<std::size_t>(shuffleRng() % static_cast<std::uint64_t>(i + 1))]);
    for (int start = 0; start < S; start += M) {
      const int B = std::min(M, S - start);
      // The minibatch is split into contiguous shards, one per optimizer thread; the loss is a
      // mean over samples, so the total gradient is the shard gradients weighted by size / B,
      // summed in shard order (deterministic for a given thread count).
      const int K = std::min(static_cast<int>(m_shards.size()), B);
      auto runShard = [&](int k) {
        const int b0 = static_cast<int>(static_cast<std::int64_t>(B) * k / K);
        const int nb = static_cast<int>(static_cast<std::int64_t>(B) * (k + 1) / K) - b0;
        Shard& sh = m_shards[static_cast<std::size_t>(k)];
        PpoMinibatch<T>& mb = sh.mb;
        mb.batch = nb;
        mb.X.resize(D, static_cast<Eigen::Index>(W) * nb);
        mb.u.resize(A, nb);
        mb.logpOld.resize(nb);
        mb.advantages.resize(nb);
        mb.returns.resize(nb);
        mb.valuesOld.resize(nb);
        for (int b = 0; b < nb; ++b) {
          const int s = m_perm[static_cast<std::size_t>(start + b0 + b)];
          for (int t = 0; t < W; ++t)
            mb.X.col(static_cast<Eigen::Index>(t) * nb + b) =
                batch.obs.col(static_cast<Eigen::Index>(s) * W + t);
          mb.u.col(b) = batch.u.col(s);
          mb.logpOld[b] = batch.logp[s];
          mb.advantages[b] = batch.advantages[s];
          mb.returns[b] = batch.returns[s];
          mb.valuesOld[b] = batch.values[s];
        }
        sh.grad.setZero(net.numParams());
        sh.terms = ppoLossAndGradient(net, mb, m_cfg.loss, sh.ws, sh.grad);
        sh.weight = static_cast<double>(nb) / B;
      };
      if (K == 1) {
        runShard(0);
      } else {
        std::vector<std::thread> threads;
        std::vector<std::exception_ptr> errors(static_cast<std::size_t>(K));
        for (int k = 1; k < K; ++k)
          threads.emplace_back([&, k] {
            try {
              runShard(k);
            } catch (...) {  // carried to the calling thread
              errors[static_cast<std::size_t>(k)] = std::current_exception();
            }
          });
        runShard(0);
        for (auto& th : threads) th.join();
        for (auto& e : errors)
          if (e) std::rethrow_exception(e);
      }
      PpoLossTerms terms;
      m_grad.setZero();
      for (int k = 0; k < K; ++k) {
        const Shard& sh = m_shards[static_cast<std::size_t>(k)];
        const double w = sh.weight;
        if (K == 1)
          m_grad = sh.grad;
        else
          m_grad += static_cast<T>(w) * sh.grad;
        terms.total += w * sh.terms.total;
        terms.policy += w * sh.terms.policy;
        terms.value += w * sh.terms.value;
        terms.entropy += w * sh.terms.entropy;
        terms.approxKl += w * sh.terms.approxKl;
        terms.clipFraction += w * sh.terms.clipFraction;
      }
      double kl = terms.approxKl;
      if (ranks > 1) {
        m_comm.allreduceSum(m_grad.data(), static_cast<std::size_t>(m_grad.size()));
        m_grad /= static_cast<T>(ranks);
        m_comm.allreduceSum(&kl, 1);
        kl /= ranks;
      }
      if (m_cfg.targetKl > 0 && kl > 1.5 * m_cfg.targetKl) {
        out.earlyStopped = true;
        break;
      }
      gradNormSum += clipGradientNorm(m_grad, m_cfg.maxGradNorm);
      adam.step(net.params(), m_grad, lr);
      out.mean.total += terms.total;
      out.mean.policy += terms.policy;
      out.mean.value += terms.value;
      out.mean.entropy += terms.entropy;
      out.mean.approxKl += terms.approxKl;
      out.mean.clipFraction += terms.clipFraction;
      ++out.minibatches;
    }
    if (!out.earlyStopped) ++out.epochsDone;
  }
  if (out.minibatches > 0) {
    const double n = out.minibatches;
    out.mean.total /= n;
    out.mean.policy /= n;
    out.mean.value /= n;
    out.mean.entropy /= n;
    out.mean.approxKl /= n;
    out.mean.clipFraction /= n;
    out.gradNorm = gradNormSum / n;
  }
  return out;
}

template class PpoOptimizer<float>;
template class PpoOptimizer<double>;

// -------------------------------------------------------------------------------- PpoTrainer

struct PpoTrainer::Worker {
  std::unique_ptr<Environment> env;
  Rng rng;
  ObservationWindow window;  ///< raw frames, as a deployed Policy sees them
  double epReturn{0};
  int epLength{0};
  // per rollout
  std::vector<double> finishedReturns, finishedLengths;
  std::vector<Eigen::VectorXd> newFrames;
  double rewardSum{0}, costSum{0};
  int diverged{0};
  // scratch
  Eigen::MatrixXd normWindow;
  ActorCritic<double>::Workspace ws;
  Eigen::VectorXd u, a;
  std::exception_ptr error;

  void startEpisode(const Eigen::VectorXd& first) {
    window.reset();
    window.push(first);
    newFrames.push_back(first);
    epReturn = 0;
    epLength = 0;
  }
};

PpoTrainer::PpoTrainer(PpoConfig cfg, EnvironmentFactory factory, Communicator* comm)
    : m_cfg(std::move(cfg)),
      m_factory(std::move(factory)),
      m_comm(comm ? comm : &m_local),
      m_map(m_cfg.actionBounds.empty() ? ActionMap::identity(m_cfg.network.actionDim)
                                       : ActionMap(m_cfg.actionBounds)),
      m_net((m_cfg.validate(), m_cfg.network), m_cfg.seed),
      m_adam(m_net.numParams(), m_cfg.adam),
      m_norm(m_cfg.network.inputDim, m_cfg.observationClip),
      m_optimizer(m_cfg, *m_comm),
      m_optimizer32(m_cfg, *m_comm),
      m_shuffleRng(makeRng(m_cfg.seed, 7 + static_cast<std::uint64_t>(m_comm->rank()))) {
  m_comm->broadcast(m_net.params().data(), static_cast<std::size_t>(m_net.numParams()));
  if (m_cfg.precision == Precision::kFloat32) {
    m_net32 = ActorCritic<float>(m_cfg.network, m_cfg.seed);
    m_net32.params() = m_net.params().cast<float>();
    m_net.params() = m_net32.params().cast<double>();  // the rollout network acts with the fp32 values
    m_adam32 = Adam<float>(m_net32.numParams(), m_cfg.adam);
    m_adam = Adam<double>();
  }
  const int D = m_cfg.network.inputDim, W = m_cfg.network.window;
  for (int w = 0; w < m_cfg.numWorkers; ++w) {
    const int global = m_comm->rank() * m_cfg.numWorkers + w;
    auto worker = std::make_unique<Worker>();
    worker->env = m_factory(global);
    EXO_THROW_UNLESS(worker->env, "the environment factory returned null for worker {}", global);
    EXO_THROW_UNLESS(worker->env->observationDim() == D && worker->env->actionDim() ==
                                                               m_cfg.network.actionDim,
                     "environment has {} observations and {} actions, the network {} and {}",
                     worker->env->observationDim(), worker->env->actionDim(), D,
                     m_cfg.network.actionDim);
    worker->rng = makeRng(m_cfg.seed, 1000 + static_cast<std::uint64_t>(global));
    worker->window = ObservationWindow(D, W);
    worker->startEpisode(worker->env->reset(worker->rng));
    m_workers.push_back(std::move(worker));
  }
  const int S = m_cfg.numWorkers * m_cfg.stepsPerWorker;
  m_batch.size = S;
  m_batch.window = W;
  m_batch.obs.resize(D, static_cast<Eigen::Index>(W) * S);
  m_batch.u.resize(m_cfg.network.actionDim, S);
  m_batch.logp.resize(S);
  m_batch.values.resize(S);
  m_batch.advantages.resize(S);
  m_batch.returns.resize(S);
  m_rewards.resize(static_cast<std::size_t>(S));
  m_dones.resize(static_cast<std::size_t>(S));
  m_lastValue.resize(static_cast<std::size_t>(m_cfg.numWorkers));
}

PpoTrainer::~PpoTrainer() = default;

void PpoTrainer::setStepCost(std::function<double(const StepResult&)> cost) {
  m_stepCost = std::move(cost);
}

double PpoTrainer::stepCost(const StepResult& r) const {
  if (m_stepCost) return m_stepCost(r);
  if (m_cfg.lyapunovBeta == 0 || r.lyapunovState.size() == 0) return 0.0;
  // eq. 37 as a per-step cost (docs/architecture.md correction 5): V1 = 1/2 |s|^2, V2 = lambda |s|_1.
  return m_cfg.lyapunovBeta * (0.5 * r.lyapunovState.squaredNorm() +
                               m_cfg.lyapunovLambda * r.lyapunovState.lpNorm<1>());
}

void PpoTrainer::collect(Worker& w, int index) {
  const int T = m_cfg.stepsPerWorker, W = m_cfg.network.window, A = m_cfg.network.actionDim;
  const Eigen::VectorXd sd = m_net.logStd().array().exp();
  w.finishedReturns.clear();
  w.finishedLengths.clear();
  w.rewardSum = w.costSum = 0;
  w.diverged = 0;
  w.u.resize(A);
  w.a.resize(A);
  auto normalizedWindow = [&]() -> const Eigen::MatrixXd& {
    w.normWindow.resize(w.window.frames().rows(), W);
    // With normalizeObservations off the statistics stay at their prior (mean 0, var 1), so
    // training and a deployed Policy see exactly the same transform.
    m_norm.normalize(w.window.frames(), w.normWindow);
    // Frames before the episode start are zero in the normalised space (the running mean).
    const int filled = w.window.validFrames();
    if (filled < W) w.normWindow.leftCols(W - filled).setZero();
    return w.normWindow;
  };
  auto valueOfWindow = [&]() {
    m_net.forward(normalizedWindow(), 1, w.ws, true);
    return w.ws.value()(0, 0);
  };
  for (int t = 0; t < T; ++t) {
    const int s = index * T + t;
    const Eigen::MatrixXd& x = normalizedWindow();
    m_batch.obs.middleCols(static_cast<Eigen::Index>(s) * W, W) = x;
    m_net.forward(x, 1, w.ws, true);
    double logp = -A * kHalfLog2Pi;
    for (int k = 0; k < A; ++k) {
      const double eps = sampleNormal(w.rng);
      w.u[k] = w.ws.mean()(k, 0) + sd[k] * eps;
      logp += -0.5 * eps * eps - m_net.logStd()[k];
    }
    m_batch.u.col(s) = w.u;
    m_batch.logp[s] = logp;
    m_batch.values[s] = w.ws.value()(0, 0);
    m_map.apply(w.u, w.a);
    const StepResult res = w.env->step(w.a, w.rng);
    const bool diverged = res.diverged || !std::isfinite(res.reward) ||
                          res.observation.size() != w.window.frames().rows() ||
                          !res.observation.allFinite();
    const double envReward = std::isfinite(res.reward) ? res.reward : 0.0;
    const double cost = diverged ? 0.0 : stepCost(res);
    double r = envReward - cost;
    w.rewardSum += envReward;
    w.costSum += cost;
    w.epReturn += envReward;
    ++w.epLength;
    const bool done = diverged || res.terminated || res.truncated;
    if (!diverged) {
      w.window.push(res.observation);
      w.newFrames.push_back(res.observation);
      if (res.truncated && !res.terminated) r += m_cfg.gamma * valueOfWindow() / m_cfg.rewardScale;
    }
    m_rewards[static_cast<std::size_t>(s)] = r * m_cfg.rewardScale;
    m_dones[static_cast<std::size_t>(s)] = done ? 1 : 0;
    if (done) {
      if (diverged) ++w.diverged;
      w.finishedReturns.push_back(w.epReturn);
      w.finishedLengths.push_back(w.epLength);
      w.startEpisode(w.env->reset(w.rng));
    }
  }
  m_lastValue[static_cast<std::size_t>(index)] = valueOfWindow();
}

UpdateStats PpoTrainer::update() {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = m_cfg.numWorkers, T = m_cfg.stepsPerWorker, S = N * T;
  for (auto& w : m_workers) w->error = nullptr;
  if (N == 1) {
    collect(*m_workers[0], 0);
  } else {
    std::vector<std::thread> threads;
    for (int i = 0; i < N; ++i)
      threads.emplace_back([this, i] {
        try {
          collect(*m_workers[static_cast<std::size_t>(i)], i);
        } catch (...) {  // carried to the calling thread
          m_workers[static_cast<std::size_t>(i)]->error = std::current_exception();
        }
      });
    for (auto& th : threads) th.join();
    for (auto& w : m_workers)
      if (w->error) std::rethrow_exception(w->error);
  }
  for (int i = 0; i < N; ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * static_cast<std::size_t>(T);
    computeGae(m_rewards.data() + o, m_dones.data() + o, m_batch.values.data() + o,
               m_lastValue[static_cast<std::size_t>(i)], T, m_cfg.gamma, m_cfg.gaeLambda,
               m_batch.advantages.data() + o);
  }
  m_batch.returns = m_batch.advantages + m_batch.values;

  UpdateStats st;
  st.update = m_updates + 1;
  int nFrames = 0;
  double retSum = 0, lenSum = 0, rewardSum = 0, costSum = 0;
  for (auto& w : m_workers) {
    st.episodes += static_cast<int>(w->finishedReturns.size());
    for (double r : w->finishedReturns) retSum += r;
    for (double l : w->finishedLengths) lenSum += l;
    rewardSum += w->rewardSum;
    costSum += w->costSum;
    st.diverged += w->diverged;
    nFrames += static_cast<int>(w->newFrames.size());
  }
  if (st.episodes > 0) {
    st.meanEpisodeReturn = retSum / st.episodes;
    st.meanEpisodeLength = lenSum / st.episodes;
  } else {
    st.meanEpisodeReturn = std::nan("");
    st.meanEpisodeLength = std::nan("");
  }
  st.meanReward = rewardSum / S;
  st.meanStepCost = costSum / S;
  {
    const double mr = m_batch.returns.mean();
    const double varR = (m_batch.returns.array() - mr).square().mean();
    const Eigen::VectorXd diff = m_batch.returns - m_batch.values;
    const double varD = (diff.array() - diff.mean()).square().mean();
    st.explainedVariance = varR > 0 ? 1.0 - varD / varR : std::nan("");
  }
  // Normaliser statistics of this rollout's frames, combined over ranks (sum, sum of squares).
  {
    const int D = m_cfg.network.inputDim;
    // Sums are taken about the current mean (identical on every rank), which keeps
    // E[x^2] - E[x]^2 from cancelling when the mean is large against the spread.
    Eigen::VectorXd buf = Eigen::VectorXd::Zero(1 + 2 * D);
    buf[0] = nFrames;
    const Eigen::VectorXd& shift = m_norm.mean();
    for (auto& w : m_workers)
      for (const Eigen::VectorXd& f : w->newFrames) {
        buf.segment(1, D) += f - shift;
        buf.segment(1 + D, D) += (f - shift).cwiseAbs2();
      }
    for (auto& w : m_workers) w->newFrames.clear();
    m_comm->allreduceSum(buf.data(), static_cast<std::size_t>(buf.size()));
    if (m_cfg.normalizeObservations && buf[0] > 0) {
      const Eigen::VectorXd d = buf.segment(1, D) / buf[0];
      const Eigen::VectorXd var = (buf.segment(1 + D, D) / buf[0] - d.cwiseAbs2()).cwiseMax(0.0);
      m_norm.merge(buf[0], shift + d, var);
    }
  }
  st.rolloutSeconds = seconds(t0);

  const auto t1 = std::chrono::steady_clock::now();
  st.learningRate = linearDecay(m_cfg.learningRate, m_cfg.linearLrDecay, m_updates,
                                m_cfg.totalUpdates);
  OptimizeStats os;
  if (m_cfg.precision == Precision::kFloat32) {
    m_batch32.size = m_batch.size;
    m_batch32.window = m_batch.window;
    m_batch32.obs = m_batch.obs.cast<float>();
    m_batch32.u = m_batch.u.cast<float>();
    m_batch32.logp = m_batch.logp.cast<float>();
    m_batch32.values = m_batch.values.cast<float>();
    m_batch32.advantages = m_batch.advantages.cast<float>();
    m_batch32.returns = m_batch.returns.cast<float>();
    os = m_optimizer32.optimize(m_net32, m_adam32, m_batch32, st.learningRate, m_shuffleRng);
    m_net.params() = m_net32.params().cast<double>();
  } else {
    os = m_optimizer.optimize(m_net, m_adam, m_batch, st.learningRate, m_shuffleRng);
  }
  st.policyLoss = os.mean.policy;
  st.valueLoss = os.mean.value;
  st.entropy = os.mean.entropy;
  st.totalLoss = os.mean.total;
  st.approxKl = os.mean.approxKl;
  st.clipFraction = os.mean.clipFraction;
  st.gradNorm = os.gradNorm;
  st.epochsDone = os.epochsDone;
  st.minibatches = os.minibatches;
  st.earlyStopped = os.earlyStopped;
  st.meanStd = m_net.logStd().array().exp().mean();
  st.optimizeSeconds = seconds(t1);

  ++m_updates;
  m_totalSteps += static_cast<std::int64_t>(S) * m_comm->size();
  st.totalSteps = m_totalSteps;

  if (!m_cfg.csvLog.empty() && m_comm->rank() == 0) {
    const bool fresh = !std::filesystem::exists(m_cfg.csvLog) ||
                       std::filesystem::file_size(m_cfg.csvLog) == 0;
    if (!m_cfg.csvLog.parent_path().empty())
      std::filesystem::create_directories(m_cfg.csvLog.parent_path());
    std::ofstream csv(m_cfg.csvLog, std::ios::app);
    EXO_THROW_UNLESS(csv.good(), "cannot open the training log '{}'", m_cfg.csvLog.string());
    if (fresh) csv << UpdateStats::csvHeader() << '\n';
    csv << st.csvRow() << '\n';
  }
  if (m_cfg.checkpointEvery > 0 && m_updates % m_cfg.checkpointEvery == 0)
    saveCheckpoint(m_cfg.checkpointPath);
  return st;
}

std::vector<UpdateStats> PpoTrainer::train() {
  std::vector<UpdateStats> out;
  while (m_updates < m_cfg.totalUpdates) out.push_back(update());
  return out;
}

Policy PpoTrainer::policy(Pins pins) const {
  return Policy(m_net, m_norm, m_map, std::move(pins));
}

void PpoTrainer::saveCheckpoint(const std::filesystem::path& path) const {
  KeyValueFile f(kCheckpointMagic, kCheckpointVersion);
  policy().writeTo(f);
  f.setInt("trainer.seed", static_cast<std::int64_t>(m_cfg.seed));
  f.setInt("trainer.num_workers", m_cfg.numWorkers);
  f.setInt("trainer.steps_per_worker", m_cfg.stepsPerWorker);
  f.setInt("trainer.rank", m_comm->rank());
  f.setInt("trainer.ranks", m_comm->size());
  f.setInt("trainer.updates", m_updates);
  f.setInt("trainer.total_steps", m_totalSteps);
  f.set("trainer.shuffle_rng", rngState(m_shuffleRng));
  f.set("trainer.precision", toString(m_cfg.precision));
  if (m_cfg.precision == Precision::kFloat32) {  // fp32 values are exact in fp64
    f.setInt("adam.t", m_adam32.stepCount());
    f.setVector("adam.m", m_adam32.m().cast<double>());
    f.setVector("adam.v", m_adam32.v().cast<double>());
  } else {
    f.setInt("adam.t", m_adam.stepCount());
    f.setVector("adam.m", m_adam.m());
    f.setVector("adam.v", m_adam.v());
  }
  for (std::size_t i = 0; i < m_workers.size(); ++i) {
    const Worker& w = *m_workers[i];
    const std::string k = fmt::format("worker.{}.", i);
    f.set(k + "rng", rngState(w.rng));
    f.setVector(k + "window", Eigen::Map<const Eigen::VectorXd>(w.window.frames().data(),
                                                                w.window.frames().size()));
    f.setInt(k + "filled", w.window.validFrames());
    f.setReal(k + "episode_return", w.epReturn);
    f.setInt(k + "episode_length", w.epLength);
    f.set(k + "env_state", hexEncode(w.env->saveState()));
    std::vector<double> frames;
    for (const auto& fr : w.newFrames) frames.insert(frames.end(), fr.data(), fr.data() + fr.size());
    f.setReals(k + "pending_frames", frames.data(), static_cast<std::int64_t>(frames.size()));
  }
  f.write(rankPath(path, m_comm->rank()));
}

void PpoTrainer::loadCheckpoint(const std::filesystem::path& path) {
  const KeyValueFile f =
      KeyValueFile::read(rankPath(path, m_comm->rank()), kCheckpointMagic, kCheckpointVersion);
  const std::string& src = f.source();
  EXO_THROW_UNLESS(f.getInt("trainer.rank") == m_comm->rank() &&
                       f.getInt("trainer.ranks") == m_comm->size(),
                   "{}: written by rank {} of {}, this is rank {} of {}", src,
                   f.getInt("trainer.rank"), f.getInt("trainer.ranks"), m_comm->rank(),
                   m_comm->size());
  EXO_THROW_UNLESS(f.getInt("trainer.seed") == static_cast<std::int64_t>(m_cfg.seed) &&
                       f.getInt("trainer.num_workers") == m_cfg.numWorkers &&
                       f.getInt("trainer.steps_per_worker") == m_cfg.stepsPerWorker,
                   "{}: written by a run with seed {}, {} workers, {} steps per worker; this run "
                   "has seed {}, {} workers, {} steps per worker",
                   src, f.getInt("trainer.seed"), f.getInt("trainer.num_workers"),
                   f.getInt("trainer.steps_per_worker"), m_cfg.seed, m_cfg.numWorkers,
                   m_cfg.stepsPerWorker);
  Policy p = Policy::readFrom(f);
  EXO_THROW_UNLESS(p.network().spec() == m_cfg.network,
                   "{}: the network architecture differs from this run's", src);
  m_net.params() = p.network().params();
  m_norm = p.normalizer();
  m_updates = f.getInt("trainer.updates");
  m_totalSteps = f.getInt("trainer.total_steps");
  setRngState(m_shuffleRng, f.get("trainer.shuffle_rng"), src, "trainer.shuffle_rng");
  const std::string precision = f.has("trainer.precision") ? f.get("trainer.precision") : "fp64";
  EXO_THROW_UNLESS(precision == toString(m_cfg.precision),
                   "{}: written by a run training in {}; this run trains in {}", src, precision,
                   toString(m_cfg.precision));
  if (m_cfg.precision == Precision::kFloat32) {
    m_net32.params() = m_net.params().cast<float>();
    m_adam32.setStepCount(f.getInt("adam.t"));
    m_adam32.m() = f.getVector("adam.m", m_net.numParams()).cast<float>();
    m_adam32.v() = f.getVector("adam.v", m_net.numParams()).cast<float>();
  } else {
    m_adam.setStepCount(f.getInt("adam.t"));
    m_adam.m() = f.getVector("adam.m", m_net.numParams());
    m_adam.v() = f.getVector("adam.v", m_net.numParams());
  }
  const int D = m_cfg.network.inputDim, W = m_cfg.network.window;
  for (std::size_t i = 0; i < m_workers.size(); ++i) {
    Worker& w = *m_workers[i];
    const std::string k = fmt::format("worker.{}.", i);
    setRngState(w.rng, f.get(k + "rng"), src, "worker rng");
    const Eigen::VectorXd frames0 = f.getVector(k + "window", static_cast<std::int64_t>(D) * W);
    w.window.set(Eigen::Map<const Eigen::MatrixXd>(frames0.data(), D, W),
                 static_cast<int>(f.getInt(k + "filled")));
    w.epReturn = f.getReal(k + "episode_return");
    w.epLength = static_cast<int>(f.getInt(k + "episode_length"));
    const std::string env = hexDecode(f.get(k + "env_state"));
    if (!env.empty()) {
      w.env->loadState(env);
    } else {  // the environment cannot restore: start a fresh episode
      w.startEpisode(w.env->reset(w.rng));
    }
    const std::vector<double> frames = f.getReals(k + "pending_frames");
    EXO_THROW_UNLESS(frames.size() % static_cast<std::size_t>(D) == 0,
                     "{}: {}pending_frames is not a multiple of {}", src, k, D);
    w.newFrames.clear();
    for (std::size_t j = 0; j < frames.size(); j += static_cast<std::size_t>(D))
      w.newFrames.push_back(Eigen::Map<const Eigen::VectorXd>(frames.data() + j, D));
  }
  // Rows a crashed run logged after this checkpoint would be logged again: drop them.
  if (!m_cfg.csvLog.empty() && m_comm->rank() == 0 && std::filesystem::exists(m_cfg.csvLog)) {
    std::ifstream in(m_cfg.csvLog);
    std::string line, kept;
    bool header = true;
    while (std::getline(in, line)) {
      if (header || std::strtoll(line.c_str(), nullptr, 10) <= m_updates) kept += line + '\n';
      header = false;
    }
    writeFileAtomically(m_cfg.csvLog, kept);
  }
}

double PpoTrainer::evaluate(int episodes, std::uint64_t seed, int maxSteps) const {
  const Policy p = policy();
  Policy::Workspace ws;
  double total = 0;
  for (int e = 0; e < episodes; ++e) {
    auto env = m_factory(10000 + e);
    Rng rng = makeRng(seed, static_cast<std::uint64_t>(e));
    ObservationWindow window(m_cfg.network.inputDim, m_cfg.network.window);
    window.push(env->reset(rng));
    Eigen::VectorXd a(m_cfg.network.actionDim);
    for (int t = 0; t < maxSteps; ++t) {
      p.act(window, ws, a);
      const StepResult r = env->step(a, rng);
      total += std::isfinite(r.reward) ? r.reward : 0.0;
      if (r.terminated || r.truncated || r.diverged) break;
      window.push(r.observation);
    }
  }
  return total / episodes;
}

}  // namespace exo::learning
