// The world's two-stage Runge-Kutta pairs (coupling/rk2.h) on y' = lambda y, component by
// component, where the stages, the embedded error estimate and so the whole sequence of
// rejected and accepted steps have closed forms: k1 = lambda y0, k2 = lambda y0 (1 + c lambda h),
// y1 = y0 (1 + lambda h + b2 c lambda^2 h^2), err_i = |b2 c lambda_i^2 h^2 y0_i| / (acc max(1, |y0_i|, |y1_i|)).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "coupling/rk2.h"

namespace exo::coupling {
namespace {

using Vec = Eigen::VectorXd;

struct Outcome {
  Vec y;
  std::uint64_t evals{0}, steps{0}, rejections{0};
};

/// The documented step-size law (rk2.h) applied to the closed-form stages: start with the whole
/// interval; on err > 1 shrink by max(0.2, 0.9 / sqrt(err)); after an accepted step grow by
/// min(2, 0.9 / sqrt(err)), never past the interval's end.
Outcome closedForm(const Rk2Scheme& s, const Vec& lambda, double tEnd, Vec y) {
  Outcome o;
  double t = 0, h = tEnd;
  ++o.evals;  // k1 at the start
  for (;;) {
    Vec y1(y.size());
    double err = 0;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double lh = lambda[i] * h;
      y1[i] = y[i] * (1 + lh + s.b2 * s.c * lh * lh);
      const double e = std::abs(s.b2 * s.c * lh * lh * y[i]) / (s.accuracy * std::max({1.0, std::abs(y[i]), std::abs(y1[i])}));
      err = std::max(err, e);
    }
    ++o.evals;  // k2
    if (err > 1) {
      ++o.rejections;
      h *= std::max(0.2, 0.9 / std::sqrt(err));
      continue;
    }
    ++o.steps;
    t += h;
    y = y1;
    if (tEnd - t <= 1e-12) break;
    ++o.evals;  // k1 at the accepted state
    h = std::min(tEnd - t, h * std::min(2.0, 0.9 / std::sqrt(std::max(err, 1e-12))));
  }
  o.y = y;
  return o;
}

Outcome advance(const Rk2Scheme& s, const Vec& lambda, double tEnd, const Vec& y0) {
  Outcome o;
  o.y = y0;
  Rk2Work<Vec> w;  // sized like the engines' fixed-size scratch
  w.y0 = w.y1 = w.k1 = w.k2 = w.ytmp = Vec::Zero(y0.size());
  double t = 0;
  const auto rhs = [&](double, const Vec& y, Vec& ydot) { ydot = lambda.cwiseProduct(y); };
  EXPECT_TRUE(rk2Advance(s, tEnd, t, o.y, w, rhs, [] { return false; }, o.evals, o.steps));
  EXPECT_DOUBLE_EQ(t, tEnd);
  return o;
}

TEST(Rk2, RejectedAndAcceptedStepsFollowTheDocumentedLawOnALinearOde) {
  // Heun and explicit midpoint over accuracies from loose (one step per period) to tight (tens
  // of substeps), stiff and mild rates, growing and decaying components.
  Vec lambda(3), y0(3);
  lambda << -80.0, 3.0, -0.5;
  y0 << 1.5, -0.2, 4.0;
  int withRejections = 0, withSeveralSteps = 0;
  for (const Rk2Scheme base : {Rk2Scheme{1.0, 0.5, 1e-3, "heun"}, Rk2Scheme{0.5, 1.0, 1e-3, "midpoint"}}) {
    for (double accuracy : {1.0, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5}) {
      for (double tEnd : {1e-3, 1e-2, 0.05}) {
        Rk2Scheme s = base;
        s.accuracy = accuracy;
        const Outcome ref = closedForm(s, lambda, tEnd, y0), got = advance(s, lambda, tEnd, y0);
        EXPECT_EQ(got.steps, ref.steps) << s.name << " accuracy " << accuracy << " tEnd " << tEnd;
        EXPECT_EQ(got.evals, ref.evals) << s.name << " accuracy " << accuracy << " tEnd " << tEnd;
        // The same operations in another order: round-off only (measured <= 4e-16 relative).
        EXPECT_LT((got.y - ref.y).cwiseAbs().maxCoeff() / ref.y.cwiseAbs().maxCoeff(), 1e-13) << s.name;
        withRejections += ref.rejections > 0;
        withSeveralSteps += ref.steps > 2;
      }
    }
  }
  // The grid reaches both branches of the law, many times.
  EXPECT_GE(withRejections, 12);
  EXPECT_GE(withSeveralSteps, 12);
}

TEST(Rk2, GlobalErrorFallsAsTheAccuracyTightens) {
  // Against the exact solution y0 exp(lambda t): the estimate controls a first-order local error,
  // so a tenfold tighter accuracy must cut the global error (measured: by 3-10x per decade).
  Vec lambda(2), y0(2);
  lambda << -20.0, 2.0;
  y0 << 1.0, 1.0;
  const double tEnd = 0.2;
  Vec exact(2);
  for (int i = 0; i < 2; ++i) exact[i] = y0[i] * std::exp(lambda[i] * tEnd);
  for (const Rk2Scheme base : {Rk2Scheme{1.0, 0.5, 1e-3, "heun"}, Rk2Scheme{0.5, 1.0, 1e-3, "midpoint"}}) {
    double previous = 1e300;
    for (double accuracy : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      Rk2Scheme s = base;
      s.accuracy = accuracy;
      const double e = (advance(s, lambda, tEnd, y0).y - exact).cwiseAbs().maxCoeff();
      EXPECT_LT(e, 0.5 * previous) << s.name << " accuracy " << accuracy;
      EXPECT_LT(e, 50 * accuracy) << s.name << " accuracy " << accuracy;
      previous = e;
    }
  }
}

TEST(Rk2, EachStageSeesItsOwnTime) {
  // y' = a + b t: both pairs are exact for a derivative linear in time, provided the second
  // stage is evaluated at t0 + c h: y(t1) = y(t0) + a h + b (t1^2 - t0^2) / 2.
  for (const Rk2Scheme base : {Rk2Scheme{1.0, 0.5, 1e-3, "heun"}, Rk2Scheme{0.5, 1.0, 1e-3, "midpoint"}}) {
    for (double t0 : {0.0, 0.37, 2.5}) {
      for (double h : {1e-3, 0.05, 0.4}) {
        Rk2Scheme s = base;
        s.accuracy = 1e6;  // one step: the error estimate is not what this checks
        Vec y(2);
        y << 1.0, -3.0;
        Rk2Work<Vec> w;
        w.y0 = w.y1 = w.k1 = w.k2 = w.ytmp = Vec::Zero(2);
        const auto rhs = [](double t, const Vec&, Vec& ydot) {
          ydot.resize(2);
          ydot << 2.0 + 3.0 * t, -1.0 + 0.5 * t;
        };
        double t = t0;
        std::uint64_t evals = 0, steps = 0;
        ASSERT_TRUE(rk2Advance(s, t0 + h, t, y, w, rhs, [] { return false; }, evals, steps));
        const double t1 = t0 + h, q = 0.5 * (t1 * t1 - t0 * t0);
        EXPECT_NEAR(y[0], 1.0 + 2.0 * h + 3.0 * q, 1e-14) << s.name << " t0 " << t0 << " h " << h;
        EXPECT_NEAR(y[1], -3.0 - 1.0 * h + 0.5 * q, 1e-14) << s.name << " t0 " << t0 << " h " << h;
        EXPECT_EQ(steps, 1u);
      }
    }
  }
}

}  // namespace
}  // namespace exo::coupling
