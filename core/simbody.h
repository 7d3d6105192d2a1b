#pragma once
/// Include this instead of <Simbody.h>. Only targets that link Simbody include it.
///
/// Simbody 3.7's index classes (SimTK_DEFINE_UNIQUE_INDEX_TYPE) compare with each other only
/// through `operator int` and members `operator==(int)`. Under C++20 the reversed-operator
/// candidates make `a == b` between two indices of the same type ambiguous, and Debian's
/// Simbody headers then fail to compile (ContactGeometry.h). An exact-match operator== for
/// those index types, visible in namespace SimTK before the headers, removes the ambiguity
/// without changing any result.
#include <concepts>

namespace SimTK {
template <class T>
  requires requires(const T& t) {
    { t.isValidExtended() } -> std::same_as<bool>;
    static_cast<int>(t);
  }
constexpr bool operator==(const T& a, const T& b) {
  return static_cast<int>(a) == static_cast<int>(b);
}
}  // namespace SimTK

#include <Simbody.h>
