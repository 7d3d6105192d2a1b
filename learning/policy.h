#pragma once
/// A deployable policy: the actor-critic network, the observation normaliser, the bounded
/// action map and the caller's pinned settings (docs/architecture.md "Learning": a policy pins what its
/// observations depend on, e.g. alpha1, alpha2, gamma, s0, periods, observation layout).
///
/// Policy file (format "exozero-policy 1", see keyvalue_file.h): architecture, sizes,
/// normaliser, action bounds, pins ("pin.<key> <value>") and parameters, checksummed and written
/// atomically. Loading a corrupt, truncated, edited or mismatched file throws exo::Error with one
/// line naming the file and what is wrong.
#include <filesystem>
#include <map>
#include <string>

#include "learning/action_map.h"
#include "learning/keyvalue_file.h"
#include "learning/network.h"
#include "learning/normalizer.h"

namespace exo::learning {

using Pins = std::map<std::string, std::string>;

inline constexpr int kPolicyFileVersion = 1;
inline constexpr const char* kPolicyFileMagic = "exozero-policy";

/// The last W raw frames (D x W, oldest first) of the current episode, as training builds them:
/// reset() at an episode start, push() every policy period. push() does not allocate.
class ObservationWindow {
 public:
  ObservationWindow() = default;
  ObservationWindow(int dim, int window);
  void reset();
  void push(const Eigen::Ref<const Eigen::VectorXd>& frame);
  const Eigen::MatrixXd& frames() const { return m_frames; }
  /// Frames of this episode in the window (<= W); older columns are padding.
  int validFrames() const { return m_valid; }
  /// Restores a saved window (checkpoints).
  void set(const Eigen::MatrixXd& frames, int validFrames);

 private:
  Eigen::MatrixXd m_frames;
  int m_valid{0};
};

class Policy {
 public:
  Policy() = default;
  /// Throws exo::Error when the parts disagree in size.
  Policy(ActorCritic<double> net, RunningNormalizer normalizer, ActionMap actionMap, Pins pins);

  const ActorCritic<double>& network() const { return m_net; }
  const RunningNormalizer& normalizer() const { return m_norm; }
  const ActionMap& actionMap() const { return m_map; }
  const Pins& pins() const { return m_pins; }
  int inputDim() const { return m_net.spec().inputDim; }
  int window() const { return m_net.spec().window; }
  int actionDim() const { return m_net.spec().actionDim; }

  /// Scratch for act(); one per thread. After the first call act() does not allocate.
  struct Workspace {
    Eigen::MatrixXd normalized;  ///< D x W
    ActorCritic<double>::Workspace net;
    Eigen::VectorXd u;
  };
  /// Deterministic action a = map(mean) for a window of raw frames (D x W, oldest first).
  /// validFrames < W (episode start): only the newest validFrames columns are real frames; the
  /// older ones are set to zero after normalisation (the running mean), as in training.
  void act(const Eigen::Ref<const Eigen::MatrixXd>& rawWindow, Workspace& ws,
           Eigen::Ref<Eigen::VectorXd> action, int validFrames = -1) const;
  void act(const ObservationWindow& window, Workspace& ws,
           Eigen::Ref<Eigen::VectorXd> action) const {
    act(window.frames(), ws, action, window.validFrames());
  }

  /// Throws exo::Error naming every key whose pinned value differs from `expected` (or is
  /// missing on either side); `who` names the caller in the message.
  void requirePins(const Pins& expected, const std::string& who) const;

  void save(const std::filesystem::path& path) const;
  static Policy load(const std::filesystem::path& path);

  /// The file's key/value content (used by checkpoints, which embed the policy).
  void writeTo(KeyValueFile& f) const;
  static Policy readFrom(const KeyValueFile& f);

 private:
  ActorCritic<double> m_net;
  RunningNormalizer m_norm;
  ActionMap m_map;
  Pins m_pins;
};

}  // namespace exo::learning
