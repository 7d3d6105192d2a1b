#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "core/statistics.h"

namespace {

/// P(W+ <= w) * 2^n by enumerating all 2^n sign patterns of the ranks 1..n (independent of the
/// dynamic programme).
double bruteCountAtMost(int n, double w) {
  double count = 0;
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    double s = 0;
    for (int r = 1; r <= n; ++r)
      if (mask & (1u << (r - 1))) s += r;
    count += s <= w;
  }
  return count;
}

}  // namespace

TEST(SignedRankCounts, MatchEnumerationOfAllSignPatterns) {
  for (int n = 0; n <= 12; ++n) {
    const std::vector<double> c = exo::signedRankCounts(n);
    ASSERT_EQ(c.size(), static_cast<std::size_t>(n * (n + 1) / 2 + 1));
    double cum = 0;
    for (std::size_t w = 0; w < c.size(); ++w) {
      cum += c[w];
      EXPECT_EQ(cum, bruteCountAtMost(n, static_cast<double>(w))) << "n " << n << " w " << w;
    }
    EXPECT_EQ(cum, std::ldexp(1.0, n));
  }
}

TEST(Wilcoxon, DarwinsPlantsMatchThePublishedExactPValue) {
  // Darwin's Zea mays height differences (Fisher 1935), the example of scipy.stats.wilcoxon's
  // documentation: two-sided exact p = 0.041259765625 (statistic min(W+, W-) = 24).
  const std::vector<double> d = {6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75};
  const exo::WilcoxonResult r = exo::wilcoxonSignedRank(d);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.n, 15);
  EXPECT_EQ(r.wPlus, 120 - 24);
  EXPECT_NEAR(r.p, 0.041259765625, 1e-15);
  EXPECT_NEAR(r.p, 2 * bruteCountAtMost(15, 24) / 32768.0, 1e-15);
  // Flipping every sign swaps W+ and W-: the same two-sided p.
  std::vector<double> m = d;
  for (double& x : m) x = -x;
  EXPECT_NEAR(exo::wilcoxonSignedRank(m).p, r.p, 1e-15);
}

TEST(Wilcoxon, AllOneSignAndZerosAndEmpty) {
  // Ten positive differences: only 1 of the 1024 patterns is as extreme on each side.
  std::vector<double> d;
  for (int i = 1; i <= 10; ++i) d.push_back(0.1 * i);
  EXPECT_NEAR(exo::wilcoxonSignedRank(d).p, 2.0 / 1024.0, 1e-15);
  d.push_back(0.0);  // zeros are dropped
  d.push_back(0.0);
  EXPECT_EQ(exo::wilcoxonSignedRank(d).n, 10);
  EXPECT_NEAR(exo::wilcoxonSignedRank(d).p, 2.0 / 1024.0, 1e-15);
  EXPECT_EQ(exo::wilcoxonSignedRank({0.0, 0.0}).p, 1.0);
  EXPECT_EQ(exo::wilcoxonSignedRank({}).p, 1.0);
  EXPECT_THROW(exo::wilcoxonSignedRank({1.0, NAN}), exo::Error);
}

TEST(Wilcoxon, TiedNormalApproximationAgreesWithASignFlipPermutationTest) {
  // 30 differences on a coarse grid (many ties): the normal approximation with the tie
  // correction against 200k random sign flips of the same ranks (Monte Carlo standard error of
  // p ~ 0.001); the approximation's own error at n = 30 is a few thousandths.
  auto rng = exo::makeRng(5);
  std::vector<double> d;
  for (int i = 0; i < 30; ++i) d.push_back(std::round(4 * (exo::sampleNormal(rng) + 0.45)) / 4);
  const exo::WilcoxonResult r = exo::wilcoxonSignedRank(d);
  ASSERT_FALSE(r.exact);
  // Average ranks of |d| by counting (independent of the sort in the implementation).
  std::vector<double> nz;
  for (double x : d)
    if (x != 0) nz.push_back(x);
  std::vector<double> rank(nz.size());
  for (std::size_t i = 0; i < nz.size(); ++i) {
    double less = 0, equal = 0;
    for (double y : nz) {
      less += std::abs(y) < std::abs(nz[i]);
      equal += std::abs(y) == std::abs(nz[i]);
    }
    rank[i] = less + (equal + 1) / 2;
  }
  double wObs = 0, total = 0;
  for (std::size_t i = 0; i < nz.size(); ++i) {
    total += rank[i];
    if (nz[i] > 0) wObs += rank[i];
  }
  EXPECT_DOUBLE_EQ(r.wPlus, wObs);
  const double dev = std::abs(wObs - total / 2);
  const int draws = 200000;
  int extreme = 0;
  for (int k = 0; k < draws; ++k) {
    double w = 0;
    for (double rk : rank)
      if (rng() >> 63) w += rk;
    extreme += std::abs(w - total / 2) >= dev - 1e-9;
  }
  const double pPerm = static_cast<double>(extreme) / draws;
  EXPECT_GT(r.p, 1e-4);  // the sample is not degenerate
  EXPECT_LT(r.p, 0.5);
  EXPECT_NEAR(r.p, pPerm, 0.01) << "approximation " << r.p << " permutation " << pPerm;
}

TEST(Bootstrap, IntervalOfNormalSampleMatchesTheTInterval) {
  // n = 40 normal values: the percentile interval of the mean is close to mean -+ 1.96 s/sqrt(n)
  // (the bootstrap uses the plug-in sd, s sqrt((n-1)/n)); within 10 % of the half-width.
  auto rng = exo::makeRng(11);
  std::vector<double> x;
  for (int i = 0; i < 40; ++i) x.push_back(2.0 + 0.5 * exo::sampleNormal(rng));
  double mean = 0;
  for (double v : x) mean += v / 40;
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double half = 1.959964 * std::sqrt(ss / 40) / std::sqrt(40.0);
  const exo::Interval ci = exo::bootstrapMeanInterval(x, 0.95, 20000, 3);
  EXPECT_NEAR(ci.lo, mean - half, 0.1 * half);
  EXPECT_NEAR(ci.hi, mean + half, 0.1 * half);
  EXPECT_LT(ci.lo, mean);
  EXPECT_GT(ci.hi, mean);
  // Deterministic for a seed; another seed moves it by Monte Carlo error only.
  const exo::Interval again = exo::bootstrapMeanInterval(x, 0.95, 20000, 3);
  EXPECT_EQ(ci.lo, again.lo);
  EXPECT_EQ(ci.hi, again.hi);
  const exo::Interval other = exo::bootstrapMeanInterval(x, 0.95, 20000, 4);
  EXPECT_NE(ci.lo, other.lo);
  EXPECT_NEAR(ci.lo, other.lo, 0.05 * half);
  // A narrower level gives a narrower interval inside it.
  const exo::Interval ci50 = exo::bootstrapMeanInterval(x, 0.5, 20000, 3);
  EXPECT_GT(ci50.lo, ci.lo);
  EXPECT_LT(ci50.hi, ci.hi);
}

TEST(Bootstrap, DegenerateAndBadInput) {
  const exo::Interval c = exo::bootstrapMeanInterval({1.5, 1.5, 1.5}, 0.95, 1000);
  EXPECT_EQ(c.lo, 1.5);
  EXPECT_EQ(c.hi, 1.5);
  EXPECT_THROW(exo::bootstrapMeanInterval({}, 0.95, 1000), exo::Error);
  EXPECT_THROW(exo::bootstrapMeanInterval({1.0, INFINITY}, 0.95, 1000), exo::Error);
  EXPECT_THROW(exo::bootstrapMeanInterval({1.0}, 1.0, 1000), exo::Error);
  EXPECT_THROW(exo::bootstrapMeanInterval({1.0}, 0.95, 10), exo::Error);
}
