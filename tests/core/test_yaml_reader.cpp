#include <gtest/gtest.h>

#include "core/yaml_reader.h"
#include "core/yaml_strict.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <vector>

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const exo::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(YamlView, ReadsNumbersVectorsAndDefaults) {
  auto doc = exo::YamlView::loadString("a: 1.5\nv: [1, 2, 3]\nflag: true\n", "mem.yaml");
  double a = 0, b = 7;
  exo::Vector3 v = exo::Vector3::Zero();
  bool flag = false;
  doc.read("a", a, 0, 10);
  doc.read("b", b, 0, 10);
  doc.read("v", v);
  doc.read("flag", flag);
  EXPECT_EQ(a, 1.5);
  EXPECT_EQ(b, 7);  // absent key keeps the default
  EXPECT_EQ(v, exo::Vector3(1, 2, 3));
  EXPECT_TRUE(flag);
}

TEST(YamlView, OutOfRangeNamesFileLineAndKey) {
  auto doc = exo::YamlView::loadString("exo:\n  links:\n    - mass: -1\n", "exo.yaml");
  const std::string msg = errorOf([&] { doc.at("exo").at("links").at(0).at("mass").asDouble(0, 100, "kg"); });
  EXPECT_NE(msg.find("exo.yaml:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("exo.links[0].mass"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0, 100] kg"), std::string::npos) << msg;
}

TEST(YamlView, UnknownKeyAndMissingKeyAndBadNumberAreOneLine) {
  auto doc = exo::YamlView::loadString("stifness: 3\nx: 1.0abc\n", "s.yaml");
  std::string msg = errorOf([&] { doc.requireKnownKeys({"stiffness", "x"}); });
  EXPECT_NE(msg.find("s.yaml:1:1: key 'stifness': unknown key"), std::string::npos) << msg;
  msg = errorOf([&] { doc.at("damping"); });
  EXPECT_NE(msg.find("missing required key 'damping'"), std::string::npos) << msg;
  msg = errorOf([&] { doc.at("x").asDouble(); });
  EXPECT_NE(msg.find("expected a finite number, got '1.0abc'"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(YamlView, SyntaxErrorNamesLineAndColumn) {
  const std::string msg = errorOf([] { exo::YamlView::loadString("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

// Issue 17: yaml-cpp 0.7 accepts each of these documents (checked by hand with YAML::LoadAll when
// this test was written) although YAML 1.2 makes them invalid, and reads them with values the
// author did not write. The checked reader refuses each with FILE:LINE:COL at the offending
// construct (for a repeat, at the repeat). The line:col in each case is counted by hand.
namespace {

struct Leniency {
  const char* name;
  std::string text;
  const char* where;   // "mem.yaml:L:C:"
  const char* phrase;  // part of the message
};

std::vector<Leniency> leniencies() {
  return {
      // yaml-cpp keeps both entries; node["a"] silently returns the first.
      {"duplicate key", "a: 1\nb: 2\na: 3\n", "mem.yaml:3:1: key 'a'", "duplicate key (first at line 1 column 1)"},
      {"duplicate nested key", "a:\n  b: 1\n  b: 2\n", "mem.yaml:3:3: key 'a.b'", "duplicate key"},
      {"duplicate key, quoted", "a: 1\n\"a\": 2\n", "mem.yaml:2:1: key 'a'", "duplicate key"},
      {"duplicate key in flow map", "x: {a: 1, a: 2}\n", "mem.yaml:1:11: key 'x.a'", "duplicate key"},
      {"duplicate key via explicit key", "? a\n: 1\na: 2\n", "mem.yaml:3:1: key 'a'", "duplicate key"},
      // YAML::Load reads the first document and drops the rest.
      {"second document", "a: 1\n---\na: 2\n", "mem.yaml:2:1:", "a second YAML document"},
      {"bare document after ...", "a: 1\n...\nb: 2\n", "mem.yaml:3:1:", "YAML syntax error"},
      {"map after a top-level list", "- 1\na: 2\n", "mem.yaml:2:1:", "YAML syntax error"},
      // A last line without ':' becomes a key with a null value.
      {"bare key line", "x: 1\ny\n", "mem.yaml:2:1:", "could not find expected ':'"},
      {"bare key line, nested", "x:\n  a: 1\n  b\n", "mem.yaml:3:3:", "could not find expected ':'"},
      // Empty flow entries become nulls.
      {"empty flow entry", "a: [1,,2]\n", "mem.yaml:1:7:", "YAML syntax error"},
      {"leading empty flow entry", "a: {, b: 1}\n", "mem.yaml:1:5:", "YAML syntax error"},
      // Control characters are dropped from the value ("x\x07y" reads "xy").
      {"control character", "a: x\x07y\n", "mem.yaml:1:5:", "U+0007 is not allowed"},
      {"DEL", "a: x\x7fy\n", "mem.yaml:1:5:", "U+007F is not allowed"},
      {"C1 control", "a: x\xc2\x80y\n", "mem.yaml:1:5:", "U+0080 is not allowed"},
      {"non-character U+FFFE", "a: x\xef\xbf\xbey\n", "mem.yaml:1:5:", "U+FFFE is not allowed"},
      {"BOM inside the text", "a: 1\n\xef\xbb\xbf" "b: 2\n", "mem.yaml:2:1:", "byte order mark"},
      // An alias inside the node it names: yaml-cpp builds a cyclic tree (endless recursion).
      {"alias cycle", "a: &x [1, *x]\n", "mem.yaml:1:11: key 'a[1]'", "a cycle"},
      // Tags are kept but ignored: "!!int 1.5" reads 1.5, undefined handles are accepted.
      {"explicit tag", "a: !!int 1.5\n", "mem.yaml:1:4: key 'a'", "explicit tag '!!int'"},
      {"undefined tag handle", "a: !e!x 1\n", "mem.yaml:1:4:", "undefined tag handle"},
      // '#' without whitespace before it starts no comment in YAML 1.2; yaml-cpp treats it as one.
      {"comment after a quoted value", "a: \"x\"#c\n", "mem.yaml:1:7:", "a comment needs whitespace"},
      {"comment after a flow end", "a: [1, 2]#c\n", "mem.yaml:1:10:", "a comment needs whitespace"},
      {"comment after a comma", "a: [1,#c\n  2]\n", "mem.yaml:1:7:", "a comment needs whitespace"},
      {"comment after a block scalar indicator", "a: |#c\n  y\n", "mem.yaml:1:5:", "block scalar indicator"},
      // Continuation lines must be indented past their block (YAML 1.2 s-flow-line-prefix).
      {"flow continuation at column 1", "a: [1,\n2]\n", "mem.yaml:2:1:", "must be indented past column 1"},
      {"quoted continuation under-indented", "x:\n  a: \"1\n 2\"\n", "mem.yaml:3:2:", "must be indented past column 3"},
      {"anchor on its own line before a list", "seq:\n&a\n- 1\n", "mem.yaml:2:1:", "YAML syntax error"},
      // Found by the fuzzers' differential mode: yaml-cpp 0.7's YAML::LoadAll never returns on
      // this text (YAML::Load reads an empty document); refused before yaml-cpp sees it.
      {"NUL after a comma (yaml-cpp hangs)", std::string(",\0\0pa", 5), "mem.yaml:1:2:", "U+0000 is not allowed"},
      // Found by the differential check: yaml-cpp decodes the escapes \_ (U+00A0) and \N (U+0085)
      // to one Latin-1 byte instead of UTF-8 (libyaml: C2 A0, C2 85), so the value differs.
      {"escape \\_", "a: \"x\\_y\"\n", "mem.yaml:1:4: key 'a'", "read this node differently"},
      {"escape \\N", "a: \"x\\Ny\"\n", "mem.yaml:1:4: key 'a'", "read this node differently"},
  };
}

}  // namespace

TEST(YamlStrict, EveryYamlCppLeniencyIsAOneLineErrorAtTheConstruct) {
  for (const auto& c : leniencies()) {
    const std::string msg = errorOf([&] { exo::YamlView::loadString(c.text, "mem.yaml"); });
    EXPECT_EQ(msg.rfind(c.where, 0), 0u) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.phrase), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << c.name;
  }
}

TEST(YamlStrict, AliasesThatExpandPastTheNodeLimitAreRefused) {
  // Seven levels of ten aliases each: 10^7 nodes once expanded, from a 300-byte file.
  std::string text = "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i < 7; ++i) {
    text += fmt::format("l{}: &l{} [", i, i);
    for (int k = 0; k < 10; ++k) text += fmt::format("{}*l{}", k ? ", " : "", i - 1);
    text += "]\n";
  }
  const std::string msg = errorOf([&] { exo::YamlView::loadString(text, "mem.yaml"); });
  EXPECT_NE(msg.find("alias '*l3' expands the document to more than 100000 nodes"), std::string::npos) << msg;
  // Counted by hand: every node read counts 1, an alias the size of what it names. Lines 1-4
  // (the root, l0..l3) make 13 + 112 + 1112 + 11112 = 12349 nodes; line 5 adds its key and list
  // (12351), then 11111 per alias of l3: the 8th crosses 1e5 (12351 + 8 x 11111 = 101239). It
  // starts at column 10 + 7 x 5 = 45.
  EXPECT_EQ(msg.rfind("mem.yaml:5:45: key 'l4[7]'", 0), 0u) << msg;
}

TEST(YamlStrict, ValidNearMissesStillLoadWithTheirValues) {
  // Each is the valid form of a case above; the values must be exactly what YAML 1.2 says.
  auto doc = exo::YamlView::loadString(
      "a: \"x\" #c\n"             // comment after whitespace
      "b: [1, 2] #c\n"
      "c: |- #c\n  y\n"           // block scalar indicator, then a comment
      "d: [1,\n 2]\n"             // continuation indented past column 1
      "e: \"p\n  q\"\n"           // folded quoted value
      "f: &k {u: 1}\n"            // anchor and alias
      "g: *k\n"
      "h: [1, 2,]\n"              // a trailing comma is allowed
      "i: {\"j\":3}\n"            // JSON-style key
      "k: \"tab\\there\"\n",      // escapes in double quotes
      "mem.yaml");
  EXPECT_EQ(doc.at("a").asString(), "x");
  EXPECT_EQ(doc.at("b").asDoubles(2), (std::vector<double>{1, 2}));
  EXPECT_EQ(doc.at("c").asString(), "y");
  EXPECT_EQ(doc.at("d").asDoubles(2), (std::vector<double>{1, 2}));
  EXPECT_EQ(doc.at("e").asString(), "p q");
  EXPECT_EQ(doc.at("g").at("u").asDouble(), 1.0);
  EXPECT_EQ(doc.at("h").size(), 2u);
  EXPECT_EQ(doc.at("i").at("j").asDouble(), 3.0);
  EXPECT_EQ(doc.at("k").asString(), "tab\there");
  // CRLF line breaks, a BOM at the start, an empty document and a lone "---".
  EXPECT_EQ(exo::YamlView::loadString("\xef\xbb\xbf" "a: 1\r\nb: 2\r\n", "m").at("b").asDouble(), 2.0);
  EXPECT_TRUE(exo::YamlView::loadString("", "m").node().IsNull());
  EXPECT_TRUE(exo::YamlView::loadString("---\n", "m").node().IsNull());
}

TEST(YamlStrict, LibyamlVerdictAgreesWithTheReader) {
  // The fuzzers' differential mode uses checkWithLibyaml alone; it refuses what the reader refuses.
  for (const auto& c : leniencies()) {
    if (std::string(c.phrase) == "read this node differently") continue;  // needs yaml-cpp's tree too
    const auto v = exo::checkWithLibyaml(c.text, "mem.yaml");
    EXPECT_FALSE(v.ok) << c.name;
    EXPECT_EQ(v.error.rfind(c.where, 0), 0u) << c.name << ": " << v.error;
  }
  EXPECT_TRUE(exo::checkWithLibyaml("a: [1, 2]\nb: {c: d}\n", "m").ok);
}

namespace {

/// "mem.yaml:L:C:" of byte `b` of `text`, counted here (columns in characters, 1-based).
std::string positionOf(const std::string& text, std::size_t b) {
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(b), '\n'));
  const std::size_t start = b == 0 ? 0 : text.rfind('\n', b - 1) == std::string::npos ? 0 : text.rfind('\n', b - 1) + 1;
  std::size_t column = 1;
  for (std::size_t i = start; i < b; ++i) column += (static_cast<unsigned char>(text[i]) & 0xC0) != 0x80;
  return fmt::format("mem.yaml:{}:{}:", line, column);
}

}  // namespace

// Issue 27 item 5: a 200 kB scenario of 100 000 nested '[' took 14 GB and over a minute (under a
// 4 GB limit: std::bad_alloc, no file named). The bound is counted on libyaml's events, so the
// refusal comes at the 65th '[' whatever follows it.
TEST(YamlStrict, NestingDeeperThan64LevelsIsRefusedAtTheFirstLevelPastIt) {
  const std::string brackets = std::string(100000, '[') + std::string(100000, ']') + "\n";
  const std::string msg = errorOf([&] { exo::YamlView::loadString(brackets, "mem.yaml"); });
  EXPECT_EQ(msg.rfind(positionOf(brackets, exo::kMaxYamlDepth), 0), 0u) << msg.substr(0, 300);
  EXPECT_NE(msg.find("lists and maps nested deeper than 64 levels"), std::string::npos) << msg.substr(0, 300);
  EXPECT_FALSE(exo::checkWithLibyaml(brackets, "mem.yaml").ok);
  // 64 levels load; the innermost is an empty list.
  const auto doc = exo::YamlView::loadString(std::string(64, '[') + std::string(64, ']'), "mem.yaml");
  YAML::Node n = doc.node();
  for (int i = 1; i < 64; ++i) n = n[0];
  EXPECT_TRUE(n.IsSequence());
  EXPECT_EQ(n.size(), 0u);
  // Block maps count the same: key i at indentation 2 i, the 65th map starts on line 65.
  std::string block;
  for (int i = 0; i < 65; ++i) block += std::string(static_cast<std::size_t>(2 * i), ' ') + "k:\n";
  block += std::string(130, ' ') + "v\n";
  const std::string m2 = errorOf([&] { exo::YamlView::loadString(block, "mem.yaml"); });
  EXPECT_EQ(m2.rfind(fmt::format("mem.yaml:65:{}:", 2 * 64 + 1), 0), 0u) << m2.substr(0, 300);
  EXPECT_NE(m2.find("nested deeper than 64 levels"), std::string::npos) << m2.substr(0, 300);
  EXPECT_EQ(m2.find('\n'), std::string::npos);
}

TEST(YamlStrict, AnAliasThatNestsTheDocumentPast64LevelsIsRefusedAtTheAlias) {
  // a names a list 63 levels deep inside the top-level map (64 levels); b's list holds it once
  // more one level down: 65.
  const std::string text = "a: &a " + std::string(63, '[') + std::string(63, ']') + "\nb: [*a]\n";
  const std::string msg = errorOf([&] { exo::YamlView::loadString(text, "mem.yaml"); });
  EXPECT_EQ(msg.rfind(positionOf(text, text.find("*a")) + " key 'b[0]': alias '*a' expands the document to lists and "
                      "maps nested deeper than 64 levels", 0), 0u) << msg;
  EXPECT_NO_THROW(exo::YamlView::loadString("a: &a " + std::string(63, '[') + std::string(63, ']') + "\nb: *a\n", "m"));
}

TEST(YamlStrict, AliasesThatExpandPastTheByteLimitAreRefused) {
  // A 1 MiB value and five aliases of it: past 4 MiB of values at the third alias (the keys 'a'
  // and 'b', the value and three copies make 2 + 4 MiB bytes).
  const std::string text = "a: &a " + std::string(std::size_t{1} << 20, 'x') + "\nb: [*a, *a, *a, *a, *a]\n";
  const std::string msg = errorOf([&] { exo::YamlView::loadString(text, "mem.yaml"); });
  const std::size_t third = text.find("*a", text.find("*a", text.find("*a") + 1) + 1);
  EXPECT_EQ(msg.rfind(positionOf(text, third) + " key 'b[2]': alias '*a' expands the document to more than 4194304 "
                      "bytes of values", 0), 0u) << msg;
  // Two copies are fine.
  EXPECT_EQ(exo::YamlView::loadString("a: &a " + std::string(std::size_t{1} << 20, 'x') + "\nb: [*a, *a]\n", "m")
                .at("b").at(1).asString().size(), std::size_t{1} << 20);
}

TEST(YamlStrict, ATextLongerThan4MiBIsRefusedAtItsFirstBytePastTheBound) {
  // Lines of 99 characters, a two-byte character in each: the bound falls inside a line.
  std::string text = "a: |\n";
  while (text.size() <= exo::kMaxYamlBytes) text += "  \xc3\xa9" + std::string(95, 'x') + "\n";
  const std::string msg = errorOf([&] { exo::YamlView::loadString(text, "mem.yaml"); });
  EXPECT_EQ(msg.rfind(positionOf(text, exo::kMaxYamlBytes) + " the text is longer than 4194304 bytes", 0), 0u) << msg;
  // A file is read only up to the bound, and refused the same way.
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "exozero_yaml_too_long.yaml";
  std::ofstream(file, std::ios::binary) << text << text;
  EXPECT_EQ(exo::readYamlFile(file).size(), exo::kMaxYamlBytes + 1);
  const std::string m2 = errorOf([&] { exo::YamlView::loadFile(file); });
  EXPECT_EQ(m2, file.string() + msg.substr(std::string("mem.yaml").size()));
  std::filesystem::remove(file);
  // Up to the bound a text loads: n lines of 100 bytes give a value of n x 98 (the indentation off).
  text.resize(exo::kMaxYamlBytes);
  text.resize(text.rfind('\n') + 1);
  const std::size_t n = (text.size() - 5) / 100;
  EXPECT_EQ(exo::YamlView::loadString(text, "mem.yaml").at("a").asString().size(), n * 98);
}

// Issue 27 item 5: a tab that indents line 4 was reported at 3:11, where the value before it starts.
TEST(YamlStrict, ATabIsReportedWhereTheTabIs) {
  for (const std::string& text : {std::string("name: tab\nsubject:\n  preset: male50\n\tduration: 1\n"),
                                  std::string("name: tab\nsubject:\n  preset: male50\n  \tduration: 1\n"),
                                  std::string("a:\n  b: 1\n\tc: 2\n"), std::string("a:\n\t- 1\n"),
                                  std::string("a: |\n  x\n\ty\n")}) {
    const std::string msg = errorOf([&] { exo::YamlView::loadString(text, "mem.yaml"); });
    EXPECT_EQ(msg.rfind(positionOf(text, text.find('\t')) + " YAML syntax error: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("YAML indents with spaces, never tabs"), std::string::npos) << msg;
  }
  // A missing ':' or closing quote stays at the construct that lacks it (the line of the key,
  // the opening quote), not where libyaml gave up looking.
  EXPECT_EQ(errorOf([] { exo::YamlView::loadString("a: 1\nb: \"abc\n", "mem.yaml"); })
                .rfind("mem.yaml:2:4: YAML syntax error: found unexpected end of stream (while scanning a quoted scalar)", 0), 0u);
  EXPECT_EQ(errorOf([] { exo::YamlView::loadString("x: 1\ny\n", "mem.yaml"); })
                .rfind("mem.yaml:2:1: YAML syntax error: could not find expected ':'", 0), 0u);
}
