#include "learning/policy.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"

namespace exo::learning {

ObservationWindow::ObservationWindow(int dim, int window) {
  EXO_THROW_UNLESS(dim >= 1 && window >= 1, "observation window must be at least 1x1, got {}x{}",
                   dim, window);
  m_frames.setZero(dim, window);
}

void ObservationWindow::reset() {
  m_frames.setZero();
  m_valid = 0;
}

void ObservationWindow::push(const Eigen::Ref<const Eigen::VectorXd>& frame) {
  EXO_THROW_UNLESS(frame.size() == m_frames.rows(), "observation frame has {} values, expected {}",
                   frame.size(), m_frames.rows());
  const Eigen::Index W = m_frames.cols();
  for (Eigen::Index c = 0; c + 1 < W; ++c) m_frames.col(c) = m_frames.col(c + 1);  // no temporary
  m_frames.col(W - 1) = frame;
  m_valid = std::min<int>(m_valid + 1, static_cast<int>(W));
}

void ObservationWindow::set(const Eigen::MatrixXd& frames, int validFrames) {
  EXO_THROW_UNLESS(frames.rows() == m_frames.rows() && frames.cols() == m_frames.cols() &&
                       validFrames >= 0 && validFrames <= frames.cols(),
                   "observation window restore: {}x{} with {} valid frames does not fit {}x{}",
                   frames.rows(), frames.cols(), validFrames, m_frames.rows(), m_frames.cols());
  m_frames = frames;
  m_valid = validFrames;
}

Policy::Policy(ActorCritic<double> net, RunningNormalizer normalizer, ActionMap actionMap,
               Pins pins)
    : m_net(std::move(net)),
      m_norm(std::move(normalizer)),
      m_map(std::move(actionMap)),
      m_pins(std::move(pins)) {
  EXO_THROW_UNLESS(m_norm.dim() == m_net.spec().inputDim,
                   "policy normaliser has dimension {}, the network input {}", m_norm.dim(),
                   m_net.spec().inputDim);
  EXO_THROW_UNLESS(m_map.size() == m_net.spec().actionDim,
                   "policy action map has {} entries, the network {} actions", m_map.size(),
                   m_net.spec().actionDim);
}

void Policy::act(const Eigen::Ref<const Eigen::MatrixXd>& rawWindow, Workspace& ws,
                 Eigen::Ref<Eigen::VectorXd> action, int validFrames) const {
  const int D = inputDim(), W = window();
  EXO_THROW_UNLESS(rawWindow.rows() == D && rawWindow.cols() == W,
                   "policy window must be {}x{} (frames x window), got {}x{}", D, W,
                   rawWindow.rows(), rawWindow.cols());
  ws.normalized.resize(D, W);
  m_norm.normalize(rawWindow, ws.normalized);
  if (validFrames >= 0 && validFrames < W) ws.normalized.leftCols(W - validFrames).setZero();
  m_net.forward(ws.normalized, 1, ws.net, false);
  ws.u.resize(actionDim());
  ws.u = ws.net.mean().col(0);
  m_map.apply(ws.u, action);
}

void Policy::requirePins(const Pins& expected, const std::string& who) const {
  std::string diff;
  auto add = [&](const std::string& s) { diff += diff.empty() ? s : "; " + s; };
  for (const auto& [k, v] : expected) {
    auto it = m_pins.find(k);
    if (it == m_pins.end())
      add(fmt::format("{} is not pinned by the policy ({} has {})", k, who, v));
    else if (it->second != v)
      add(fmt::format("{}: policy {} vs {} {}", k, it->second, who, v));
  }
  for (const auto& [k, v] : m_pins)
    if (!expected.count(k)) add(fmt::format("{}={} pinned by the policy is unknown to {}", k, v, who));
  EXO_THROW_UNLESS(diff.empty(), "policy settings differ from {}: {}", who, diff);
}

void Policy::writeTo(KeyValueFile& f) const {
  const NetworkSpec& s = m_net.spec();
  f.set("network.trunk", trunkKindName(s.trunk));
  f.setInt("network.input_dim", s.inputDim);
  f.setInt("network.window", s.window);
  f.setInt("network.action_dim", s.actionDim);
  f.setInt("network.lstm_hidden", s.lstmHidden);
  f.set("network.dense", s.dense.empty() ? "-" : fmt::format("{}", fmt::join(s.dense, ",")));
  f.set("network.activation", activationName(s.activation));
  f.setInt("network.shared_trunk", s.sharedTrunk ? 1 : 0);
  f.setReal("network.init_log_std", s.initLogStd);
  f.setInt("network.num_params", m_net.numParams());
  for (int a = 0; a < m_map.size(); ++a) {
    const ActionBound& b = m_map.bounds()[static_cast<std::size_t>(a)];
    f.set(fmt::format("action.{}", a),
          fmt::format("{} {:a} {:a}", boundKindName(b.kind), b.lo, b.hi));
  }
  f.setReal("normalizer.count", m_norm.count());
  f.setReal("normalizer.clip", m_norm.clip());
  f.setVector("normalizer.mean", m_norm.mean());
  f.setVector("normalizer.var", m_norm.var());
  for (const auto& [k, v] : m_pins) f.set("pin." + k, v);
  f.setVector("params", m_net.params());
}

Policy Policy::readFrom(const KeyValueFile& f) {
  NetworkSpec s;
  s.trunk = parseTrunkKind(f.get("network.trunk"));
  s.inputDim = static_cast<int>(f.getInt("network.input_dim"));
  s.window = static_cast<int>(f.getInt("network.window"));
  s.actionDim = static_cast<int>(f.getInt("network.action_dim"));
  s.lstmHidden = static_cast<int>(f.getInt("network.lstm_hidden"));
  const std::string dense = f.get("network.dense");
  if (dense != "-") {
    std::stringstream ss(dense);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      EXO_THROW_UNLESS(!item.empty() && *end == '\0', "{}: network.dense must be sizes like "
                       "64,64, got '{}'", f.source(), dense);
      s.dense.push_back(static_cast<int>(v));
    }
  }
  s.activation = parseActivation(f.get("network.activation").c_str());
  s.sharedTrunk = f.getInt("network.shared_trunk") != 0;
  s.initLogStd = f.getReal("network.init_log_std");
  s.validate();
  ActorCritic<double> net(s, 0);
  const std::int64_t n = f.getInt("network.num_params");
  EXO_THROW_UNLESS(n == net.numParams(),
                   "{}: network.num_params is {} but the described architecture has {}",
                   f.source(), n, net.numParams());
  net.params() = f.getVector("params", net.numParams());
  EXO_THROW_UNLESS(net.params().allFinite(), "{}: params contain non-finite values", f.source());
  std::vector<ActionBound> bounds;
  for (int a = 0; a < s.actionDim; ++a) {
    const std::string& text = f.get(fmt::format("action.{}", a));
    std::stringstream ss(text);
    std::string kind, lo, hi, extra;
    ss >> kind >> lo >> hi >> extra;
    char *endLo = nullptr, *endHi = nullptr;
    const double vlo = std::strtod(lo.c_str(), &endLo), vhi = std::strtod(hi.c_str(), &endHi);
    EXO_THROW_UNLESS(!lo.empty() && !hi.empty() && extra.empty() && *endLo == '\0' &&
                         *endHi == '\0',
                     "{}: action.{} must be 'kind lo hi', got '{:.60}'", f.source(), a, text);
    bounds.push_back({parseBoundKind(kind), vlo, vhi});
  }
  RunningNormalizer norm(s.inputDim);
  norm.setState(f.getReal("normalizer.count"), f.getVector("normalizer.mean", s.inputDim),
                f.getVector("normalizer.var", s.inputDim), f.getReal("normalizer.clip"));
  return Policy(std::move(net), std::move(norm), ActionMap(std::move(bounds)),
                f.withPrefix("pin."));
}

void Policy::save(const std::filesystem::path& path) const {
  KeyValueFile f(kPolicyFileMagic, kPolicyFileVersion);
  writeTo(f);
  f.write(path);
}

Policy Policy::load(const std::filesystem::path& path) {
  const KeyValueFile f = KeyValueFile::read(path, kPolicyFileMagic, kPolicyFileVersion);
  // Errors raised below by shared validators (spec, bounds, normaliser) do not know the file;
  // add it so the user gets one line naming the file and the problem.
  try {
    return readFrom(f);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(f.source(), 0) == 0) throw;
    throw Error(fmt::format("{}: {}", f.source(), what));
  }
}

}  // namespace exo::learning
