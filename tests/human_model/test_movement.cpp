// Voluntary movement of the human arm alone: min-jerk reaches of 0.5-1.5 s, sinusoids up to
// 1.5 Hz and a recorded trajectory, over several subjects, tracked within a stated error with the
// muscles and torque actuators inside their limits and the reserves unused; the recorded
// trajectory's spline against the function it samples; the impaired presets.
#include <gtest/gtest.h>

#include <cmath>

#include "core/yaml_reader.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"
#include "tests/human_model/human_alone.h"

using namespace exo::human;
using exo::human::test::kDeg;
using exo::Vector5;
using exo::YamlView;

namespace {

constexpr double kPi = 3.14159265358979323846;

Vector5 v5(double a, double b, double c, double d, double e) {
  Vector5 q;
  q << a, b, c, d, e;
  return q;
}

// Healthy people track their own planned point-to-point movement closely: hand paths of
// 20-30 cm reaches stay within a few mm to ~1 cm of the minimum-jerk path (Flash & Hogan 1985),
// i.e. a few per cent of the movement. The bound here: the RMS of |q - q_d| is at most 5 % of
// the movement's joint-space amplitude and the largest single-joint deviation at most 3 deg.
// Reaches are judged over the whole run (0.5 s of hold after them included); sinusoids from
// 0.5 s on (a sinusoid task starts at full speed from rest, a transient no person would make)
// to their end.
struct MovementCase {
  const char* label;
  double amplitude;  ///< [rad] joint-space size of the movement (|target - start| or A)
  IntendedMotion motion;
  double settle;     ///< [s]
};

std::vector<MovementCase> movements() {
  const Vector5 start = v5(0.3, 0.2, 0.0, 0.6, 0.0);
  std::vector<MovementCase> out;
  for (double T : {0.5, 1.0, 1.5}) {
    const Vector5 target = v5(1.0, 0.5, -0.2, 1.5, 0.3);  // forward-up reach, elbow flexing
    out.push_back({"reach", (target - start).norm(), IntendedMotion(start).reach(target, T).hold(0.5), 0.0});
  }
  for (double f : {0.5, 1.0, 1.5}) {
    out.push_back({"elbow sinusoid", 0.4, IntendedMotion(v5(0.3, 0.2, 0.0, 1.2, 0.0)).sinusoid(3, 0.4, f, 2.0), 0.5});
    out.push_back({"shoulder sinusoid", 0.3, IntendedMotion(v5(0.6, 0.3, 0.0, 1.2, 0.0)).sinusoid(0, 0.3, f, 2.0), 0.5});
  }
  return out;
}

TEST(VoluntaryMovement, ReachesAndSinusoidsAreTrackedLikeAPersonBySeveralSubjects) {
  for (const char* subject : {"male50", "female05", "male95"}) {
    const HumanParams p = makeSubject(subject);
    for (const MovementCase& m : movements()) {
      test::HumanAloneOptions o;
      o.duration = m.motion.duration();
      o.settle = m.settle;
      const test::HumanAloneRun r = test::runHumanAlone(p, m.motion, o);
      EXPECT_FALSE(r.lost) << subject << " " << m.label;
      EXPECT_LT(r.rmsDeviation, 0.05 * m.amplitude) << subject << " " << m.label << " " << m.motion.duration() << " s";
      EXPECT_LT(r.maxDeviation, 3.0 * kDeg) << subject << " " << m.label << " " << m.motion.duration() << " s";
      EXPECT_LE(r.maxMuscleActivation, 1.0);
      EXPECT_LE(r.maxTorqueActivation, 1.0);
      EXPECT_LT(r.maxReserve, 1e-6) << subject << " " << m.label;
      std::printf("%-8s %-17s %.1f s: RMS %.2f %% of the amplitude, max %.2f deg\n", subject, m.label,
                  m.motion.duration(), 100 * r.rmsDeviation / m.amplitude, r.maxDeviation / kDeg);
    }
  }
}

// A recorded trajectory (here a min-jerk elbow-and-shoulder reach sampled at 100 Hz, as motion
// capture would give it) is followed as well as the analytic one.
TEST(VoluntaryMovement, ARecordedTrajectoryIsTrackedLikeTheMotionItSamples) {
  const Vector5 start = v5(0.3, 0.2, 0.0, 0.6, 0.0), target = v5(0.9, 0.4, 0.0, 1.4, 0.0);
  IntendedMotion analytic(start);
  analytic.reach(target, 1.0);
  std::vector<double> t;
  std::vector<Vector5> q;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.01 * k);
    q.push_back(analytic.evaluate(0.01 * k).q);
  }
  auto rec = std::make_shared<const RecordedTrajectory>(t, q, std::array<bool, 5>{true, true, false, true, false});
  IntendedMotion recorded(start);
  recorded.recorded(rec).hold(0.5);
  test::HumanAloneOptions o;
  o.duration = 1.5;
  o.settle = 0.0;
  const test::HumanAloneRun r = test::runHumanAlone(makeSubject("male50"), recorded, o);
  EXPECT_LT(r.rmsDeviation, 0.05 * (target - start).norm());
  EXPECT_LT(r.maxDeviation, 3.0 * kDeg);
  EXPECT_LT(r.maxReserve, 1e-6);
  // The undriven joints keep the posture the motion was at when the segment started.
  EXPECT_EQ(recorded.evaluate(0.7).q[2], start[2]);
  EXPECT_EQ(recorded.evaluate(0.7).q[4], start[4]);
  EXPECT_NEAR(recorded.evaluate(1.2).q[3], target[3], 1e-12);  // then holds the end posture
}

// The natural cubic spline interpolates its samples exactly and, for a smooth function sampled
// at 100 Hz, reproduces it and its first two derivatives (independent: the analytic sinusoid),
// within the spline's O(h^4), O(h^3), O(h^2) errors away from the ends.
TEST(RecordedTrajectory, SplineMatchesTheSampledFunctionAndItsDerivatives) {
  const double w = 2 * kPi * 1.2, h = 0.01;
  std::vector<double> t;
  std::vector<Vector5> q;
  for (int k = 0; k <= 200; ++k) {
    t.push_back(5.0 + h * k);  // times are shifted to start at 0
    Vector5 x = Vector5::Zero();
    x[3] = 0.4 * std::sin(w * h * k);
    q.push_back(x);
  }
  const RecordedTrajectory r(t, q, {false, false, false, true, false});
  EXPECT_DOUBLE_EQ(r.duration(), 2.0);
  Vector5 x, xd, xdd;
  for (int k = 0; k <= 200; ++k) {
    r.evaluate(h * k, x, xd, xdd);
    EXPECT_NEAR(x[3], q[static_cast<std::size_t>(k)][3], 1e-12);
  }
  for (double s = 0.3; s < 1.7; s += 0.0137) {
    r.evaluate(s, x, xd, xdd);
    EXPECT_NEAR(x[3], 0.4 * std::sin(w * s), 1e-7);
    EXPECT_NEAR(xd[3], 0.4 * w * std::cos(w * s), 2e-4);
    EXPECT_NEAR(xdd[3], -0.4 * w * w * std::sin(w * s), 0.05);
    EXPECT_EQ(x[0], 0.0);  // undriven
  }
  EXPECT_THROW(RecordedTrajectory({0.0, 0.1, 0.1}, {Vector5::Zero(), Vector5::Zero(), Vector5::Zero()},
                                  {true, true, true, true, true}),
               exo::Error);
}

// Impaired presets: the weakness, range and spasticity they state are what the subject gets.
TEST(ImpairedSubjects, PresetsApplyTheirWeaknessRangeAndSpasticity) {
  const HumanParams healthy = makeSubject("male50");
  const HumanParams m = makeSubject("stroke_moderate");
  EXPECT_NEAR(m.torque_actuators[0].max_torque, 0.5 * healthy.torque_actuators[0].max_torque, 1e-12);
  EXPECT_NEAR(m.torque_actuators[3].max_torque, 0.4 * healthy.torque_actuators[3].max_torque, 1e-12);
  for (int i = 0; i < kNumMuscles; ++i)
    EXPECT_NEAR(m.muscles[static_cast<std::size_t>(i)].max_isometric_force,
                (i < 3 ? 0.55 : 0.45) * healthy.muscles[static_cast<std::size_t>(i)].max_isometric_force, 1e-9);
  EXPECT_NEAR(m.joints[3].lower, 0.26, 1e-12);  // 15 deg elbow flexion contracture
  EXPECT_NEAR(m.joints[2].lower, -0.5, 1e-12);  // external rotation lost
  EXPECT_TRUE(m.reflex.enabled);
  EXPECT_TRUE(m.reflex.muscles[0] && m.reflex.muscles[2] && !m.reflex.muscles[3]);
  for (const char* n : impairedPresetNames()) {
    const HumanParams p = makeSubject(n);
    EXPECT_EQ(p.name, n);
    EXPECT_NO_THROW(validate(p));
    EXPECT_TRUE(subjectFromYaml(YamlView::loadString(toYaml(p), "round trip")) == p) << n;
  }
  Impairment none;
  none.range[3] = {3.0, 4.0};
  HumanParams p = healthy;
  EXPECT_THROW(applyImpairment(p, none), exo::Error);  // no elbow motion left
}

// The population sampler's impairment (human_model/README.md, "Population sampler"): with
// probability 1 every subject gets a severity s ~ U[0, 1], each muscle group's strength
// U[1 - 0.6 s, 1 - 0.2 s] (strictly weaker for s > 0), ranges narrowed by s times
// stroke_moderate's narrowing (flexion 0.9, abduction 0.4, external rotation 0.7, elbow 0.26,
// supination 0.6 rad) and the elbow flexors spastic for s > 0.5. The elbow's lost extension
// gives s; every other change is checked against it. The draws before the impairment's are
// those of the sampler without it.
TEST(ImpairedSubjects, PopulationSamplerDrawsImpairmentsAndLeavesOthersUnchanged) {
  PopulationParams all;
  all.impairment_probability = 1.0;
  const PopulationSampler healthy(11), impaired(11, all);
  int spastic = 0;
  double sMin = 1, sMax = 0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    const HumanParams a = healthy.sample(i), b = impaired.sample(i);
    SCOPED_TRACE(i);
    EXPECT_EQ(a.body_mass, b.body_mass);  // same draws before the impairment's
    const double s = (b.joints[3].lower - a.joints[3].lower) / 0.26;
    ASSERT_GT(s, 0.0);
    ASSERT_LT(s, 1.0);
    sMin = std::min(sMin, s), sMax = std::max(sMax, s);
    EXPECT_NEAR(b.joints[0].upper, a.joints[0].upper - 0.9 * s, 1e-12);
    EXPECT_NEAR(b.joints[1].upper, a.joints[1].upper - 0.4 * s, 1e-12);
    EXPECT_NEAR(b.joints[2].lower, a.joints[2].lower + 0.7 * s, 1e-12);
    EXPECT_NEAR(b.joints[4].lower, a.joints[4].lower + 0.6 * s, 1e-12);
    for (int j = 0; j < exo::kNumJoints; ++j) {  // only one end of each range moves
      const bool upperMoves = j < 2;
      EXPECT_EQ(upperMoves ? b.joints[static_cast<std::size_t>(j)].lower : b.joints[static_cast<std::size_t>(j)].upper,
                upperMoves ? a.joints[static_cast<std::size_t>(j)].lower : a.joints[static_cast<std::size_t>(j)].upper) << j;
    }
    // Strength ratio of each group: the four torque actuators and the two muscle groups.
    std::vector<double> ratios;
    for (int k = 0; k < 4; ++k)
      ratios.push_back(b.torque_actuators[static_cast<std::size_t>(k)].max_torque /
                       a.torque_actuators[static_cast<std::size_t>(k)].max_torque);
    for (int m = 0; m < kNumMuscles; ++m) {
      const double r = b.muscles[static_cast<std::size_t>(m)].max_isometric_force /
                       a.muscles[static_cast<std::size_t>(m)].max_isometric_force;
      if (m % 3) EXPECT_NEAR(r, ratios.back(), 1e-12) << "muscle " << m << ": one factor per group";
      else ratios.push_back(r);
    }
    for (double r : ratios) {
      EXPECT_LT(r, 1.0);  // strictly weaker
      EXPECT_GE(r, 1 - 0.6 * s - 1e-12);
      EXPECT_LE(r, 1 - 0.2 * s + 1e-12);
    }
    EXPECT_EQ(b.reflex.enabled, s > 0.5);
    if (s > 0.5) {
      EXPECT_TRUE(b.reflex.muscles[0] && b.reflex.muscles[1] && b.reflex.muscles[2]);  // the elbow flexors
      EXPECT_FALSE(b.reflex.muscles[3] || b.reflex.muscles[4] || b.reflex.muscles[5]);
    }
    spastic += b.reflex.enabled;
    EXPECT_FALSE(a.reflex.enabled);
  }
  std::printf("40 impaired subjects: severity %.3f..%.3f, %d spastic\n", sMin, sMax, spastic);
  EXPECT_LT(sMin, 0.1);  // the draws cover the severity range
  EXPECT_GT(sMax, 0.9);
  EXPECT_GT(spastic, 10);  // severity > 0.5 for about half
  EXPECT_LT(spastic, 30);
}

}  // namespace
