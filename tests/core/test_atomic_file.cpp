#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace {
fs::path freshDir(const char* name) {
  fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(AtomicFile, WritesAndReplacesContentWithoutLeavingTemporaries) {
  const fs::path d = freshDir("atomic");
  exo::writeFileAtomically(d / "sub" / "a.txt", "first");
  EXPECT_EQ(exo::readFile(d / "sub" / "a.txt"), "first");
  exo::writeFileAtomically(d / "sub" / "a.txt", "second, longer");
  EXPECT_EQ(exo::readFile(d / "sub" / "a.txt"), "second, longer");
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(d / "sub")) ++n;
  EXPECT_EQ(n, 1);
  fs::remove_all(d);
}

TEST(AtomicFile, ReadingAMissingFileNamesIt) {
  try {
    exo::readFile("/nonexistent/exozero.yaml");
    FAIL() << "no throw";
  } catch (const exo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/exozero.yaml"), std::string::npos);
  }
}

TEST(AtomicDirectory, UncommittedDirectoryLeavesNothingBehind) {
  const fs::path d = freshDir("atomicdir");
  {
    exo::AtomicDirectory out(d / "run");
    exo::writeFileAtomically(out.path() / "x.csv", "1,2\n");
    EXPECT_TRUE(fs::exists(out.path() / "x.csv"));
  }
  EXPECT_FALSE(fs::exists(d / "run"));
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

TEST(AtomicDirectory, CommitReplacesAnOldOutputWhole) {
  const fs::path d = freshDir("atomicdir2");
  fs::create_directories(d / "run");
  exo::writeFileAtomically(d / "run" / "old.txt", "old");
  {
    exo::AtomicDirectory out(d / "run");
    exo::writeFileAtomically(out.path() / "new.txt", "new");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(d / "run" / "old.txt"));
  EXPECT_EQ(exo::readFile(d / "run" / "new.txt"), "new");
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(d)) ++n;
  EXPECT_EQ(n, 1);
  fs::remove_all(d);
}
