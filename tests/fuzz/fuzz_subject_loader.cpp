// libFuzzer target on the subject-file loader (human_model/subject_io.h): any input loads or
// fails with one line; what loads writes back (toYaml) to a file that loads to the same subject;
// and what loads is strict YAML 1.2 (fuzz_common.h).
#include <string>

#include "core/yaml_reader.h"
#include "fuzz_common.h"
#include "human_model/subject_io.h"

exo::fuzz::Verdict exo::fuzz::checkSubjectLoader(std::string_view input) {
  const std::string text(input);
  if (text.find("mesh") != std::string::npos) return skippedInput();  // mesh keys read files: fuzz_mesh_import
  Verdict v = judge([&](bool& loaded) -> std::string {
    const human::HumanParams p = human::subjectFromYaml(YamlView::loadString(text, "fuzz.yaml"));
    loaded = true;
    const std::string written = human::toYaml(p);
    const human::HumanParams again = human::subjectFromYaml(YamlView::loadString(written, "written.yaml"));
    if (!(again == p)) return "round trip differs:\n" + written + "\n" + human::toYaml(again);
    return "";
  });
  if (v.violation.empty()) v.violation = differential(text, v.loaded);
  return v;
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkSubjectLoader(exo::fuzz::asText(data, size)));
}
#endif
