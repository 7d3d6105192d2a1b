// The fuzz targets' corpora replayed in every test run (the gcc build, no libFuzzer): each
// input, the regression_* ones among them, goes through its target's own check (fuzz_common.h)
// and must end in a clean one-line exo::Error or a valid result with the target's property.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "fuzz_common.h"

namespace {

namespace fs = std::filesystem;

struct Replay {
  int inputs = 0, loaded = 0, refused = 0, skipped = 0, violations = 0;
};

/// Runs `check` on every file of tests/fuzz/<corpus>/ (in name order); a violation fails the test
/// naming the file.
Replay replayCorpus(const std::string& corpus, exo::fuzz::Verdict (*check)(std::string_view)) {
  const fs::path dir = fs::path(EXOZERO_FUZZ_CORPORA) / corpus;
  Replay r;
  if (!fs::is_directory(dir)) {
    ADD_FAILURE() << "no corpus directory " << dir;
    return r;
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const std::string name = corpus + "/" + f.filename().string();
    // A crash or a hang ends the process before gtest can report: the last line names the input.
    std::fprintf(stderr, "replaying %s\n", name.c_str());
    const exo::fuzz::Verdict v = check(exo::readFile(f));
    ++r.inputs;
    if (!v.violation.empty()) {
      ++r.violations;
      ADD_FAILURE() << name << ": " << v.violation;
    } else {
      r.loaded += v.loaded;
      r.skipped += v.skipped;
      r.refused += !v.loaded && !v.skipped;
    }
  }
  std::fprintf(stderr, "%s: %d inputs: %d loaded, %d refused with one line, %d skipped, %d violations\n",
               corpus.c_str(), r.inputs, r.loaded, r.refused, r.skipped, r.violations);
  return r;
}

/// The corpus as shipped: fewer inputs means some were lost (a corpus must not pass by being
/// empty), and each corpus holds inputs that load, so the property past loading is exercised.
void expectShippedCorpus(const Replay& r, int shippedInputs) {
  EXPECT_GE(r.inputs, shippedInputs);
  EXPECT_EQ(r.skipped, 0) << "inputs that name files are not replayed: keep them out of the corpus";
  EXPECT_GT(r.loaded, 0);
}

/// The checks write into a per-process scratch directory; remove it when the tests end.
class RemoveScratchDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(exo::fuzz::scratchDir()); }
};
[[maybe_unused]] ::testing::Environment* const kRemoveScratchDir =
    ::testing::AddGlobalTestEnvironment(new RemoveScratchDir);

TEST(FuzzCorpus, ScenarioLoaderCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_scenario", exo::fuzz::checkScenarioLoader), 41);
}

TEST(FuzzCorpus, SubjectLoaderCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_subject", exo::fuzz::checkSubjectLoader), 5);
}

TEST(FuzzCorpus, ExoParamsCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_exo", exo::fuzz::checkExoParams), 7);
}

TEST(FuzzCorpus, TrainingConfigCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_training", exo::fuzz::checkTrainingConfig), 6);
}

TEST(FuzzCorpus, PolicyFileCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_policy", exo::fuzz::checkPolicyFile), 4);
}

TEST(FuzzCorpus, UrdfImportCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_urdf", exo::fuzz::checkUrdfImport), 23);
}

TEST(FuzzCorpus, MeshImportCorpusEndsInACleanErrorOrAValidResult) {
  expectShippedCorpus(replayCorpus("corpus_mesh", exo::fuzz::checkMeshImport), 15);
}

}  // namespace
