// Figures of `compare` through gnuplot: every figure is written as PNG and SVG with its script
// and data; without gnuplot, or with a failing one, the compare still succeeds and says so.
#include <gtest/gtest.h>

#include "control/sliding_mode.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/atomic_file.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/reports/plots.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;
using nlohmann::json;

const std::vector<std::string> kAllFigures = {"joint_angles", "exo_torques", "interaction_torque",
                                              "cuff_forces", "gains"};

fs::path scenarioFile(const char* name) { return fs::path(EXOZERO_SOURCE_DIR) / "scenarios" / name; }

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / fmt::format("exozero_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Sets PATH for the lifetime of the object and restores it afterwards.
class ScopedPath {
 public:
  explicit ScopedPath(const fs::path& dir) {
    const char* old = std::getenv("PATH");
    m_had = old != nullptr;
    if (old) m_old = old;
    ::setenv("PATH", dir.c_str(), 1);
  }
  ~ScopedPath() {
    if (m_had) ::setenv("PATH", m_old.c_str(), 1);
    else ::unsetenv("PATH");
  }
  ScopedPath(const ScopedPath&) = delete;
  ScopedPath& operator=(const ScopedPath&) = delete;

 private:
  bool m_had{false};
  std::string m_old;
};

CompareReport runShortCompare(const fs::path& out, std::vector<std::string> controllers, double duration) {
  Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  for (auto& c : s.controllers)
    if (c.name == "aitsmc") c.policy = "fixed";  // the figures are checked against the fixed gains
  CompareOptions o;
  o.controllers = std::move(controllers);
  o.out = out;
  o.duration = duration;
  o.threads = 2;
  return runCompare(s, o, nullptr);
}

/// The quoted data/*.dat paths a gnuplot script reads.
std::vector<std::string> referencedDataFiles(const fs::path& script) {
  const std::string text = exo::readFile(script);
  std::vector<std::string> files;
  const std::regex quoted("\"(data/[^\"]+)\"");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), quoted); it != std::sregex_iterator(); ++it)
    files.push_back((*it)[1]);
  return files;
}

/// Data rows (lines not starting with '#') of a plots/data file.
std::vector<std::vector<double>> readData(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    rows.emplace_back();
    for (double v; fields >> v;) rows.back().push_back(v);
  }
  return rows;
}

TEST(Plots, DecimationKeepsBothEndsAConstantStrideAndAtMostMaxPoints) {
  for (std::size_t n : {0u, 1u, 2u, 1999u, 2000u, 2001u, 2002u, 3999u, 10001u, 600001u}) {
    const auto idx = calcDecimation(n, kMaxPlotPoints);
    if (n == 0) {
      EXPECT_TRUE(idx.empty());
      continue;
    }
    ASSERT_FALSE(idx.empty()) << n;
    EXPECT_LE(idx.size(), kMaxPlotPoints) << n;
    EXPECT_EQ(idx.front(), 0u) << n;
    EXPECT_EQ(idx.back(), n - 1) << n;
    if (n <= kMaxPlotPoints) {
      EXPECT_EQ(idx.size(), n) << "short series are kept whole";
    }
    // Every step but the last (which lands on n - 1) has the same stride.
    for (std::size_t k = 2; k + 1 < idx.size(); ++k) EXPECT_EQ(idx[k] - idx[k - 1], idx[1] - idx[0]) << n;
    // Decimating does not throw away more than needed: at least half the allowed points.
    if (n > kMaxPlotPoints) {
      EXPECT_GE(idx.size(), kMaxPlotPoints / 2) << n;
    }
  }
}

TEST(Plots, TwoControllerCompareWritesEveryFigureAsPngAndSvg) {
  ASSERT_FALSE(findOnPath("gnuplot").empty()) << "gnuplot is not on PATH (scripts/setup.sh installs gnuplot-nox)";
  const fs::path root = freshDir("plots");
  const fs::path out = root / "run";
  const CompareReport rep = runShortCompare(out, {"gravity", "aitsmc"}, 0.3);

  const json& p = rep.summary["plots"];
  EXPECT_EQ(p["rendered"], true) << p.dump();
  EXPECT_TRUE(p["reason"].is_null()) << p.dump();
  EXPECT_EQ(p["figures"].size(), kAllFigures.size()) << p.dump();
  EXPECT_EQ(json::parse(exo::readFile(out / "summary.json"))["plots"], p);
  const fs::path plots = out / "plots";
  for (const auto& f : kAllFigures) {
    const std::string png = exo::readFile(plots / (f + ".png"));
    ASSERT_GT(png.size(), 8u) << f;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << f;
    const std::string svg = exo::readFile(plots / (f + ".svg"));
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << f;
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f << ": truncated SVG";
    EXPECT_NE(svg.find("<path"), std::string::npos) << f << ": no curves";
    EXPECT_FALSE(fs::exists(plots / (f + ".log"))) << f << ": gnuplot complained";
    // The kept script reads only data files that exist, and reads some.
    const auto files = referencedDataFiles(plots / (f + ".gp"));
    EXPECT_FALSE(files.empty()) << f;
    for (const auto& d : files) EXPECT_TRUE(fs::is_regular_file(plots / d)) << f << " reads missing " << d;
  }
  // Legends name the controllers.
  const std::string angles = exo::readFile(plots / "joint_angles.gp");
  for (const char* n : {"title \"gravity\"", "title \"aitsmc\"", "title \"human intended\""})
    EXPECT_NE(angles.find(n), std::string::npos) << n;
  // 0.3 s at 1 ms: 301 samples, under the decimation limit, so every sample; the data agree
  // with the CSV (t and the exo's elbow angle on the last row) and the aitsmc gains are its
  // fixed defaults (ItsmcParams' K1, K2, K3 on every joint).
  const auto rows = readData(plots / "data" / "aitsmc.dat");
  ASSERT_EQ(rows.size(), 301u);
  std::ifstream csv(out / "aitsmc.csv");
  std::string last;
  for (std::string line; std::getline(csv, line);) last = line;
  std::vector<double> csvRow;
  std::istringstream fields(last);
  for (std::string v; std::getline(fields, v, ',');) csvRow.push_back(std::stod(v));
  ASSERT_EQ(rows.back().size(), 1u + 15u + 3u + 15u);
  EXPECT_NEAR(rows.back()[0], csvRow[0], 1e-9);
  EXPECT_NEAR(rows.back()[1 + 3], csvRow[1 + 3], 1e-6);  // exo q elbow flexion [rad]
  const exo::control::ItsmcParams fixedGains;  // aitsmc with policy: fixed runs these
  for (const auto& r : rows)
    for (int j = 0; j < 5; ++j) {
      // The data files carry 6 significant digits.
      ASSERT_NEAR(r[19 + j], fixedGains.k1[j], 1e-6 * fixedGains.k1[j]);
      ASSERT_NEAR(r[24 + j], fixedGains.k2[j], 1e-6 * fixedGains.k2[j]);
      ASSERT_NEAR(r[29 + j], fixedGains.k3[j], 1e-6 * fixedGains.k3[j]);
    }
  fs::remove_all(root);
}

TEST(Plots, WithoutGnuplotOnPathTheCompareSucceedsAndReportsNotRendered) {
  const fs::path root = freshDir("plots_nognuplot");
  const fs::path emptyBin = root / "empty_bin";
  fs::create_directories(emptyBin);
  const fs::path out = root / "run";
  CompareReport rep;
  {
    ScopedPath path(emptyBin);
    ASSERT_TRUE(findOnPath("gnuplot").empty());
    rep = runShortCompare(out, {"gravity", "itsmc"}, 0.3);
  }
  EXPECT_FALSE(findOnPath("sh").empty()) << "PATH not restored";
  const json& p = rep.summary["plots"];
  EXPECT_EQ(p["rendered"], false) << p.dump();
  EXPECT_NE(p["reason"].get<std::string>().find("gnuplot not found on PATH"), std::string::npos) << p.dump();
  EXPECT_EQ(json::parse(exo::readFile(out / "summary.json"))["plots"], p);
  for (const char* f : {"summary.json", "gravity.csv", "itsmc.csv", "human_only.csv", "table.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // Scripts and data are kept so the user can render later; no aitsmc run, so no gains figure.
  for (const auto& f : kAllFigures) {
    const bool expected = f != "gains";
    EXPECT_EQ(fs::exists(out / "plots" / (f + ".gp")), expected) << f;
    EXPECT_FALSE(fs::exists(out / "plots" / (f + ".png"))) << f;
    EXPECT_FALSE(fs::exists(out / "plots" / (f + ".svg"))) << f;
    if (expected) {
      for (const auto& d : referencedDataFiles(out / "plots" / (f + ".gp")))
        EXPECT_TRUE(fs::is_regular_file(out / "plots" / d)) << d;
    }
  }
  EXPECT_NE(p["skipped"].dump().find("gains: no aitsmc run"), std::string::npos) << p.dump();
  fs::remove_all(root);
}

TEST(Plots, AFailingGnuplotIsReportedAndLeavesNoImagesButACompleteRun) {
  const fs::path root = freshDir("plots_badgnuplot");
  const fs::path bin = root / "bin";
  fs::create_directories(bin);
  // A "gnuplot" that writes half of its script's image and fails.
  exo::writeFileAtomically(bin / "gnuplot", "#!/bin/sh\nprintf x > \"${1%.gp}.png\"\n"
                                            "echo 'line 1: fake gnuplot error' >&2\nexit 3\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const fs::path out = root / "run";
  CompareReport rep;
  {
    ScopedPath path(bin);
    rep = runShortCompare(out, {"gravity"}, 0.1);
  }
  const json& p = rep.summary["plots"];
  EXPECT_EQ(p["rendered"], false) << p.dump();
  const std::string reason = p["reason"].get<std::string>();
  EXPECT_NE(reason.find("gnuplot failed on plots/"), std::string::npos) << reason;
  EXPECT_NE(reason.find("fake gnuplot error"), std::string::npos) << reason;
  EXPECT_NE(reason.find("exit status 3"), std::string::npos) << reason;
  EXPECT_EQ(reason.find('\n'), std::string::npos) << "one line";
  for (const char* f : {"summary.json", "gravity.csv", "human_only.csv", "table.txt", "plots/joint_angles.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const auto& f : kAllFigures) EXPECT_FALSE(fs::exists(out / "plots" / (f + ".png"))) << f;
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(root)) entries.push_back(e.path().filename().string());
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"bin", "run"})) << "temporary directories left behind";
  fs::remove_all(root);
}

TEST(Plots, DisabledPlotsWriteNoPlotsDirectory) {
  const fs::path root = freshDir("plots_off");
  const Scenario s = loadScenario(scenarioFile("paper_scenario1.yaml"));
  CompareOptions o;
  o.controllers = {"gravity"};
  o.out = root / "run";
  o.duration = 0.05;
  o.plots = false;
  const CompareReport rep = runCompare(s, o, nullptr);
  EXPECT_FALSE(fs::exists(root / "run" / "plots"));
  EXPECT_EQ(rep.summary["plots"]["rendered"], false);
  EXPECT_NE(rep.summary["plots"]["reason"].get<std::string>().find("disabled"), std::string::npos);
  fs::remove_all(root);
}

}  // namespace
