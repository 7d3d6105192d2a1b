#include <gtest/gtest.h>

#include "core/yaml_reader.h"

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
