#pragma once
/// Running mean/std observation normaliser (saved with the policy). Statistics are merged with
/// the parallel-variance formula (Chan et al.), so batches, workers and MPI ranks can be
/// combined exactly: x_norm = clip((x - mean) / sqrt(var + 1e-8), -clip, clip).
/// It starts as mean 0, var 1 with a pseudo-count of 1e-4 (the OpenAI-Baselines convention).
#include <Eigen/Core>

namespace exo::learning {

class RunningNormalizer {
 public:
  static constexpr double kVarEps = 1e-8;
  static constexpr double kInitialCount = 1e-4;

  RunningNormalizer() = default;
  explicit RunningNormalizer(int dim, double clip = 10.0);

  int dim() const { return static_cast<int>(m_mean.size()); }
  double clip() const { return m_clip; }
  double count() const { return m_count; }
  const Eigen::VectorXd& mean() const { return m_mean; }
  const Eigen::VectorXd& var() const { return m_var; }

  /// Adds samples (columns of `frames`, dim x n).
  void update(const Eigen::MatrixXd& frames);
  /// Merges a batch given by its count, mean and (population) variance.
  void merge(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var);
  /// Restores saved statistics; throws exo::Error on inconsistent sizes or values.
  void setState(double count, Eigen::VectorXd mean, Eigen::VectorXd var, double clip);

  /// out = normalised x; no allocation. out may alias nothing else.
  void normalize(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const;

 private:
  Eigen::VectorXd m_mean, m_var, m_invStd;
  double m_count{kInitialCount}, m_clip{10.0};
  void refresh();
};

}  // namespace exo::learning
