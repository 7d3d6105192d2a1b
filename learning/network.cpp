#include "learning/network.h"

#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace exo::learning {

const char* trunkKindName(TrunkKind k) {
  return k == TrunkKind::kLstmAttention ? "lstm_attention" : "last_frame_mlp";
}

TrunkKind parseTrunkKind(const std::string& name) {
  if (name == "lstm_attention") return TrunkKind::kLstmAttention;
  if (name == "last_frame_mlp") return TrunkKind::kLastFrameMlp;
  EXO_THROW("unknown trunk '{}' (expected lstm_attention or last_frame_mlp)", name);
}

void NetworkSpec::validate() const {
  EXO_THROW_UNLESS(inputDim >= 1, "network.input_dim must be >= 1, got {}", inputDim);
  EXO_THROW_UNLESS(window >= 1, "network.window must be >= 1, got {}", window);
  EXO_THROW_UNLESS(actionDim >= 1, "network.action_dim must be >= 1, got {}", actionDim);
  EXO_THROW_UNLESS(trunk != TrunkKind::kLstmAttention || lstmHidden >= 1,
                   "network.lstm_hidden must be >= 1, got {}", lstmHidden);
  EXO_THROW_UNLESS(trunk != TrunkKind::kLastFrameMlp || !dense.empty(),
                   "network.dense must not be empty for a last_frame_mlp trunk");
  for (int d : dense) EXO_THROW_UNLESS(d >= 1, "network.dense sizes must be >= 1, got {}", d);
  EXO_THROW_UNLESS(std::isfinite(initLogStd), "network.init_log_std must be finite");
}

// --------------------------------------------------------------------------------------- Trunk

template <typename T>
Trunk<T>::Trunk(const NetworkSpec& s) : m_kind(s.trunk), m_window(s.window) {
  std::int64_t off = 0;
  int features = s.inputDim;
  if (m_kind == TrunkKind::kLstmAttention) {
    m_lstm = LstmLayer<T>{s.inputDim, s.lstmHidden};
    m_attention = AttentionLayer<T>{s.lstmHidden};
    off = m_lstm.numParams() + m_attention.numParams();
    features = s.lstmHidden;
  }
  for (int d : s.dense) {
    DenseLayer<T> layer;
    layer.inputDim = features;
    layer.outputDim = d;
    layer.activation = s.activation;
    layer.initGain = s.activation == Activation::kRelu ? std::sqrt(2.0) : 1.0;
    m_dense.push_back(layer);
    m_denseOffset.push_back(off);
    off += layer.numParams();
    features = d;
  }
  m_numParams = off;
  m_outputDim = features;
}

template <typename T>
void Trunk<T>::initialize(T* p, std::uint64_t seed) const {
  if (m_kind == TrunkKind::kLstmAttention) {
    m_lstm.initialize(p, splitMix64(seed + 1));
    m_attention.initialize(p + m_lstm.numParams(), splitMix64(seed + 2));
  }
  for (std::size_t k = 0; k < m_dense.size(); ++k)
    m_dense[k].initialize(p + m_denseOffset[k], splitMix64(seed + 3 + k));
}

template <typename T>
const MatX<T>& Trunk<T>::forward(const T* p, const MatX<T>& X, int batch, Cache& c) const {
  const MatX<T>* x = nullptr;
  if (m_kind == TrunkKind::kLstmAttention) {
    m_lstm.forward(p, X, m_window, batch, c.lstm);
    m_attention.forward(p + m_lstm.numParams(), c.lstm.h, m_window, batch, c.attention);
    x = &c.attention.context;
  } else {
    c.lastFrame.resize(X.rows(), batch);
    c.lastFrame = X.rightCols(batch);
    x = &c.lastFrame;
  }
  c.dense.resize(m_dense.size());
  for (std::size_t k = 0; k < m_dense.size(); ++k) {
    m_dense[k].forward(p + m_denseOffset[k], *x, c.dense[k]);
    x = &c.dense[k].y;
  }
  return *x;
}

template <typename T>
void Trunk<T>::backward(const T* p, const MatX<T>& X, int batch, Cache& c,
                        const MatX<T>& dFeatures, T* g) const {
  const bool lstm = m_kind == TrunkKind::kLstmAttention;
  c.dInputs.resize(m_dense.size());
  const MatX<T>* dy = &dFeatures;
  for (std::size_t k = m_dense.size(); k-- > 0;) {
    const MatX<T>& in =
        k > 0 ? c.dense[k - 1].y : (lstm ? c.attention.context : c.lastFrame);
    const bool needDx = k > 0 || lstm;
    m_dense[k].backward(p + m_denseOffset[k], in, c.dense[k], *dy, g + m_denseOffset[k],
                        needDx ? &c.dInputs[k] : nullptr);
    dy = &c.dInputs[k];
  }
  if (!lstm) return;
  m_attention.backward(p + m_lstm.numParams(), c.lstm.h, m_window, batch, c.attention, *dy,
                       g + m_lstm.numParams(), c.dHs);
  m_lstm.backward(p, X, c.lstm, c.dHs, g, nullptr);
}

// --------------------------------------------------------------------------------- ActorCritic

template <typename T>
ActorCritic<T>::ActorCritic(const NetworkSpec& spec, std::uint64_t seed) : m_spec(spec) {
  spec.validate();
  m_actorTrunk = Trunk<T>(spec);
  m_meanHead.inputDim = m_actorTrunk.outputDim();
  m_meanHead.outputDim = spec.actionDim;
  m_meanHead.activation = Activation::kIdentity;
  m_meanHead.initGain = 0.01;  // near-zero initial means: the first policy is the prior N(0, std)
  std::int64_t off = 0;
  m_actorTrunkOffset = off;
  off += m_actorTrunk.numParams();
  m_meanOffset = off;
  off += m_meanHead.numParams();
  m_logStdOffset = off;
  off += spec.actionDim;
  if (!spec.sharedTrunk) {
    m_criticTrunk = Trunk<T>(spec);
    m_criticTrunkOffset = off;
    off += m_criticTrunk.numParams();
  }
  m_valueHead.inputDim = m_actorTrunk.outputDim();
  m_valueHead.outputDim = 1;
  m_valueHead.activation = Activation::kIdentity;
  m_valueHead.initGain = 1.0;
  m_valueOffset = off;
  off += m_valueHead.numParams();
  m_numParams = off;

  m_params.setZero(m_numParams);
  T* p = m_params.data();
  m_actorTrunk.initialize(p + m_actorTrunkOffset, splitMix64(seed ^ 0xAC7042));
  m_meanHead.initialize(p + m_meanOffset, splitMix64(seed ^ 0x3EA4));
  for (int a = 0; a < spec.actionDim; ++a) p[m_logStdOffset + a] = static_cast<T>(spec.initLogStd);
  if (!spec.sharedTrunk)
    m_criticTrunk.initialize(p + m_criticTrunkOffset, splitMix64(seed ^ 0xC417));
  m_valueHead.initialize(p + m_valueOffset, splitMix64(seed ^ 0x7A1E));
}

template <typename T>
void ActorCritic<T>::forward(const MatX<T>& X, int batch, Workspace& ws, bool withValue) const {
  EXO_DEMAND(X.rows() == m_spec.inputDim &&
                 X.cols() == static_cast<Eigen::Index>(m_spec.window) * batch,
             "network input is {}x{}, expected {}x{}", X.rows(), X.cols(), m_spec.inputDim,
             m_spec.window * batch);
  ws.batch = batch;
  const T* p = m_params.data();
  const MatX<T>& fa = m_actorTrunk.forward(p + m_actorTrunkOffset, X, batch, ws.actorTrunk);
  m_meanHead.forward(p + m_meanOffset, fa, ws.meanHead);
  if (!withValue) return;
  const MatX<T>& fc = m_spec.sharedTrunk
                          ? fa
                          : m_criticTrunk.forward(p + m_criticTrunkOffset, X, batch,
                                                  ws.criticTrunk);
  m_valueHead.forward(p + m_valueOffset, fc, ws.valueHead);
}

template <typename T>
void ActorCritic<T>::backward(const MatX<T>& X, Workspace& ws, const MatX<T>& dMean,
                              const VecX<T>& dLogStd, const MatX<T>& dValue,
                              VecX<T>& grad) const {
  EXO_DEMAND(grad.size() == m_numParams, "gradient has size {}, expected {}", grad.size(),
             m_numParams);
  const T* p = m_params.data();
  T* g = grad.data();
  const int B = ws.batch;
  auto features = [&](const typename Trunk<T>::Cache& c, const Trunk<T>& trunk) -> const MatX<T>& {
    (void)trunk;
    if (!c.dense.empty()) return c.dense.back().y;
    return m_spec.trunk == TrunkKind::kLstmAttention ? c.attention.context : c.lastFrame;
  };
  const MatX<T>& fa = features(ws.actorTrunk, m_actorTrunk);
  m_meanHead.backward(p + m_meanOffset, fa, ws.meanHead, dMean, g + m_meanOffset, &ws.dFeatures);
  Eigen::Map<VecX<T>>(g + m_logStdOffset, m_spec.actionDim) += dLogStd;
  if (m_spec.sharedTrunk) {
    m_valueHead.backward(p + m_valueOffset, fa, ws.valueHead, dValue, g + m_valueOffset,
                         &ws.dFeaturesValue);
    ws.dFeatures += ws.dFeaturesValue;
    m_actorTrunk.backward(p + m_actorTrunkOffset, X, B, ws.actorTrunk, ws.dFeatures,
                          g + m_actorTrunkOffset);
  } else {
    m_actorTrunk.backward(p + m_actorTrunkOffset, X, B, ws.actorTrunk, ws.dFeatures,
                          g + m_actorTrunkOffset);
    const MatX<T>& fc = features(ws.criticTrunk, m_criticTrunk);
    m_valueHead.backward(p + m_valueOffset, fc, ws.valueHead, dValue, g + m_valueOffset,
                         &ws.dFeaturesValue);
    m_criticTrunk.backward(p + m_criticTrunkOffset, X, B, ws.criticTrunk, ws.dFeaturesValue,
                           g + m_criticTrunkOffset);
  }
}

template class Trunk<float>;
template class Trunk<double>;
template class ActorCritic<float>;
template class ActorCritic<double>;

}  // namespace exo::learning
