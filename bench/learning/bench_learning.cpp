// Benchmarks of the learning library on the reference network: W = 16 frames of 20
// inputs, LSTM hidden 32, attention, linear Gaussian head (3 actions) and value head, separate
// actor and critic trunks. Counters: samples/s and achieved GFLOP/s (matrix-product FLOPs of
// forward + backward, counted analytically below; element-wise work is not counted).
#include <benchmark/benchmark.h>

#include "core/rng.h"
#include "learning/ppo.h"

namespace exo::learning {
namespace {

constexpr int kW = 16, kD = 20, kH = 32, kA = 3;

NetworkSpec referenceSpec() {
  NetworkSpec s;
  s.inputDim = kD;
  s.window = kW;
  s.actionDim = kA;
  s.lstmHidden = kH;
  s.dense = {};
  s.sharedTrunk = false;
  return s;
}

/// Multiply-add FLOPs (2 per MAC) per sample for forward + backward of actor and critic.
double flopsPerSample() {
  const double W = kW, D = kD, H = kH, A = kA;
  const double lstmFwd = 2 * 4 * H * D * W + 2 * 4 * H * H * (W - 1);
  const double attFwd = 2 * H * W /*scores*/ + 2 * H * W /*context*/;
  const double lstmBwd = 2 * 4 * H * D * W /*dWx*/ + 2 * 2 * 4 * H * H * (W - 1) /*dWh, dh*/;
  const double attBwd = 3 * 2 * H * W;
  const double heads = 3 * 2 * H * (A + 1);
  return 2 * (lstmFwd + attFwd + lstmBwd + attBwd) + heads;
}

template <typename T>
RolloutBatch<T> randomBatch(int S, Rng& rng) {
  RolloutBatch<T> b;
  b.size = S;
  b.window = kW;
  b.obs.resize(kD, static_cast<Eigen::Index>(kW) * S);
  for (Eigen::Index k = 0; k < b.obs.size(); ++k) b.obs.data()[k] = T(sampleNormal(rng));
  b.u.resize(kA, S);
  for (Eigen::Index k = 0; k < b.u.size(); ++k) b.u.data()[k] = T(sampleNormal(rng));
  b.logp = VecX<T>::Constant(S, T(-3.0));
  b.values.resize(S);
  b.advantages.resize(S);
  b.returns.resize(S);
  for (int s = 0; s < S; ++s) {
    b.values[s] = T(0.1 * sampleNormal(rng));
    b.advantages[s] = T(sampleNormal(rng));
    b.returns[s] = T(sampleNormal(rng));
  }
  return b;
}

PpoConfig referenceConfig() {
  PpoConfig c;
  c.network = referenceSpec();
  c.epochs = 10;
  c.minibatchSize = 256;
  c.learningRate = 3e-4;
  c.maxGradNorm = 0.5;
  c.targetKl = 0.0;  // no early stop: always the full 10 epochs
  return c;
}

// One decision: normalise the 20x16 window, actor forward, mean through the action map.
void BM_PolicyInference(benchmark::State& state) {
  const Policy p(ActorCritic<double>(referenceSpec(), 1), RunningNormalizer(kD),
                 ActionMap({{BoundKind::kSoftplus, 0, 0},
                            {BoundKind::kSoftplus, 0, 0},
                            {BoundKind::kSoftplus, 1, 0}}),
                 {});
  Policy::Workspace ws;
  Rng rng = makeRng(1);
  Eigen::MatrixXd w(kD, kW);
  for (Eigen::Index k = 0; k < w.size(); ++k) w.data()[k] = sampleNormal(rng);
  Eigen::VectorXd a(kA);
  for (auto _ : state) {
    p.act(w, ws, a);
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_PolicyInference)->Unit(benchmark::kMicrosecond);

template <typename T>
void BM_ActorForwardSingle(benchmark::State& state) {
  const ActorCritic<T> net(referenceSpec(), 1);
  typename ActorCritic<T>::Workspace ws;
  Rng rng = makeRng(1);
  MatX<T> x(kD, kW);
  for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = T(sampleNormal(rng));
  for (auto _ : state) {
    net.forward(x, 1, ws, false);
    benchmark::DoNotOptimize(ws.mean().data());
  }
}
BENCHMARK_TEMPLATE(BM_ActorForwardSingle, float)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_ActorForwardSingle, double)->Unit(benchmark::kMicrosecond);

// One PPO step on a 256-window minibatch: forward + backward of actor and critic + Adam.
template <typename T>
void BM_PpoMinibatchStep(benchmark::State& state) {
  PpoConfig c = referenceConfig();
  c.epochs = 1;
  LocalCommunicator comm;
  PpoOptimizer<T> opt(c, comm);
  ActorCritic<T> net(referenceSpec(), 1);
  Adam<T> adam(net.numParams(), c.adam);
  Rng rng = makeRng(2);
  RolloutBatch<T> batch = randomBatch<T>(256, rng);
  for (auto _ : state) opt.optimize(net, adam, batch, 3e-4, rng);
  const double samples = 256.0 * static_cast<double>(state.iterations());
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(samples * flopsPerSample() * 1e-9, benchmark::Counter::kIsRate);
}
BENCHMARK_TEMPLATE(BM_PpoMinibatchStep, float)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PpoMinibatchStep, double)->Unit(benchmark::kMillisecond);

// One full PPO update: 8192 windows, 10 epochs, minibatch 256 (320 optimiser steps).
template <typename T>
void BM_FullPpoUpdate(benchmark::State& state) {
  PpoConfig c = referenceConfig();
  c.optimizerThreads = static_cast<int>(state.range(0));
  LocalCommunicator comm;
  PpoOptimizer<T> opt(c, comm);
  ActorCritic<T> net(referenceSpec(), 1);
  Adam<T> adam(net.numParams(), c.adam);
  Rng rng = makeRng(3);
  RolloutBatch<T> batch = randomBatch<T>(8192, rng);
  for (auto _ : state) {
    const OptimizeStats s = opt.optimize(net, adam, batch, 3e-4, rng);
    benchmark::DoNotOptimize(s.gradNorm);
  }
  const double samples = 8192.0 * 10 * static_cast<double>(state.iterations());
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(samples * flopsPerSample() * 1e-9, benchmark::Counter::kIsRate);
  state.counters["MFLOP_per_sample"] = flopsPerSample() * 1e-6;
}
// Arg: optimizer threads. /1 is the single-thread comparison with PyTorch; /2 uses both cores
// (wall clock is the meaningful time there).
BENCHMARK_TEMPLATE(BM_FullPpoUpdate, float)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FullPpoUpdate, double)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

}  // namespace
}  // namespace exo::learning

BENCHMARK_MAIN();
