#include "learning/layers.h"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "core/rng.h"

namespace exo::learning {

const char* activationName(Activation a) {
  switch (a) {
    case Activation::kIdentity: return "identity";
    case Activation::kTanh: return "tanh";
    case Activation::kRelu: return "relu";
  }
  return "?";
}

Activation parseActivation(const char* name) {
  for (Activation a : {Activation::kIdentity, Activation::kTanh, Activation::kRelu})
    if (std::strcmp(name, activationName(a)) == 0) return a;
  EXO_THROW("unknown activation '{}' (expected identity, tanh or relu)", name);
}

namespace {

template <typename T>
using MapM = Eigen::Map<MatX<T>>;
template <typename T>
using CMapM = Eigen::Map<const MatX<T>>;
template <typename T>
using CMapV = Eigen::Map<const VecX<T>>;

template <typename T>
void fillUniform(T* p, std::int64_t n, double k, Rng& rng) {
  for (std::int64_t i = 0; i < n; ++i) p[i] = static_cast<T>(sampleUniform(rng, -k, k));
}

template <typename Derived>
auto sigmoidOf(const Eigen::ArrayBase<Derived>& x) {
  using S = typename Derived::Scalar;
  return S(1) / (S(1) + (-x).exp());
}

// tanh for the LSTM. Eigen 3.4 vectorises tanh for float (a rational approximation) but evaluates
// it with scalar std::tanh for double, which made the fp64 LSTM ~3x slower than needed. For
// double use tanh(x) = 2 / (1 + exp(-2x)) - 1 with Eigen's vectorised exp (absolute error ~1e-16;
// exact limits +-1 for large |x|). The backward pass uses 1 - y^2 of this y, as for std::tanh.
template <typename Derived>
auto tanhOf(const Eigen::ArrayBase<Derived>& x) {
  using S = typename Derived::Scalar;
  if constexpr (std::is_same_v<S, double>)
    return S(2) / (S(1) + (S(-2) * x).exp()) - S(1);
  else
    return x.tanh();
}

}  // namespace

// ---------------------------------------------------------------------------------------- LSTM

template <typename T>
void LstmLayer<T>::initialize(T* p, std::uint64_t seed) const {
  Rng rng = makeRng(seed, 0x157A);
  const int H = hidden, D = inputDim;
  const double k = 1.0 / std::sqrt(static_cast<double>(H));  // the usual U(-1/sqrt(H), 1/sqrt(H))
  fillUniform(p, 4LL * H * (D + H), k, rng);
  T* b = p + 4LL * H * (D + H);
  for (int r = 0; r < 4 * H; ++r) b[r] = (r >= H && r < 2 * H) ? T(1) : T(0);
}

template <typename T>
void LstmLayer<T>::forward(const T* p, const MatX<T>& X, int window, int batch,
                           Cache& c) const {
  const int H = hidden, D = inputDim, W = window, B = batch;
  EXO_DEMAND(X.rows() == D && X.cols() == static_cast<Eigen::Index>(W) * B,
             "LSTM input is {}x{}, expected {}x{}", X.rows(), X.cols(), D, W * B);
  CMapM<T> Wx(p, 4 * H, D), Wh(p + 4LL * H * D, 4 * H, H);
  CMapV<T> b(p + 4LL * H * (D + H), 4 * H);
  c.window = W;
  c.batch = B;
  c.gates.resize(4 * H, W * B);
  c.cell.resize(H, W * B);
  c.tanhCell.resize(H, W * B);
  c.h.resize(H, W * B);
  // The input part of every gate for all frames in one product.
  c.gates.noalias() = Wx * X;
  c.gates.colwise() += b;
  for (int t = 0; t < W; ++t) {
    auto G = c.gates.middleCols(static_cast<Eigen::Index>(t) * B, B);
    if (t > 0) G.noalias() += Wh * c.h.middleCols(static_cast<Eigen::Index>(t - 1) * B, B);
    G.topRows(3 * H).array() = sigmoidOf(G.topRows(3 * H).array());
    G.bottomRows(H).array() = tanhOf(G.bottomRows(H).array());
    auto C = c.cell.middleCols(static_cast<Eigen::Index>(t) * B, B);
    const auto i = G.topRows(H).array();
    const auto f = G.middleRows(H, H).array();
    const auto g = G.bottomRows(H).array();
    if (t > 0)
      C.array() = f * c.cell.middleCols(static_cast<Eigen::Index>(t - 1) * B, B).array() + i * g;
    else
      C.array() = i * g;
    auto TC = c.tanhCell.middleCols(static_cast<Eigen::Index>(t) * B, B);
    TC.array() = tanhOf(C.array());
    c.h.middleCols(static_cast<Eigen::Index>(t) * B, B).array() =
        G.middleRows(2 * H, H).array() * TC.array();
  }
}

template <typename T>
void LstmLayer<T>::backward(const T* p, const MatX<T>& X, Cache& c, const MatX<T>& dH, T* g,
                            MatX<T>* dX) const {
  const int H = hidden, D = inputDim, W = c.window, B = c.batch;
  CMapM<T> Wx(p, 4 * H, D), Wh(p + 4LL * H * D, 4 * H, H);
  MapM<T> gWx(g, 4 * H, D), gWh(g + 4LL * H * D, 4 * H, H);
  Eigen::Map<VecX<T>> gb(g + 4LL * H * (D + H), 4 * H);
  c.dGates.resize(4 * H, W * B);
  c.dh.resize(H, B);
  c.dc.resize(H, B);
  c.dhNext.setZero(H, B);
  c.dcNext.setZero(H, B);
  for (int t = W - 1; t >= 0; --t) {
    const Eigen::Index col = static_cast<Eigen::Index>(t) * B;
    const auto G = c.gates.middleCols(col, B);
    const auto i = G.topRows(H).array();
    const auto f = G.middleRows(H, H).array();
    const auto o = G.middleRows(2 * H, H).array();
    const auto gg = G.bottomRows(H).array();
    const auto tc = c.tanhCell.middleCols(col, B).array();
    c.dh.array() = dH.middleCols(col, B).array() + c.dhNext.array();
    c.dc.array() = c.dcNext.array() + c.dh.array() * o * (T(1) - tc.square());  // eq. 42
    auto dG = c.dGates.middleCols(col, B);
    dG.topRows(H).array() = c.dc.array() * gg * i * (T(1) - i);                   // eq. 38
    if (t > 0)
      dG.middleRows(H, H).array() =
          c.dc.array() * c.cell.middleCols(col - B, B).array() * f * (T(1) - f);  // eq. 39
    else
      dG.middleRows(H, H).setZero();
    dG.middleRows(2 * H, H).array() = c.dh.array() * tc * o * (T(1) - o);         // eq. 40
    dG.bottomRows(H).array() = c.dc.array() * i * (T(1) - gg.square());            // eq. 41
    c.dcNext.array() = c.dc.array() * f;
    if (t > 0) c.dhNext.noalias() = Wh.transpose() * dG;
  }
  gWx.noalias() += c.dGates * X.transpose();
  if (W > 1) {
    const Eigen::Index n = static_cast<Eigen::Index>(W - 1) * B;
    gWh.noalias() += c.dGates.rightCols(n) * c.h.leftCols(n).transpose();
  }
  gb += c.dGates.rowwise().sum();
  if (dX) dX->noalias() = Wx.transpose() * c.dGates;
}

// ----------------------------------------------------------------------------------- Attention

template <typename T>
void AttentionLayer<T>::initialize(T* p, std::uint64_t seed) const {
  Rng rng = makeRng(seed, 0xA77E);
  fillUniform(p, hidden, 1.0 / std::sqrt(static_cast<double>(hidden)), rng);
  p[hidden] = T(0);
}

template <typename T>
void AttentionLayer<T>::forward(const T* p, const MatX<T>& Hs, int window, int batch,
                                Cache& c) const {
  const int H = hidden, W = window, B = batch;
  CMapV<T> wa(p, H);
  const T ba = p[H];
  c.alpha.resize(B, W);
  // Scores e (eq. 43): as a 1 x WB row, column t*B + b, which is the B x W matrix alpha.
  Eigen::Map<RowVecX<T>>(c.alpha.data(), static_cast<Eigen::Index>(W) * B).noalias() =
      wa.transpose() * Hs;
  c.alpha.array() += ba;
  // Softmax over the window for every sample (shifted by the max for range safety).
  c.rowTmp.resize(B);
  c.rowTmp.noalias() = c.alpha.rowwise().maxCoeff();
  c.alpha.colwise() -= c.rowTmp;
  c.alpha.array() = c.alpha.array().exp();
  c.rowTmp.noalias() = c.alpha.rowwise().sum();
  c.alpha.array().colwise() /= c.rowTmp.array();
  // Context (eq. 44).
  c.context.setZero(H, B);
  for (int t = 0; t < W; ++t)
    c.context.noalias() +=
        Hs.middleCols(static_cast<Eigen::Index>(t) * B, B) * c.alpha.col(t).asDiagonal();
}

template <typename T>
void AttentionLayer<T>::backward(const T* p, const MatX<T>& Hs, int window, int batch, Cache& c,
                                 const MatX<T>& dContext, T* g, MatX<T>& dHs) const {
  const int H = hidden, W = window, B = batch;
  CMapV<T> wa(p, H);
  c.dAlpha.resize(B, W);
  for (int t = 0; t < W; ++t)
    c.dAlpha.col(t).transpose() =
        (Hs.middleCols(static_cast<Eigen::Index>(t) * B, B).array() * dContext.array())
            .colwise()
            .sum();
  // Softmax backward: de_j = alpha_j (dalpha_j - sum_k alpha_k dalpha_k).
  c.rowTmp.resize(B);
  c.rowTmp.noalias() = (c.alpha.array() * c.dAlpha.array()).rowwise().sum().matrix();
  c.dScores.resize(B, W);
  c.dScores.array() = c.alpha.array() * (c.dAlpha.colwise() - c.rowTmp).array();
  dHs.resize(H, static_cast<Eigen::Index>(W) * B);
  const Eigen::Map<const RowVecX<T>> de(c.dScores.data(), static_cast<Eigen::Index>(W) * B);
  dHs.noalias() = wa * de;
  for (int t = 0; t < W; ++t)
    dHs.middleCols(static_cast<Eigen::Index>(t) * B, B).noalias() +=
        dContext * c.alpha.col(t).asDiagonal();
  Eigen::Map<VecX<T>>(g, H).noalias() += Hs * de.transpose();
  g[H] += de.sum();
}

// --------------------------------------------------------------------------------------- Dense

template <typename T>
void DenseLayer<T>::initialize(T* p, std::uint64_t seed) const {
  Rng rng = makeRng(seed, 0xDE45E);
  const double sd = initGain / std::sqrt(static_cast<double>(inputDim));
  const std::int64_t n = static_cast<std::int64_t>(outputDim) * inputDim;
  for (std::int64_t k = 0; k < n; ++k) p[k] = static_cast<T>(sd * sampleNormal(rng));
  for (int k = 0; k < outputDim; ++k) p[n + k] = T(0);
}

template <typename T>
void DenseLayer<T>::forward(const T* p, const MatX<T>& X, Cache& c) const {
  EXO_DEMAND(X.rows() == inputDim, "dense input has {} rows, expected {}", X.rows(), inputDim);
  CMapM<T> Wm(p, outputDim, inputDim);
  CMapV<T> b(p + static_cast<std::int64_t>(outputDim) * inputDim, outputDim);
  c.y.resize(outputDim, X.cols());
  c.y.noalias() = Wm * X;
  c.y.colwise() += b;
  if (activation == Activation::kTanh)
    c.y.array() = c.y.array().tanh();
  else if (activation == Activation::kRelu)
    c.y.array() = c.y.array().max(T(0));
}

template <typename T>
void DenseLayer<T>::backward(const T* p, const MatX<T>& X, Cache& c, const MatX<T>& dY, T* g,
                             MatX<T>* dX) const {
  CMapM<T> Wm(p, outputDim, inputDim);
  const std::int64_t n = static_cast<std::int64_t>(outputDim) * inputDim;
  MapM<T> gW(g, outputDim, inputDim);
  Eigen::Map<VecX<T>> gb(g + n, outputDim);
  const MatX<T>* dz = &dY;
  if (activation == Activation::kTanh) {
    c.dz.resize(dY.rows(), dY.cols());
    c.dz.array() = dY.array() * (T(1) - c.y.array().square());
    dz = &c.dz;
  } else if (activation == Activation::kRelu) {
    c.dz.resize(dY.rows(), dY.cols());
    c.dz.array() = (c.y.array() > T(0)).select(dY.array(), T(0));
    dz = &c.dz;
  }
  gW.noalias() += *dz * X.transpose();
  gb += dz->rowwise().sum();
  if (dX) dX->noalias() = Wm.transpose() * *dz;
}

template struct LstmLayer<float>;
template struct LstmLayer<double>;
template struct AttentionLayer<float>;
template struct AttentionLayer<double>;
template struct DenseLayer<float>;
template struct DenseLayer<double>;

}  // namespace exo::learning
