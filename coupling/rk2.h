#pragma once
/// The explicit two-stage Runge-Kutta pairs of the world (Heun: c = 1, b2 = 1/2; explicit
/// midpoint: c = 1/2, b2 = 1), second order, with the embedded first-order (Euler) error
/// estimate h b2 (k2 - k1): one step of two right-hand sides per control period unless the
/// estimate exceeds the accuracy, in which case the period is substepped. One implementation for
/// the Simbody stepper (stepper.cpp) and the recursive engine (plant.h).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/error.h"

namespace exo::coupling {

struct Rk2Scheme {
  double c{0.5}, b2{1.0};  ///< explicit midpoint by default
  double accuracy{1e-3};   ///< relative, per component: |err_i| <= accuracy max(1, |y0_i|, |y1_i|)
  const char* name{"midpoint"};
};

/// Scratch vectors of one integration (any vector type with size() and operator[]).
template <class Vec>
struct Rk2Work {
  Vec y0, y1, k1, k2, ytmp;
};

/// Advances (t, y) to tEnd. `rhs(t, y, ydot)` evaluates the derivative; `limitReached()` says
/// whether the evaluation budget is spent (then y, t stay at the last accepted step and the
/// result is false); `evals` and `steps` count. Throws exo::Error when the step collapses.
template <class Vec, class Rhs, class Limit>
bool rk2Advance(const Rk2Scheme& s, double tEnd, double& t, Vec& y, Rk2Work<Vec>& w, Rhs&& rhs, Limit&& limitReached,
                std::uint64_t& evals, std::uint64_t& steps) {
  double t0 = t;
  if (tEnd - t0 <= 1e-12) return true;
  if (limitReached()) return false;
  const double b1 = 1 - s.b2;
  double h = tEnd - t0;
  w.y0 = y;
  rhs(t0, w.y0, w.k1);
  ++evals;
  const int n = static_cast<int>(w.y0.size());
  for (int attempt = 0;; ++attempt) {
    if (limitReached()) {  // the state where it stopped: the last accepted one
      y = w.y0;
      t = t0;
      return false;
    }
    if (attempt > 100000 || h < 1e-10) EXO_THROW("the {} step size fell below 1e-10 s at t = {:.6f} s", s.name, t0);
    for (int i = 0; i < n; ++i) w.ytmp[i] = w.y0[i] + s.c * h * w.k1[i];
    rhs(t0 + s.c * h, w.ytmp, w.k2);
    ++evals;
    double err = 0;
    for (int i = 0; i < n; ++i) {
      w.y1[i] = w.y0[i] + h * (b1 * w.k1[i] + s.b2 * w.k2[i]);
      const double e = std::abs(h * s.b2 * (w.k2[i] - w.k1[i])) /
                       (s.accuracy * std::max({1.0, std::abs(w.y0[i]), std::abs(w.y1[i])}));
      err = std::max(err, std::isfinite(e) ? e : 1e300);
    }
    if (err > 1) {  // reject: the estimate of a first-order error goes as h^2
      h *= std::max(0.2, 0.9 / std::sqrt(err));
      continue;
    }
    ++steps;
    t0 += h;
    y = w.y1;
    if (tEnd - t0 <= 1e-12) {
      t = tEnd;
      return true;
    }
    // Substepping inside this period: the next step from the accepted state.
    t = t0;
    w.y0 = w.y1;
    rhs(t0, w.y0, w.k1);
    ++evals;
    h = std::min(tEnd - t0, h * std::min(2.0, 0.9 / std::sqrt(std::max(err, 1e-12))));
  }
}

}  // namespace exo::coupling
