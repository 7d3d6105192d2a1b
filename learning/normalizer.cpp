#include "learning/normalizer.h"

#include <cmath>

#include "core/error.h"

namespace exo::learning {

RunningNormalizer::RunningNormalizer(int dim, double clip) : m_clip(clip) {
  EXO_THROW_UNLESS(dim >= 0, "normaliser dimension must be >= 0, got {}", dim);
  EXO_THROW_UNLESS(clip > 0, "normaliser clip must be > 0, got {}", clip);
  m_mean.setZero(dim);
  m_var.setOnes(dim);
  refresh();
}

void RunningNormalizer::refresh() { m_invStd = (m_var.array() + kVarEps).rsqrt().matrix(); }

void RunningNormalizer::update(const Eigen::MatrixXd& frames) {
  EXO_DEMAND(frames.rows() == dim(), "normaliser of dim {} given {} rows", dim(), frames.rows());
  const double n = static_cast<double>(frames.cols());
  if (n == 0) return;
  const Eigen::VectorXd mean = frames.rowwise().mean();
  const Eigen::VectorXd var = (frames.colwise() - mean).array().square().rowwise().sum() / n;
  merge(n, mean, var);
}

void RunningNormalizer::merge(double n, const Eigen::VectorXd& mean, const Eigen::VectorXd& var) {
  EXO_DEMAND(mean.size() == dim() && var.size() == dim(), "normaliser merge size mismatch");
  if (n <= 0) return;
  const double tot = m_count + n;
  const Eigen::VectorXd delta = mean - m_mean;
  m_mean += delta * (n / tot);
  m_var = (m_var * m_count + var * n + delta.cwiseAbs2() * (m_count * n / tot)) / tot;
  m_count = tot;
  refresh();
}

void RunningNormalizer::setState(double count, Eigen::VectorXd mean, Eigen::VectorXd var,
                                 double clip) {
  EXO_THROW_UNLESS(mean.size() == var.size(), "normaliser mean has {} entries, var {}",
                   mean.size(), var.size());
  EXO_THROW_UNLESS(count > 0 && std::isfinite(count), "normaliser count must be > 0, got {}",
                   count);
  EXO_THROW_UNLESS(clip > 0, "normaliser clip must be > 0, got {}", clip);
  EXO_THROW_UNLESS(mean.allFinite() && var.allFinite() && (var.array() >= 0).all(),
                   "normaliser mean/var must be finite with var >= 0");
  m_count = count;
  m_mean = std::move(mean);
  m_var = std::move(var);
  m_clip = clip;
  refresh();
}

void RunningNormalizer::normalize(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                  Eigen::Ref<Eigen::MatrixXd> out) const {
  EXO_DEMAND(x.rows() == dim() && out.rows() == dim() && out.cols() == x.cols(),
             "normaliser of dim {} given {}x{} -> {}x{}", dim(), x.rows(), x.cols(), out.rows(),
             out.cols());
  out.array() = ((x.colwise() - m_mean).array().colwise() * m_invStd.array())
                    .max(-m_clip)
                    .min(m_clip);
}

}  // namespace exo::learning
