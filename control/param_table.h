#pragma once
/// Controller parameter tables: every parameter has a key, unit, default, valid range and a
/// line of documentation, so the scenario loader can fill any controller from YAML (and print a
/// reference) without control/ knowing YAML and without the loader knowing each controller.
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace exo::control {

struct FieldSpec {
  std::string key;
  std::string unit;
  std::string doc;
  std::vector<double> defaults;  ///< size 1 (scalar) or 5 (per joint)
  double lo{0.0};
  double hi{0.0};
};

/// Values by key; scalars are vectors of size 1. Missing keys take their defaults.
using ParamValues = std::map<std::string, std::vector<double>>;

/// Binds a FieldSpec to a member of a parameter struct P (double or ExoVector).
template <class P>
struct FieldBinding {
  FieldSpec spec;
  bool perJoint{false};
  std::function<void(P&, const std::vector<double>&)> assign;  ///< v has 1 or one per joint
};

template <class P>
FieldBinding<P> field(std::string key, std::string unit, double lo, double hi, double P::*member,
                      std::string doc, const P& defaults = P{}) {
  return {FieldSpec{std::move(key), std::move(unit), std::move(doc), {defaults.*member}, lo, hi},
          false, [member](P& p, const std::vector<double>& v) { p.*member = v[0]; }};
}

template <class P>
FieldBinding<P> field(std::string key, std::string unit, double lo, double hi, ExoVector P::*member,
                      std::string doc, const P& defaults = P{}) {
  const ExoVector& d = defaults.*member;
  return {FieldSpec{std::move(key), std::move(unit), std::move(doc), {d[0], d[1], d[2], d[3], d[4]},
                    lo, hi},
          true, [member](P& p, const std::vector<double>& v) {
            ExoVector& x = p.*member;
            if (v.size() == 1) {  // every joint, the size kept
              x.setConstant(v[0]);
              return;
            }
            x.resize(static_cast<Eigen::Index>(v.size()));
            for (std::size_t i = 0; i < v.size(); ++i) x[static_cast<Eigen::Index>(i)] = v[i];
          }};
}

/// Fills P from values: unknown keys, wrong sizes and out-of-range values throw exo::Error
/// naming `context` (e.g. "controller itsmc") and the key. A per-joint field also accepts one
/// number for all joints.
template <class P>
P bindParams(const std::vector<FieldBinding<P>>& table, const ParamValues& values,
             const std::string& context) {
  P p{};
  for (const auto& [key, v] : values) {
    const FieldBinding<P>* b = nullptr;
    for (const auto& f : table)
      if (f.spec.key == key) b = &f;
    if (!b) {
      std::vector<std::string> keys;
      for (const auto& f : table) keys.push_back(f.spec.key);
      EXO_THROW("{}: unknown parameter '{}'; expected one of: {}", context, key,
                fmt::join(keys, ", "));
    }
    const bool vec = b->perJoint;
    EXO_THROW_UNLESS(v.size() == 1 || (vec && v.size() >= 1 && v.size() <= static_cast<std::size_t>(kMaxExoJoints)),
                     "{}: parameter '{}' expects {}, got {} values", context, key,
                     vec ? "1 number or one per exo joint" : "one number", v.size());
    for (double x : v)
      EXO_THROW_UNLESS(std::isfinite(x) && x >= b->spec.lo && x <= b->spec.hi,
                       "{}: parameter '{}' must be in [{}, {}] {}, got {}", context, key,
                       b->spec.lo, b->spec.hi, b->spec.unit, x);
    b->assign(p, v);
  }
  return p;
}

template <class P>
std::vector<FieldSpec> specsOf(const std::vector<FieldBinding<P>>& table) {
  std::vector<FieldSpec> out;
  for (const auto& f : table) out.push_back(f.spec);
  return out;
}

}  // namespace exo::control
