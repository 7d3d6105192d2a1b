#pragma once
/// The three tiers of checks of docs/architecture.md "Conventions":
///  - EXO_THROW_UNLESS(cond, fmt, args...): always on; bad API arguments and configuration.
///  - EXO_DEMAND(cond, fmt, args...): always on; internal invariants (a failure is our bug).
///  - EXO_ASSERT(cond): debug builds only (EXOZERO_DEBUG_ASSERTS); hot-path sanity checks.
/// Messages are formatted with libfmt (GCC 12 has no <format>). Only main() catches.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <stdexcept>
#include <string>

namespace exo {

/// A user-facing error: bad input, bad configuration, missing file. what() is one line.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A broken internal invariant: a defect in exozero, not in the user's input.
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace exo

#define EXO_THROW_UNLESS(cond, ...)                              \
  do {                                                           \
    if (!(cond)) throw ::exo::Error(::fmt::format(__VA_ARGS__)); \
  } while (false)

#define EXO_THROW(...) throw ::exo::Error(::fmt::format(__VA_ARGS__))

#define EXO_DEMAND(cond, ...)                                                                   \
  do {                                                                                          \
    if (!(cond))                                                                                \
      throw ::exo::InvariantError(::fmt::format("{}:{}: invariant '{}' failed: {}", __FILE__, \
                                                __LINE__, #cond, ::fmt::format(__VA_ARGS__))); \
  } while (false)

#ifdef EXOZERO_DEBUG_ASSERTS
#define EXO_ASSERT(cond) EXO_DEMAND(cond, "debug assertion")
#else
#define EXO_ASSERT(cond) ((void)0)
#endif
