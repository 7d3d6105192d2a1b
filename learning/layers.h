#pragma once
/// Network layers with hand-written forward and backward passes (docs/architecture.md "Learning").
///
/// Conventions shared by every layer:
///  - A layer owns no parameters. Its parameters are a contiguous slice of one flat vector
///    (so Adam, gradient clipping, MPI averaging and file I/O see a single array); the layer is
///    given `const T* p` pointing at its slice and accumulates (+=) its gradient into `T* g` with
///    the same layout. Matrices in a slice are column-major.
///  - A minibatch of B windows of W frames of D inputs is one D x (W*B) matrix: column t*B + b is
///    frame t (oldest first) of window b. Per-sample vectors are columns.
///  - Caches are per-call scratch (Model/Data split): sized on first use, reused without
///    allocation while the batch shape stays the same.
/// Templated on the scalar (float, double); both are instantiated in layers.cpp.
#include <Eigen/Core>
#include <cstdint>

namespace exo::learning {

template <typename T>
using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <typename T>
using VecX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using RowVecX = Eigen::Matrix<T, 1, Eigen::Dynamic>;

enum class Activation : std::uint8_t { kIdentity, kTanh, kRelu };
const char* activationName(Activation a);
/// Parses "identity", "tanh" or "relu"; throws exo::Error otherwise.
Activation parseActivation(const char* name);

/// LSTM over a window, eqs. 38-42: gates i, f, o = sigmoid(W s_t + U h_{t-1} + b), candidate
/// g = tanh(W_c s_t + U_c h_{t-1} + b_c), c_t = f c_{t-1} + i g, h_t = o tanh(c_t); h_{-1} =
/// c_{-1} = 0. Parameter slice: Wx (4H x D), Wh (4H x H), b (4H), gate row blocks [i; f; o; g].
template <typename T>
struct LstmLayer {
  int inputDim{0}, hidden{0};

  struct Cache {
    int window{0}, batch{0};
    MatX<T> gates;  ///< 4H x WB, activated gates [i; f; o; g]
    MatX<T> cell;   ///< H x WB, c_t
    MatX<T> tanhCell;
    MatX<T> h;      ///< H x WB, h_t (the layer's output)
    // backward scratch
    MatX<T> dGates, dh, dc, dhNext, dcNext;
  };

  std::int64_t numParams() const { return 4LL * hidden * (inputDim + hidden + 1); }
  /// Gate biases: forget gate 1 (a common choice that keeps memory early in training), others 0.
  void initialize(T* p, std::uint64_t seed) const;
  /// X: D x (W*B). Output in cache.h.
  void forward(const T* p, const MatX<T>& X, int window, int batch, Cache& cache) const;
  /// dH: H x (W*B), the loss gradient w.r.t. every h_t. Accumulates into g; writes dX when given.
  void backward(const T* p, const MatX<T>& X, Cache& cache, const MatX<T>& dH, T* g,
                MatX<T>* dX) const;
};

/// Attention over the window, eqs. 43-44: e_j = w_a' h_j + b_a, alpha = softmax_j(e),
/// context = sum_j alpha_j h_j. Parameter slice: w_a (H), b_a (1). Note b_a shifts every score
/// equally, so it cancels in the softmax: its gradient is exactly zero (kept for eq. 43 fidelity).
template <typename T>
struct AttentionLayer {
  int hidden{0};

  struct Cache {
    MatX<T> alpha;    ///< B x W attention weights
    MatX<T> context;  ///< H x B
    VecX<T> rowTmp;   ///< B, softmax max / sum scratch
    MatX<T> dAlpha, dScores;
  };

  std::int64_t numParams() const { return hidden + 1; }
  void initialize(T* p, std::uint64_t seed) const;
  /// Hs: H x (W*B) hidden states (LstmLayer::Cache::h).
  void forward(const T* p, const MatX<T>& Hs, int window, int batch, Cache& cache) const;
  /// dContext: H x B. Accumulates into g, writes dHs (H x W*B).
  void backward(const T* p, const MatX<T>& Hs, int window, int batch, Cache& cache,
                const MatX<T>& dContext, T* g, MatX<T>& dHs) const;
};

/// Dense layer y = act(W x + b). Parameter slice: W (out x in), b (out).
template <typename T>
struct DenseLayer {
  int inputDim{0}, outputDim{0};
  Activation activation{Activation::kTanh};
  /// Initial weights are N(0, initGain^2 / inputDim).
  double initGain{1.0};

  struct Cache {
    MatX<T> y;   ///< out x B
    MatX<T> dz;  ///< backward scratch
  };

  std::int64_t numParams() const { return static_cast<std::int64_t>(outputDim) * (inputDim + 1); }
  void initialize(T* p, std::uint64_t seed) const;
  void forward(const T* p, const MatX<T>& X, Cache& cache) const;
  /// dY: out x B. Accumulates into g; writes dX (in x B) when given.
  void backward(const T* p, const MatX<T>& X, Cache& cache, const MatX<T>& dY, T* g,
                MatX<T>* dX) const;
};

}  // namespace exo::learning
