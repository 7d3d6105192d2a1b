// libFuzzer target on the exo parameter-file loader (exo_model/exo_params_io.h): any input loads
// (and then passes validate()) or fails with one line; what loads is strict YAML 1.2.
#include <string>

#include "core/yaml_reader.h"
#include "exo_model/exo_params_io.h"
#include "fuzz_common.h"

exo::fuzz::Verdict exo::fuzz::checkExoParams(std::string_view input) {
  const std::string text(input);
  if (text.find("mesh") != std::string::npos) return skippedInput();  // mesh keys read files: fuzz_mesh_import
  Verdict v = judge([&](bool& loaded) -> std::string {
    const ExoParams p = exoParamsFromYaml(YamlView::loadString(text, "fuzz.yaml"));
    loaded = true;
    try {
      validate(p);  // what the loader returns is valid (it must not throw here)
    } catch (const Error& e) {
      return std::string("loaded parameters fail validate(): ") + e.what();
    }
    return "";
  });
  if (v.violation.empty()) v.violation = differential(text, v.loaded);
  return v;
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkExoParams(exo::fuzz::asText(data, size)));
}
#endif
