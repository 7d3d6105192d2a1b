#pragma once
/// The tuned-defaults data files control/tuned/<controller>.json, compiled in by CMake
/// (control/CMakeLists.txt embeds their text; editing a file re-runs CMake on the next build), so
/// the registry reads its defaults and their provenance from data without opening files at run
/// time. Format: docs/controllers.md "Tuned baselines"; `exozero tune` writes OUT/tuned.json in it.
#include <vector>

namespace exo::control {

struct TunedFile {
  const char* controller;  ///< registry name
  const char* path;        ///< relative to the source tree, for messages
  const char* text;        ///< the file's JSON text
};

/// Every embedded data file (smc, itsmc, aitsmc, passivity).
const std::vector<TunedFile>& tunedFiles();

}  // namespace exo::control
