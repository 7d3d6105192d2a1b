#pragma once
// Small continuous-control tasks for the PPO tests. They know nothing of exoskeletons.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "learning/environment.h"

namespace exo::learning::testing {

/// Saves doubles as hex floats (bit-exact).
inline std::string packState(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) s += fmt::format("{:a} ", x);
  return s;
}
inline std::vector<double> unpackState(const std::string& s) {
  std::vector<double> v;
  const char* p = s.c_str();
  char* end = nullptr;
  for (double x = std::strtod(p, &end); end != p; x = std::strtod(p, &end)) {
    v.push_back(x);
    p = end;
  }
  return v;
}

/// A unit point mass in the plane must reach the origin and stay: p'' = a - 0.5 p' (a clipped
/// to [-1, 1]^2), dt = 0.1 s, 50 steps, start p ~ U[-1, 1]^2 at rest. Observation [p, v];
/// reward -|p| - 0.01 |a|^2 per step. The Lyapunov state is p (for the eq. 37 cost test).
class PointMassReach final : public Environment {
 public:
  int observationDim() const override { return 4; }
  int actionDim() const override { return 2; }
  Eigen::VectorXd reset(Rng& rng) override {
    m_p = {sampleUniform(rng, -1, 1), sampleUniform(rng, -1, 1)};
    m_v.setZero();
    m_t = 0;
    return obs();
  }
  StepResult step(const Eigen::VectorXd& action, Rng&) override {
    const Eigen::Vector2d a = action.cwiseMax(-1.0).cwiseMin(1.0);
    const double dt = 0.1;
    m_v += dt * (a - 0.5 * m_v);
    m_p += dt * m_v;
    ++m_t;
    StepResult r;
    r.observation = obs();
    r.reward = -m_p.norm() - 0.01 * a.squaredNorm();
    r.truncated = m_t >= 50;
    r.lyapunovState = m_p;
    return r;
  }
  std::string saveState() const override { return packState({m_p[0], m_p[1], m_v[0], m_v[1], double(m_t)}); }
  void loadState(const std::string& s) override {
    const auto v = unpackState(s);
    m_p = {v.at(0), v.at(1)};
    m_v = {v.at(2), v.at(3)};
    m_t = static_cast<int>(v.at(4));
  }

 private:
  Eigen::VectorXd obs() const {
    Eigen::VectorXd o(4);
    o << m_p, m_v;
    return o;
  }
  Eigen::Vector2d m_p{0, 0}, m_v{0, 0};
  int m_t{0};
};

/// Pendulum swing-up and balance (the classic gym dynamics, m = l = 1, g = 10, dt = 0.05,
/// |theta'| <= 8): theta'' = 15 sin(theta) + 3 u, theta = 0 upright; the torque u in [-6, 6]
/// (through a sigmoid action bound) is enough to swing up in one go. 100 steps from theta ~
/// U(-pi, pi), theta' ~ U(-1, 1). Observation [cos, sin, theta']; reward -(theta^2 + 0.1
/// theta'^2 + 0.001 u^2), theta wrapped to [-pi, pi).
class Pendulum final : public Environment {
 public:
  static constexpr double kMaxTorque = 6.0;
  int observationDim() const override { return 3; }
  int actionDim() const override { return 1; }
  Eigen::VectorXd reset(Rng& rng) override {
    m_th = sampleUniform(rng, -M_PI, M_PI);
    m_thd = sampleUniform(rng, -1, 1);
    m_t = 0;
    return obs();
  }
  StepResult step(const Eigen::VectorXd& action, Rng&) override {
    const double u = std::clamp(action[0], -kMaxTorque, kMaxTorque);
    const double dt = 0.05;
    const double thn = std::remainder(m_th, 2 * M_PI);
    const double cost = thn * thn + 0.1 * m_thd * m_thd + 0.001 * u * u;
    m_thd = std::clamp(m_thd + (15.0 * std::sin(m_th) + 3.0 * u) * dt, -8.0, 8.0);
    m_th += m_thd * dt;
    ++m_t;
    StepResult r;
    r.observation = obs();
    r.reward = -cost;
    r.truncated = m_t >= 100;
    return r;
  }
  std::string saveState() const override { return packState({m_th, m_thd, double(m_t)}); }
  void loadState(const std::string& s) override {
    const auto v = unpackState(s);
    m_th = v.at(0);
    m_thd = v.at(1);
    m_t = static_cast<int>(v.at(2));
  }

 private:
  Eigen::VectorXd obs() const {
    Eigen::VectorXd o(3);
    o << std::cos(m_th), std::sin(m_th), m_thd;
    return o;
  }
  double m_th{0}, m_thd{0};
  int m_t{0};
};

/// Recall a cue: at step 0 the first observation shows c = +-1; afterwards it reads 0. Every
/// step t = 0..7 pays -(a - c)^2. Observation [cue, t / 8]. A memoryless policy cannot know c
/// after step 0, so its best expected return is -7; a policy that sees the window (W >= 8)
/// can reach 0.
class CueRecall final : public Environment {
 public:
  static constexpr int kLength = 8;
  int observationDim() const override { return 2; }
  int actionDim() const override { return 1; }
  Eigen::VectorXd reset(Rng& rng) override {
    m_cue = (rng() & 1) ? 1.0 : -1.0;
    m_t = 0;
    return obs();
  }
  StepResult step(const Eigen::VectorXd& action, Rng&) override {
    const double e = action[0] - m_cue;
    ++m_t;
    StepResult r;
    r.observation = obs();
    r.reward = -std::min(e * e, 4.0);
    r.terminated = m_t >= kLength;
    return r;
  }

 private:
  Eigen::VectorXd obs() const {
    Eigen::VectorXd o(2);
    o << (m_t == 0 ? m_cue : 0.0), static_cast<double>(m_t) / kLength;
    return o;
  }
  double m_cue{1};
  int m_t{0};
};

}  // namespace exo::learning::testing
