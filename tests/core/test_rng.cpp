#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"

TEST(Rng, SameSeedAndStreamGiveSameNumbersOtherStreamsDiffer) {
  auto a = exo::makeRng(42, 3), b = exo::makeRng(42, 3), c = exo::makeRng(42, 4);
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    EXPECT_EQ(x, b());
    EXPECT_NE(x, c());
  }
}

TEST(Rng, NormalSamplesHaveUnitMomentsWithinSamplingError) {
  auto rng = exo::makeRng(1);
  const int n = 200000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = exo::sampleNormal(rng);
    s += x;
    s2 += x * x;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032; allow 5 sigma.
  EXPECT_NEAR(mean, 0.0, 0.011);
  EXPECT_NEAR(var, 1.0, 0.016);
}
