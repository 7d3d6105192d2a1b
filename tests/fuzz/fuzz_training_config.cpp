// libFuzzer target on the training-configuration loader (scenarios/training.h): the input is
// written to a scratch directory beside a copy of a shipped scenario (s.yaml), then loaded: it
// loads or fails with one line; what loads is strict YAML 1.2.
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "fuzz_common.h"
#include "scenarios/experiments/training.h"

exo::fuzz::Verdict exo::fuzz::checkTrainingConfig(std::string_view input) {
  namespace fs = std::filesystem;
  const std::string text(input);
  // Scenario paths are relative to the configuration: keep them inside the scratch directory.
  if (text.find('/') != std::string::npos || text.find("..") != std::string::npos ||
      text.find('\\') != std::string::npos || text.find("policy") != std::string::npos)
    return skippedInput();
  const fs::path dir = scratchDir();
  static const bool ready = [&] {
    fs::copy_file(fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / "elbow_sinusoid_1hz.yaml", dir / "s.yaml",
                  fs::copy_options::overwrite_existing);
    return true;
  }();
  (void)ready;
  Verdict v = judge([&](bool& loaded) -> std::string {
    writeFileAtomically(dir / "train.yaml", text);
    const scenarios::TrainingConfig c = scenarios::loadTrainingConfig(dir / "train.yaml");
    loaded = true;
    (void)c;
    return "";
  });
  if (v.violation.empty()) v.violation = differential(text, v.loaded);
  return v;
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkTrainingConfig(exo::fuzz::asText(data, size)));
}
#endif
