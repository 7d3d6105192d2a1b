#pragma once
/// Include this instead of <Simbody.h> / <SimTKcommon.h>, before any other Simbody header.
///
/// Debian's Simbody 3.7 headers do not compile as C++20: its index types (MobilizedBodyIndex,
/// SubsystemIndex, ...) compare only against integers, and C++20's reversed-operator rules make
/// `index == index` ambiguous (GCC 12: "ambiguous overload for operator=="). We re-define the
/// three public index-type macros of SimTKcommon/internal/common.h so that each index type also
/// gets an exact `operator==` / `operator!=` on its own type; the class definitions themselves
/// are Simbody's, unchanged. Header-only; no link dependency.
#include <SimTKcommon/internal/common.h>

#undef SimTK_DEFINE_UNIQUE_INDEX_TYPE
#undef SimTK_DEFINE_AND_EXPORT_UNIQUE_INDEX_TYPE
#undef SimTK_DEFINE_UNIQUE_LOCAL_INDEX_TYPE

#define EXOZERO_SIMTK_INDEX_EQUALITY(NAME)                                            \
  inline bool operator==(const NAME& a, const NAME& b) { return int(a) == int(b); } \
  inline bool operator!=(const NAME& a, const NAME& b) { return int(a) != int(b); }

#define SimTK_DEFINE_UNIQUE_INDEX_TYPE(NAME)                \
  SimTK_DEFINE_AND_EXPORT_UNIQUE_LOCAL_INDEX_TYPE(, , , NAME) \
  static const NAME Invalid##NAME;                          \
  EXOZERO_SIMTK_INDEX_EQUALITY(NAME)

#define SimTK_DEFINE_AND_EXPORT_UNIQUE_INDEX_TYPE(EXPORT, NAME)   \
  SimTK_DEFINE_AND_EXPORT_UNIQUE_LOCAL_INDEX_TYPE(EXPORT, , , NAME) \
  static const NAME Invalid##NAME;                                \
  EXOZERO_SIMTK_INDEX_EQUALITY(NAME)

#define SimTK_DEFINE_UNIQUE_LOCAL_INDEX_TYPE(PARENT, NAME)                                    \
  SimTK_DEFINE_AND_EXPORT_UNIQUE_LOCAL_INDEX_TYPE(, PARENT, ::, NAME)                         \
  friend inline bool operator==(const NAME& a, const NAME& b) { return int(a) == int(b); } \
  friend inline bool operator!=(const NAME& a, const NAME& b) { return int(a) != int(b); }

#include <Simbody.h>
