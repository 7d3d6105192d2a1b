// libFuzzer target on the scenario loader: any input either loads or fails with exo::Error (one
// line), never crashes, hangs or throws anything else; what loads survives the round trip (its
// resolved form loads again to the same resolved form); and what loads is strict YAML 1.2 (the
// differential check of fuzz_common.h). Build and run: tests/fuzz/README.md.
#include <string>

#include "fuzz_common.h"
#include "scenarios/format/scenario.h"

exo::fuzz::Verdict exo::fuzz::checkScenarioLoader(std::string_view input) {
  const std::string text(input);
  // Subject and policy files are real files: keep the fuzzer away from reading arbitrary paths.
  if (text.find("file") != std::string::npos || text.find("policy:") != std::string::npos) return skippedInput();
  Verdict v = judge([&](bool& loaded) -> std::string {
    const scenarios::Scenario s = scenarios::loadScenarioString(text, "fuzz.yaml");
    loaded = true;
    const nlohmann::json resolved = scenarios::toJson(s);
    const nlohmann::json again = scenarios::toJson(scenarios::loadScenarioString(resolved.dump(), "resolved.json"));
    if (again != resolved) return "round trip differs:\n" + resolved.dump() + "\n" + again.dump();
    return "";
  });
  if (v.violation.empty()) v.violation = differential(text, v.loaded);
  return v;
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkScenarioLoader(exo::fuzz::asText(data, size)));
}
#endif
