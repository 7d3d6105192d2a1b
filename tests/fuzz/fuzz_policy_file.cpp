// libFuzzer target on the policy-file reader (learning/policy.h, learning/keyvalue_file.h): any
// input reads or fails with one line. Inputs whose first byte is even get their checksum line
// recomputed, so the fuzzer reaches the parser behind it; what reads writes back to the same
// key/value content (a bit-exact round trip).
#include <string>

#include "core/error.h"
#include "fuzz_common.h"
#include "learning/keyvalue_file.h"
#include "learning/policy.h"

exo::fuzz::Verdict exo::fuzz::checkPolicyFile(std::string_view input) {
  using namespace exo::learning;
  std::string text(input);
  if (!text.empty() && static_cast<unsigned char>(text[0]) % 2 == 0) {
    const auto last = text.rfind("\nchecksum ");
    if (last != std::string::npos) text.resize(last + 1);
    if (!text.empty() && text.back() != '\n') text += '\n';
    text += fmt::format("checksum fnv1a64 {:016x}\n", fnv1a64(text));
  }
  return judge([&](bool& loaded) -> std::string {
    const KeyValueFile f = KeyValueFile::parse(text, "fuzz.policy", kPolicyFileMagic, kPolicyFileVersion);
    const Policy p = Policy::readFrom(f);
    loaded = true;
    KeyValueFile out(kPolicyFileMagic, kPolicyFileVersion);
    p.writeTo(out);
    const Policy again = Policy::readFrom(KeyValueFile::parse(out.serialize(), "again.policy", kPolicyFileMagic,
                                                              kPolicyFileVersion));
    KeyValueFile out2(kPolicyFileMagic, kPolicyFileVersion);
    again.writeTo(out2);
    if (out2.serialize() != out.serialize()) return "policy round trip differs";
    return "";
  });
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkPolicyFile(exo::fuzz::asText(data, size)));
}
#endif
