#pragma once
/// Time functions written as expression strings in t (docs/architecture.md "The run path"), evaluated with
/// muParser. Besides muParser's built-ins (sin, cos, exp, abs, min, max, ...) three helpers:
///   step(x)     = 1 if x >= 0 else 0         (the paper's u(t - t0) is step(t - t0))
///   ramp(x)     = x if x > 0 else 0
///   pulse(x, w) = 1 if 0 <= x < w else 0
#include <memory>
#include <string>

namespace mu {
class Parser;
}

namespace exo::scenarios {

class TimeFunction {
 public:
  /// Parses and checks `expression` (evaluates it once at t = 0); throws exo::Error with
  /// muParser's message and the character position on a bad expression.
  explicit TimeFunction(const std::string& expression);
  ~TimeFunction();
  TimeFunction(TimeFunction&&) noexcept;
  TimeFunction& operator=(TimeFunction&&) noexcept;

  double operator()(double t) const;
  const std::string& expression() const { return m_expression; }

 private:
  std::string m_expression;
  std::unique_ptr<double> m_t;  // muParser keeps a pointer to the variable: stable address
  std::unique_ptr<mu::Parser> m_parser;
};

}  // namespace exo::scenarios
