#pragma once
/// Paired-comparison statistics for held-out evaluations (issue 16 item 6): the mean of paired
/// differences with a percentile-bootstrap confidence interval, and the two-sided Wilcoxon
/// signed-rank test.
///
/// Wilcoxon (Wilcoxon 1945; the conventions of scipy.stats.wilcoxon's defaults): zero differences
/// are dropped ("wilcox" zero method), the |d| are ranked with average ranks for ties, W+ is the
/// rank sum of the positive differences. With no ties and n <= 50 non-zero differences the p-value
/// is exact, 2 min(P(W+ <= w), P(W+ >= w)) under the null of symmetric signs (counted over all 2^n
/// sign patterns); otherwise the normal approximation with the tie correction of the variance,
/// no continuity correction.
///
/// Bootstrap: `resamples` resamples with replacement of the differences, drawn from exo::makeRng
/// (seed, 0) (the same numbers on every platform); the interval is the (1-level)/2 and
/// (1+level)/2 quantiles (linear interpolation between order statistics) of the resampled means.
#include <cstdint>
#include <vector>

namespace exo {

struct WilcoxonResult {
  int n{0};            ///< non-zero differences used
  double wPlus{0};     ///< rank sum of the positive differences
  double p{1.0};       ///< two-sided p-value (1 when n == 0)
  bool exact{false};   ///< exact distribution (else normal approximation)
};
/// Throws exo::Error when a difference is not finite.
WilcoxonResult wilcoxonSignedRank(const std::vector<double>& differences);

/// Number of subsets of {1..n} whose sum is w, for every w in [0, n(n+1)/2] (the exact null
/// distribution of W+ times 2^n). n <= 60.
std::vector<double> signedRankCounts(int n);

struct Interval {
  double lo{0}, hi{0};
};
/// Percentile-bootstrap interval of the mean. Throws when `x` is empty, a value is not finite,
/// level is not in (0, 1) or resamples < 100.
Interval bootstrapMeanInterval(const std::vector<double>& x, double level = 0.95, int resamples = 10000,
                               std::uint64_t seed = 1);

}  // namespace exo
