#pragma once
// Central finite differences against an analytic gradient, shared by the gradient tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

namespace exo::learning::testing {

/// Relative error of one gradient entry: |a - n| / max(|a|, |n|, floor). The floor (1e-3) turns
/// the check into an absolute one (1e-9) for entries that are (near) zero, where a relative
/// error of rounding noise is meaningless.
inline double gradRelError(double analytic, double numeric, double floor = 1e-3) {
  return std::abs(analytic - numeric) / std::max({std::abs(analytic), std::abs(numeric), floor});
}

/// Checks d f / d x[i] for every i against central differences with step h. Returns the worst
/// relative error; every entry must be below tol.
inline double checkGradient(Eigen::VectorXd& x, const Eigen::VectorXd& analytic,
                            const std::function<double()>& f, double tol = 1e-6,
                            double h = 1e-5, const char* what = "") {
  EXPECT_EQ(x.size(), analytic.size()) << what;
  double worst = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double x0 = x[i];
    x[i] = x0 + h;
    const double fp = f();
    x[i] = x0 - h;
    const double fm = f();
    x[i] = x0;
    const double numeric = (fp - fm) / (2 * h);
    const double e = gradRelError(analytic[i], numeric);
    worst = std::max(worst, e);
    EXPECT_LT(e, tol) << what << " entry " << i << ": analytic " << analytic[i] << " numeric "
                      << numeric;
  }
  std::printf("  [grad check] %-18s %4lld entries, worst relative error %.2e\n", what,
              static_cast<long long>(x.size()), worst);
  return worst;
}

}  // namespace exo::learning::testing
