#pragma once
/// Actor-critic network (docs/architecture.md "Learning"): a trunk (LSTM over the window, eqs. 38-42, then
/// attention, eqs. 43-44, then optional dense layers) feeding a diagonal Gaussian head (mean
/// from a linear layer, state-independent log-std parameters) and a value head. The critic has
/// its own trunk by default (`sharedTrunk = false`). A memoryless trunk (`kLastFrameMlp`: dense
/// layers on the newest frame only) exists as a baseline.
///
/// All parameters live in one flat vector, laid out
///   [actor trunk][mean head][log-std (A)][critic trunk, if not shared][value head].
#include <cstdint>
#include <string>
#include <vector>

#include "learning/layers.h"

namespace exo::learning {

enum class TrunkKind : std::uint8_t { kLstmAttention, kLastFrameMlp };
const char* trunkKindName(TrunkKind k);
TrunkKind parseTrunkKind(const std::string& name);

struct NetworkSpec {
  int inputDim{1};     ///< D, frame size
  int window{1};       ///< W, frames per decision (oldest first)
  int actionDim{1};    ///< A
  TrunkKind trunk{TrunkKind::kLstmAttention};
  int lstmHidden{32};  ///< H
  std::vector<int> dense;  ///< sizes of the dense layers after the context (may be empty)
  Activation activation{Activation::kTanh};
  bool sharedTrunk{false};
  double initLogStd{0.0};
  /// Throws exo::Error naming the bad field.
  void validate() const;
  bool operator==(const NetworkSpec&) const = default;
};

/// One trunk: input window -> feature vector.
template <typename T>
class Trunk {
 public:
  Trunk() = default;
  explicit Trunk(const NetworkSpec& spec);

  struct Cache {
    typename LstmLayer<T>::Cache lstm;
    typename AttentionLayer<T>::Cache attention;
    std::vector<typename DenseLayer<T>::Cache> dense;
    MatX<T> lastFrame;                 ///< D x B (memoryless trunk)
    std::vector<MatX<T>> dInputs;      ///< backward: gradient w.r.t. each dense layer's input
    MatX<T> dContext, dHs;
  };

  std::int64_t numParams() const { return m_numParams; }
  int outputDim() const { return m_outputDim; }
  void initialize(T* p, std::uint64_t seed) const;
  /// X: D x (W*B). Returns the features, F x B (a reference into cache).
  const MatX<T>& forward(const T* p, const MatX<T>& X, int batch, Cache& cache) const;
  /// dFeatures: F x B. Accumulates into g.
  void backward(const T* p, const MatX<T>& X, int batch, Cache& cache, const MatX<T>& dFeatures,
                T* g) const;

 private:
  TrunkKind m_kind{TrunkKind::kLstmAttention};
  int m_window{1};
  LstmLayer<T> m_lstm;
  AttentionLayer<T> m_attention;
  std::vector<DenseLayer<T>> m_dense;
  std::vector<std::int64_t> m_denseOffset;
  std::int64_t m_numParams{0};
  int m_outputDim{0};
};

template <typename T>
class ActorCritic {
 public:
  ActorCritic() = default;
  /// Builds the architecture and initialises the parameters from `seed`.
  ActorCritic(const NetworkSpec& spec, std::uint64_t seed);

  /// Per-call scratch (one per thread). forward() fills mean (A x B) and value (1 x B).
  struct Workspace {
    typename Trunk<T>::Cache actorTrunk, criticTrunk;
    typename DenseLayer<T>::Cache meanHead, valueHead;
    MatX<T> dFeatures, dFeaturesValue;
    int batch{0};
    const MatX<T>& mean() const { return meanHead.y; }
    const MatX<T>& value() const { return valueHead.y; }
  };

  const NetworkSpec& spec() const { return m_spec; }
  std::int64_t numParams() const { return m_numParams; }
  VecX<T>& params() { return m_params; }
  const VecX<T>& params() const { return m_params; }
  /// Log-std of the Gaussian head, size A (a view into params()).
  Eigen::Map<const VecX<T>> logStd() const {
    return {m_params.data() + m_logStdOffset, m_spec.actionDim};
  }
  std::int64_t logStdOffset() const { return m_logStdOffset; }

  /// X: D x (W*B). withValue = false skips the critic (inference).
  void forward(const MatX<T>& X, int batch, Workspace& ws, bool withValue = true) const;
  /// Accumulates into grad (size numParams()) the gradient of a loss given dL/dmean (A x B),
  /// dL/dlogstd (A) and dL/dvalue (1 x B), after forward() on the same X and ws.
  void backward(const MatX<T>& X, Workspace& ws, const MatX<T>& dMean, const VecX<T>& dLogStd,
                const MatX<T>& dValue, VecX<T>& grad) const;

 private:
  NetworkSpec m_spec;
  Trunk<T> m_actorTrunk, m_criticTrunk;
  DenseLayer<T> m_meanHead, m_valueHead;
  std::int64_t m_actorTrunkOffset{0}, m_meanOffset{0}, m_logStdOffset{0}, m_criticTrunkOffset{0},
      m_valueOffset{0}, m_numParams{0};
  VecX<T> m_params;
};

}  // namespace exo::learning
