// Recorded motion for the human's intention: OpenSim .mot/.sto and CSV files, the column map,
// degrees, the zero-phase low-pass, the scenario task `recorded` (file and inline forms, the
// resolved scenario's round trip) and one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "scenarios/run/runner.h"
#include "scenarios/format/motion_file.h"
#include "scenarios/format/scenario.h"

namespace {

namespace fs = std::filesystem;
using namespace exo::scenarios;

constexpr double kPi = 3.14159265358979323846;

fs::path writeFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("exozero_motion_" + name);
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const exo::Error& e) {
    return e.what();
  }
  return "";
}

TEST(MotionFile, ReadsAnOpenSimStorageFileInDegreesWithArm26Names) {
  const fs::path p = writeFile("a.mot",
                               "arm26 motion\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nendheader\n"
                               "time\tr_shoulder_elev\tr_elbow_flex\n"
                               "0.0\t10\t90\n0.01\t11\t91\n0.02\t12\t92\n");
  const RecordedMotion m = loadMotionFile(p);
  ASSERT_EQ(m.time.size(), 3u);
  EXPECT_TRUE(m.driven[0] && m.driven[3] && !m.driven[1] && !m.driven[2] && !m.driven[4]);
  EXPECT_NEAR(m.q[1][0], 11 * kPi / 180, 1e-15);
  EXPECT_NEAR(m.q[2][3], 92 * kPi / 180, 1e-15);
  EXPECT_DOUBLE_EQ(m.time[2], 0.02);
}

TEST(MotionFile, ReadsACsvFileWithAColumnMapInRadians) {
  const fs::path p = writeFile("b.csv", "time,flex,elbow,extra\n0,0.1,1.0,7\n0.5,0.2,1.1,8\n1.0,0.3,1.2,9\n");
  MotionFileOptions o;
  o.columns = {{"shoulder_flexion", "flex"}, {"elbow_flexion", "elbow"}};
  const RecordedMotion m = loadMotionFile(p, o);
  EXPECT_TRUE(m.driven[0] && m.driven[3] && !m.driven[4]);
  EXPECT_DOUBLE_EQ(m.q[2][3], 1.2);
  o.csvInDegrees = true;
  EXPECT_NEAR(loadMotionFile(p, o).q[2][3], 1.2 * kPi / 180, 1e-15);
}

// Zero-phase 2nd-order Butterworth forwards and backwards: gain |H|^2 = 1 / (1 + (f/fc)^4) for
// the bilinear design pre-warped at fc (exactly 1/2 at the cut-off), no phase shift. Frequencies
// from 0.5 to 40 Hz (gain 1 to 5e-4), each a whole number of periods over the 2 s of the middle;
// the gain relative to the expected one, the phase in rad.
TEST(MotionFile, LowPassHasTheButterworthGainAndNoPhaseShift) {
  const double dt = 0.002, fc = 6.0;
  double worstGain = 0, worstPhase = 0;
  for (double f : {0.5, 1.0, 2.0, 3.0, 4.5, 6.0, 8.0, 10.0, 13.0, 16.5, 20.0, 25.0, 32.0, 40.0}) {
    std::vector<exo::Vector5> x;
    for (int k = 0; k < 3000; ++k) {
      exo::Vector5 v = exo::Vector5::Zero();
      v[0] = std::sin(2 * kPi * f * k * dt);
      x.push_back(v);
    }
    const auto y = lowpassZeroPhase(x, dt, fc);
    // Amplitude and phase by projection on sin and cos over the middle (whole periods).
    double s = 0, c = 0;
    const int a = 1000, b = 2000;
    for (int k = a; k < b; ++k) {
      s += y[static_cast<std::size_t>(k)][0] * std::sin(2 * kPi * f * k * dt);
      c += y[static_cast<std::size_t>(k)][0] * std::cos(2 * kPi * f * k * dt);
    }
    s *= 2.0 / (b - a);
    c *= 2.0 / (b - a);
    const double wd = std::tan(kPi * f * dt) / std::tan(kPi * fc * dt);  // pre-warped ratio
    const double gain = 1.0 / (1.0 + std::pow(wd, 4));
    const double gainError = std::abs(std::hypot(s, c) / gain - 1.0), phase = std::abs(std::atan2(c, s));
    worstGain = std::max(worstGain, gainError);
    worstPhase = std::max(worstPhase, phase);
    EXPECT_LT(gainError, 1e-12) << f << " Hz";   // measured up to 3.5e-14 (0.5 Hz)
    EXPECT_LT(phase, 1e-13) << "phase at " << f << " Hz";  // measured up to 7.3e-15 rad (40 Hz)
  }
  std::printf("low-pass: largest relative gain error %.2e, largest phase %.2e rad\n", worstGain, worstPhase);
}

TEST(MotionFile, MalformedFilesGiveOneLineNamingTheFileAndLine) {
  const auto noEnd = writeFile("c.mot", "x\ninDegrees=no\ntime\tr_elbow_flex\n0\t1\n");
  EXPECT_NE(errorOf([&] { loadMotionFile(noEnd); }).find("expected an 'endheader' line"), std::string::npos);
  const auto backwards = writeFile("d.csv", "time,elbow_flexion\n0,1\n0.1,1\n0.05,1\n");
  EXPECT_NE(errorOf([&] { loadMotionFile(backwards); }).find("d.csv:4: time must increase"), std::string::npos);
  const auto bad = writeFile("e.csv", "time,elbow_flexion\n0,1\n0.1,abc\n");
  EXPECT_NE(errorOf([&] { loadMotionFile(bad); }).find("e.csv:3: column 'elbow_flexion': expected a finite number, got 'abc'"),
            std::string::npos);
  const auto none = writeFile("f.csv", "time,wrist\n0,1\n0.1,1\n");
  EXPECT_NE(errorOf([&] { loadMotionFile(none); }).find("no column names a joint"), std::string::npos);
  const auto deg = writeFile("g.csv", "time,elbow_flexion\n0,90\n0.1,91\n");
  EXPECT_NE(errorOf([&] { loadMotionFile(deg); }).find("outside [-pi, pi] (degrees in a file read as radians?)"),
            std::string::npos);
  for (const std::string& e : {errorOf([&] { loadMotionFile(bad); }), errorOf([&] { loadMotionFile(noEnd); })})
    EXPECT_EQ(e.find('\n'), std::string::npos);
}

// The scenario task reads a file relative to the scenario, runs it, and writes it inline into the
// resolved scenario, which runs to the same numbers.
TEST(MotionFile, ScenarioTaskRecordedRunsAndRoundTripsInline) {
  writeFile("h.csv", "time,elbow_flexion\n0,1.2\n0.1,1.25\n0.2,1.35\n0.3,1.4\n");
  const fs::path scen = writeFile("h.yaml",
                                  "duration: 0.4\ninitial_state: {neutral: [0.5, 0.3, 0.0, 1.2, 0.0]}\n"
                                  "task:\n  - recorded: {file: exozero_motion_h.csv}\ncontrollers: [itsmc]\n");
  const Scenario s = loadScenario(scen);
  ASSERT_EQ(s.task.size(), 1u);
  EXPECT_EQ(s.task[0].kind, TaskSegment::Kind::kRecorded);
  EXPECT_NEAR(s.task[0].duration, 0.3, 1e-15);
  const RunResult a = runHumanOnly(s);
  ASSERT_EQ(a.status, "ok") << a.message;
  EXPECT_NEAR(a.series.desiredQ.at(300)[3], 1.4, 1e-12);  // t = 0.3 s: the last sample
  const Scenario back = loadScenarioString(toJson(s).dump(), "resolved");
  const RunResult b = runHumanOnly(back);
  ASSERT_EQ(a.series.humanQ.size(), b.series.humanQ.size());
  for (std::size_t k = 0; k < a.series.humanQ.size(); ++k) ASSERT_EQ(a.series.humanQ[k], b.series.humanQ[k]) << k;
  const std::string err = errorOf([&] {
    loadScenarioString("task:\n  - recorded: {file: no_such_motion.csv}\n", "x.yaml");
  });
  EXPECT_NE(err.find("x.yaml:2:"), std::string::npos) << err;
  EXPECT_NE(err.find("motion file 'no_such_motion.csv' does not exist"), std::string::npos) << err;
}

}  // namespace
