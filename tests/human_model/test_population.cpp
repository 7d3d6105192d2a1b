// Population sampler, subject YAML and the `exozero human` report.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "human_model/human_builder.h"
#include "human_model/human_report.h"
#include "human_model/population.h"
#include "human_model/subject_io.h"

using namespace exo::human;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const exo::Error& e) {
    return e.what();
  }
  return "";
}

HumanParams fromText(const std::string& text) {
  return subjectFromYaml(exo::YamlView::loadString(text, "subject.yaml"));
}

}  // namespace

TEST(Population, SameSeedGivesTheSameSubjectsWhateverTheOrder) {
  const PopulationSampler a(42), b(42), c(43);
  for (std::uint64_t i = 0; i < 20; ++i) {
    const HumanParams x = a.sample(i);
    EXPECT_TRUE(x == b.sample(i)) << i;
    EXPECT_FALSE(x == c.sample(i)) << i;
    EXPECT_EQ(x.name, "sample:42:" + std::to_string(i));
    EXPECT_NO_THROW(validate(x));
  }
  // Drawing other subjects first does not change subject 7.
  const HumanParams seven = a.sample(7);
  for (std::uint64_t i = 100; i < 110; ++i) (void)b.sample(i);
  EXPECT_TRUE(b.sample(7) == seven);
}

TEST(Population, SampledSubjectsFollowTheConfiguredDistributions) {
  PopulationParams pp;
  pp.spasticity_probability = 0.25;
  const PopulationSampler s(2024, pp);
  const int n = 2000;
  int males = 0, spastic = 0;
  double hm = 0, hf = 0, bmi = 0;
  for (int i = 0; i < n; ++i) {
    const HumanParams h = s.sample(static_cast<std::uint64_t>(i));
    if (h.sex == Sex::kMale) ++males, hm += h.height;
    else hf += h.height;
    bmi += h.body_mass / (h.height * h.height);
    spastic += h.reflex.enabled;
    EXPECT_GE(h.sensory_delay, pp.sensory_delay_min);
    EXPECT_LE(h.sensory_delay, pp.sensory_delay_max);
  }
  // Sampling errors (1 SD): fraction 0.011, mean height 0.0023 m, mean BMI 0.08; allow ~4 SD.
  EXPECT_NEAR(static_cast<double>(males) / n, 0.5, 0.045);
  EXPECT_NEAR(hm / males, pp.male_height_mean, 0.01);
  EXPECT_NEAR(hf / (n - males), pp.female_height_mean, 0.01);
  EXPECT_NEAR(bmi / n, pp.bmi_mean, 0.35);
  EXPECT_NEAR(static_cast<double>(spastic) / n, 0.25, 0.04);
}

TEST(SubjectYaml, EverySubjectRoundTripsExactly) {
  for (const char* preset : subjectPresetNames()) {
    const HumanParams p = makeSubject(preset);
    EXPECT_TRUE(fromText(toYaml(p)) == p) << preset;
  }
  HumanParams s = PopulationSampler(9).sample(3);
  s.tremor.enabled = true;
  s.tremor.seed = 18446744073709551615ull;  // the largest seed survives too
  const HumanParams back = fromText(toYaml(s));
  EXPECT_TRUE(back == s);
  EXPECT_EQ(back.tremor.seed, s.tremor.seed);
  EXPECT_EQ(back.muscles[2].max_isometric_force, s.muscles[2].max_isometric_force);
  EXPECT_EQ(back.upper_arm.inertia, s.upper_arm.inertia);
  // Through a file.
  const auto path = std::filesystem::temp_directory_path() / "exozero_test_subject.yaml";
  saveSubjectFile(path, s);
  EXPECT_TRUE(loadSubjectFile(path) == s);
  EXPECT_TRUE(resolveSubject(path.string()) == s);
  std::filesystem::remove(path);
}

TEST(SubjectYaml, AShortFileDerivesTheRestFromAnthropometry) {
  const HumanParams p = fromText(
      "sex: female\nbody_mass: 60\nheight: 1.65\nmuscles:\n  BRA: {max_isometric_force: 900}\n");
  HumanParams expected = makeSubjectFromAnthropometry(Sex::kFemale, 60, 1.65);
  expected.muscles[2].max_isometric_force = 900;
  EXPECT_TRUE(p == expected);
}

TEST(SubjectYaml, BadSubjectSpecificationsFailWithFileLineAndKey) {
  std::string m = errorOf([] { fromText("sex: male\nbody_mass: 70\nheight: 1.8\njoints:\n  elbow_flexion: {stifness: 2}\n"); });
  EXPECT_NE(m.find("subject.yaml:5:"), std::string::npos) << m;
  EXPECT_NE(m.find("joints.elbow_flexion.stifness"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;

  m = errorOf([] { fromText("sex: male\nbody_mass: 7000\nheight: 1.8\n"); });
  EXPECT_NE(m.find("subject.yaml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("body_mass"), std::string::npos) << m;
  EXPECT_NE(m.find("[20, 250] kg"), std::string::npos) << m;

  m = errorOf([] { fromText("sex: robot\nbody_mass: 70\nheight: 1.8\n"); });
  EXPECT_NE(m.find("male, female"), std::string::npos) << m;

  m = errorOf([] { fromText("sex: male\nbody_mass: 70\n"); });
  EXPECT_NE(m.find("missing required key 'height'"), std::string::npos) << m;

  m = errorOf([] { fromText("sex: male\nbody_mass: 70\nheight: 1.8\njoints:\n  pronation: {lower: 1, upper: 0.5}\n"); });
  EXPECT_NE(m.find("joints.pronation"), std::string::npos) << m;
  EXPECT_NE(m.find("must be < upper"), std::string::npos) << m;

  m = errorOf([] { fromText("sex: male\nbody_mass: 70\nheight: 1.8\nsegments:\n  hand: {mass: abc}\n"); });
  EXPECT_NE(m.find("segments.hand.mass"), std::string::npos) << m;

  m = errorOf([] { (void)resolveSubject("sample:x:1"); });
  EXPECT_NE(m.find("sample:SEED:INDEX"), std::string::npos) << m;
  m = errorOf([] { (void)resolveSubject("/nonexistent/subject.yaml"); });
  EXPECT_NE(m.find("not found"), std::string::npos) << m;
}

TEST(HumanReport, JsonHoldsTheSubjectsSegmentsAndMuscleMomentArms) {
  const HumanParams p = makeSubject("female05");
  const auto j = nlohmann::json::parse(formatHumanReport(p, true));
  EXPECT_DOUBLE_EQ(j["segments"]["forearm"]["mass"].get<double>(), p.forearm.mass);
  EXPECT_DOUBLE_EQ(j["segments"]["hand"]["length"].get<double>(), p.hand.length);
  EXPECT_DOUBLE_EQ(j["segments"]["upper_arm"]["com"][1].get<double>(), p.upper_arm.com[1]);
  EXPECT_DOUBLE_EQ(j["segments"]["upper_arm"]["inertia"][2].get<double>(), p.upper_arm.inertia[2]);
  // Moment arms at 90 deg, computed here through the builder.
  HumanOnlySystem sys(p);
  SimTK::State s = sys.makeState();
  exo::Vector5 q = exo::Vector5::Zero();
  q[3] = 1.5707963267948966;
  sys.handles().setJointAngles(s, q);
  sys.system().realize(s, SimTK::Stage::Position);
  const MomentArmMatrix r = sys.handles().calcMomentArms(s);
  for (int i = 0; i < kNumMuscles; ++i) {
    const auto& m = j["muscles"][kMuscleNames[static_cast<std::size_t>(i)]];
    const MuscleParams& mp = p.muscles[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(m["max_isometric_force"].get<double>(), mp.max_isometric_force * p.strength_factor);
    EXPECT_DOUBLE_EQ(m["optimal_fiber_length"].get<double>(), mp.optimal_fiber_length);
    EXPECT_DOUBLE_EQ(m["tendon_slack_length"].get<double>(), mp.tendon_slack_length);
    EXPECT_NEAR(m["elbow_moment_arm_90deg"].get<double>(), r(i, 3), 1e-15);
  }
  EXPECT_GT(j["muscles"]["BIClong"]["elbow_moment_arm_90deg"].get<double>(), 0.0);  // flexor
  EXPECT_LT(j["muscles"]["TRIlong"]["elbow_moment_arm_90deg"].get<double>(), 0.0);  // extensor
  const std::string text = formatHumanReport(p, false);
  for (const char* name : kMuscleNames) EXPECT_NE(text.find(name), std::string::npos) << name;
  EXPECT_NE(text.find("upper_arm"), std::string::npos);
}

#include "core/atomic_file.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_io.h"

namespace exo::human {
namespace {

TEST(SubjectYaml, SegmentMassPropertiesFromAMesh) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / fmt::format("exozero_meshseg_{}", ::getpid());
  fs::create_directories(dir);
  const Vector3 size(0.08, 0.26, 0.07), centre(0.0, -0.12, 0.0);
  const meshes::TriangleMesh box = meshes::makeBox({size});
  meshes::writeBinaryStl(dir / "forearm.stl", meshes::transformed(box, Matrix3::Identity(), centre), "box");
  writeFileAtomically(dir / "subject.yaml",
                      "sex: male\nbody_mass: 73\nheight: 1.741\n"
                      "segments:\n  forearm: {mesh: forearm.stl, density: 1060, length: 0.27}\n");
  const HumanParams p = loadSubjectFile(dir / "subject.yaml");
  const double m = 1060 * size.prod();
  EXPECT_NEAR(p.forearm.mass, m, 1e-6 * m);
  EXPECT_EQ(p.forearm.length, 0.27);
  EXPECT_LT((p.forearm.com - centre).norm(), 1e-7);
  EXPECT_NEAR(p.forearm.inertia[0], m / 12 * (size.y() * size.y() + size.z() * size.z()), 1e-8);
  // A mesh turned 30 deg about z: its principal axes are not the segment axes, refused.
  const Matrix3 R = Eigen::AngleAxisd(0.5236, Vector3::UnitZ()).toRotationMatrix();
  meshes::writeBinaryStl(dir / "turned.stl", meshes::transformed(box, R, centre), "turned box");
  writeFileAtomically(dir / "turned.yaml",
                      "sex: male\nbody_mass: 73\nheight: 1.741\n"
                      "segments:\n  forearm: {mesh: turned.stl, density: 1060}\n");
  try {
    loadSubjectFile(dir / "turned.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("turned.yaml:5:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("segments.forearm.mesh"), std::string::npos) << msg;
    EXPECT_NE(msg.find("principal axes must be the segment axes"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace exo::human
