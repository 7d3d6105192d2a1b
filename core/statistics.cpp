#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/rng.h"

namespace exo {

std::vector<double> signedRankCounts(int n) {
  EXO_THROW_UNLESS(n >= 0 && n <= 60, "signedRankCounts: n = {} outside [0, 60]", n);
  const int maxSum = n * (n + 1) / 2;
  std::vector<double> c(static_cast<std::size_t>(maxSum) + 1, 0.0);
  c[0] = 1.0;
  for (int r = 1; r <= n; ++r)  // add rank r to the subsets: c'(w) = c(w) + c(w - r)
    for (int w = r * (r + 1) / 2; w >= r; --w) c[static_cast<std::size_t>(w)] += c[static_cast<std::size_t>(w - r)];
  return c;
}

WilcoxonResult wilcoxonSignedRank(const std::vector<double>& d) {
  std::vector<double> nz;
  for (double x : d) {
    EXO_THROW_UNLESS(std::isfinite(x), "wilcoxonSignedRank: a difference is not finite");
    if (x != 0.0) nz.push_back(x);
  }
  WilcoxonResult r;
  r.n = static_cast<int>(nz.size());
  if (r.n == 0) return r;
  std::vector<std::size_t> idx(nz.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return std::abs(nz[a]) < std::abs(nz[b]); });
  std::vector<double> rank(nz.size());
  double tieTerm = 0;  // sum over tie groups of t^3 - t
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && std::abs(nz[idx[j + 1]]) == std::abs(nz[idx[i]])) ++j;
    const double avg = 0.5 * static_cast<double>(i + j) + 1.0;  // ranks i+1 .. j+1
    for (std::size_t k = i; k <= j; ++k) rank[idx[k]] = avg;
    const auto t = static_cast<double>(j - i + 1);
    tieTerm += t * t * t - t;
    i = j + 1;
  }
  for (std::size_t i = 0; i < nz.size(); ++i)
    if (nz[i] > 0) r.wPlus += rank[i];
  const double n = r.n;
  if (tieTerm == 0 && r.n <= 50) {
    const std::vector<double> c = signedRankCounts(r.n);
    const auto w = static_cast<std::size_t>(std::lround(r.wPlus));
    double below = 0, above = 0;  // P(W+ <= w), P(W+ >= w), times 2^n
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (k <= w) below += c[k];
      if (k >= w) above += c[k];
    }
    r.p = std::min(1.0, 2.0 * std::min(below, above) / std::ldexp(1.0, r.n));
    r.exact = true;
  } else {
    const double mean = n * (n + 1) / 4;
    const double var = n * (n + 1) * (2 * n + 1) / 24 - tieTerm / 48;
    const double z = var > 0 ? (r.wPlus - mean) / std::sqrt(var) : 0.0;
    r.p = std::min(1.0, std::erfc(std::abs(z) / std::sqrt(2.0)));
  }
  return r;
}

Interval bootstrapMeanInterval(const std::vector<double>& x, double level, int resamples, std::uint64_t seed) {
  EXO_THROW_UNLESS(!x.empty(), "bootstrapMeanInterval: no values");
  EXO_THROW_UNLESS(level > 0 && level < 1, "bootstrapMeanInterval: level {} outside (0, 1)", level);
  EXO_THROW_UNLESS(resamples >= 100, "bootstrapMeanInterval: {} resamples (at least 100)", resamples);
  for (double v : x) EXO_THROW_UNLESS(std::isfinite(v), "bootstrapMeanInterval: a value is not finite");
  Rng rng = makeRng(seed, 0);
  const std::uint64_t n = x.size();
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double s = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      // Index uniform in [0, n) from the top 32 bits (Lemire's multiply; n is small).
      const std::uint64_t k = ((rng() >> 32) * n) >> 32;
      s += x[k];
    }
    m = s / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(means.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, means.size() - 1);
    return means[lo] + (pos - static_cast<double>(lo)) * (means[hi] - means[lo]);
  };
  return {quantile(0.5 * (1 - level)), quantile(0.5 * (1 + level))};
}

}  // namespace exo
