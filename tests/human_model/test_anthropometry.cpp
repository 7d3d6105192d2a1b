// Anthropometry (de Leva 1996 Table 4), the Simbody builder and the joint-angle convention of
// docs/conventions.md, each checked against an independent computation.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "human_model/human_builder.h"
#include "core/error.h"
#include "human_model/human_params.h"

using namespace exo::human;

namespace {

// de Leva P. (1996) J Biomech 29(9):1223-1230, Table 4, typed again here (independent of the
// library's table): mass %, COM % from proximal, radii of gyration % (sagittal, transverse,
// longitudinal), mean segment length mm; sample stature mm.
struct Row { double mass, com, rs, rt, rl, len; };
struct Sexed { Row ua, fa, ha; double stature; };
const Sexed kMale{{2.71, 57.72, 28.5, 26.9, 15.8, 281.7}, {1.62, 45.74, 27.6, 26.5, 12.1, 268.9},
                  {0.61, 79.00, 62.8, 51.3, 40.1, 86.2}, 1741};
const Sexed kFemale{{2.55, 57.54, 27.8, 26.0, 14.8, 275.1}, {1.38, 45.59, 26.1, 25.7, 9.4, 264.3},
                    {0.56, 74.74, 53.1, 45.4, 33.5, 78.0}, 1735};

void expectSegment(const SegmentParams& s, const Row& r, double M, double H, double Href,
                   const char* what) {
  const double L = r.len / 1000 * H / (Href / 1000);
  const double m = r.mass / 100 * M;
  EXPECT_NEAR(s.length, L, 1e-9) << what;
  EXPECT_NEAR(s.mass, m, 1e-9) << what;
  EXPECT_NEAR(s.com[0], 0.0, 1e-9) << what;
  EXPECT_NEAR(s.com[1], -r.com / 100 * L, 1e-9) << what;
  EXPECT_NEAR(s.com[2], 0.0, 1e-9) << what;
  EXPECT_NEAR(s.inertia[0], m * std::pow(r.rs / 100 * L, 2), 1e-9) << what;  // sagittal -> x
  EXPECT_NEAR(s.inertia[1], m * std::pow(r.rl / 100 * L, 2), 1e-9) << what;  // long -> y
  EXPECT_NEAR(s.inertia[2], m * std::pow(r.rt / 100 * L, 2), 1e-9) << what;  // transverse -> z
}

// Body-fixed z, -x, y sequence of docs/conventions.md, as rotation matrices.
SimTK::Rotation conventionShoulder(double q0, double q1, double q2) {
  return SimTK::Rotation(q0, SimTK::ZAxis) * SimTK::Rotation(-q1, SimTK::XAxis) *
         SimTK::Rotation(q2, SimTK::YAxis);
}

double maxAbs(const SimTK::Mat33& m) {
  double x = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x = std::max(x, std::abs(m(i, j)));
  return x;
}

}  // namespace

TEST(Anthropometry, PresetSegmentsEqualDeLevaFractions) {
  struct P { const char* name; const Sexed* t; double M, H; };
  for (const P& p : {P{"male50", &kMale, 73.0, 1.741}, P{"female50", &kFemale, 61.99, 1.735},
                     P{"female05", &kFemale, 49.6, 1.528}, P{"male95", &kMale, 97.9, 1.866}}) {
    const HumanParams h = makeSubject(p.name);
    EXPECT_EQ(h.body_mass, p.M);
    EXPECT_EQ(h.height, p.H);
    expectSegment(h.upper_arm, p.t->ua, p.M, p.H, p.t->stature, p.name);
    expectSegment(h.forearm, p.t->fa, p.M, p.H, p.t->stature, p.name);
    expectSegment(h.hand, p.t->ha, p.M, p.H, p.t->stature, p.name);
  }
}

TEST(Anthropometry, UnknownPresetAndBadValuesFailWithTheFieldName) {
  try {
    makeSubject("male51");
    FAIL() << "no exception";
  } catch (const exo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("male51"), std::string::npos) << e.what();
  }
  HumanParams p = makeSubject("male50");
  p.upper_arm.mass = -1;
  try {
    validate(p);
    FAIL() << "no exception";
  } catch (const exo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("upper_arm.mass"), std::string::npos) << e.what();
  }
  p = makeSubject("male50");
  p.joints[1].upper = 1.6;
  EXPECT_THROW(validate(p), exo::Error);
}

TEST(HumanBuilder, BodiesCarryTheSubjectsMassProperties) {
  const HumanParams p = makeSubject("female05");
  HumanOnlySystem sys(p);
  SimTK::State s = sys.makeState();
  const auto& h = sys.handles();
  for (auto [idx, seg] : {std::pair{h.upper_arm, &p.upper_arm}, std::pair{h.forearm, &p.forearm},
                          std::pair{h.hand, &p.hand}}) {
    const SimTK::MassProperties mp = sys.matter().getMobilizedBody(idx).getBodyMassProperties(s);
    EXPECT_NEAR(mp.getMass(), seg->mass, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.getMassCenter()[k], seg->com[k], 1e-12);
    const SimTK::Inertia Ic = mp.calcCentralInertia();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(Ic.getMoments()[k], seg->inertia[k], 1e-12);
  }
}

TEST(HumanBuilder, JointAnglesRoundTripAndMatchTheConventionKinematics) {
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  const double Lu = p.upper_arm.length, Lf = p.forearm.length;
  const exo::Vector5 cases[] = {
      (exo::Vector5() << 0.7, 0, 0, 0, 0).finished(), (exo::Vector5() << 0, 0.6, 0, 0, 0).finished(),
      (exo::Vector5() << 0, 0, 0.5, 1.5707963267948966, 0).finished(),
      (exo::Vector5() << 0, 0, 0, 0, 0.8).finished(),
      (exo::Vector5() << 0.4, 0.9, -0.3, 1.1, -0.6).finished()};
  for (const exo::Vector5& q : cases) {
    SimTK::State s = sys.makeState();
    h.setJointAngles(s, q);
    const exo::Vector5 qd = (exo::Vector5() << 0.1, -0.2, 0.3, -0.4, 0.5).finished();
    h.setJointSpeeds(s, qd);
    EXPECT_LT((h.getJointAngles(s) - q).norm(), 1e-15);
    EXPECT_LT((h.getJointSpeeds(s) - qd).norm(), 1e-15);
    sys.system().realize(s, SimTK::Stage::Velocity);
    // Independent forward kinematics from the convention: R_GU = Rz(q0) Rx(-q1) Ry(q2);
    // forearm = R_GU Rz(q3); hand = forearm Ry(q4).
    const SimTK::Rotation R_GU = conventionShoulder(q[0], q[1], q[2]);
    const SimTK::Rotation R_GF = R_GU * SimTK::Rotation(q[3], SimTK::ZAxis);
    const SimTK::Rotation R_GH = R_GF * SimTK::Rotation(q[4], SimTK::YAxis);
    const SimTK::Vec3 elbow = R_GU * SimTK::Vec3(0, -Lu, 0);
    const SimTK::Vec3 wrist = elbow + R_GF * SimTK::Vec3(0, -Lf, 0);
    const auto& mU = sys.matter().getMobilizedBody(h.upper_arm);
    const auto& mF = sys.matter().getMobilizedBody(h.forearm);
    const auto& mH = sys.matter().getMobilizedBody(h.hand);
    EXPECT_LT(maxAbs(mU.getBodyRotation(s).asMat33() - R_GU.asMat33()), 1e-14);
    EXPECT_LT(maxAbs(mF.getBodyRotation(s).asMat33() - R_GF.asMat33()), 1e-14);
    EXPECT_LT(maxAbs(mH.getBodyRotation(s).asMat33() - R_GH.asMat33()), 1e-14);
    EXPECT_LT((mF.getBodyOriginLocation(s) - elbow).norm(), 1e-14);
    EXPECT_LT((mH.getBodyOriginLocation(s) - wrist).norm(), 1e-14);
  }
  // Signs spelled out (docs/conventions.md table): flexion raises the arm forward (+x),
  // abduction sideways (+z), internal rotation swings the flexed forearm medially (-z),
  // pronation turns the palm (normal -z at zero) backwards (-x).
  SimTK::State s = sys.makeState();
  auto elbowAt = [&](const exo::Vector5& q) {
    h.setJointAngles(s, q);
    sys.system().realize(s, SimTK::Stage::Position);
    return sys.matter().getMobilizedBody(h.forearm).getBodyOriginLocation(s);
  };
  EXPECT_GT(elbowAt((exo::Vector5() << 0.3, 0, 0, 0, 0).finished())[0], 0.05);
  EXPECT_GT(elbowAt((exo::Vector5() << 0, 0.3, 0, 0, 0).finished())[2], 0.05);
  h.setJointAngles(s, (exo::Vector5() << 0, 0, 0.4, 1.5707963267948966, 0).finished());
  sys.system().realize(s, SimTK::Stage::Position);
  EXPECT_LT(sys.matter().getMobilizedBody(h.hand).getBodyOriginLocation(s)[2], -0.05);
  h.setJointAngles(s, (exo::Vector5() << 0, 0, 0, 0, 0.5).finished());
  sys.system().realize(s, SimTK::Stage::Position);
  const SimTK::Vec3 palmNormal =
      sys.matter().getMobilizedBody(h.hand).getBodyRotation(s) * SimTK::Vec3(0, 0, -1);
  EXPECT_LT(palmNormal[0], -0.4);
}

TEST(HumanBuilder, InverseDynamicsHoldsTheArmAgainstGravityAsStaticsPredicts) {
  // Arm straight forward (flexion 90 deg): the shoulder must hold g * sum(m_i d_i), d_i the
  // horizontal distance of each COM from the shoulder; the elbow holds forearm + hand.
  const HumanParams p = makeSubject("male50");
  HumanOnlySystem sys(p);
  const auto& h = sys.handles();
  SimTK::State s = sys.makeState();
  h.setJointAngles(s, (exo::Vector5() << 1.5707963267948966, 0, 0, 0, 0).finished());
  sys.system().realize(s, SimTK::Stage::Velocity);
  const double g = 9.80665, Lu = p.upper_arm.length, Lf = p.forearm.length;
  const double dU = -p.upper_arm.com[1], dF = Lu - p.forearm.com[1], dH = Lu + Lf - p.hand.com[1];
  const exo::Vector5 tau = h.calcInverseDynamics(s, exo::Vector5::Zero());
  EXPECT_NEAR(tau[0], g * (p.upper_arm.mass * dU + p.forearm.mass * dF + p.hand.mass * dH), 1e-9);
  EXPECT_NEAR(tau[3], g * (p.forearm.mass * (dF - Lu) + p.hand.mass * (dH - Lu)), 1e-9);
  EXPECT_NEAR(tau[1], 0.0, 1e-9);
  EXPECT_NEAR(tau[4], 0.0, 1e-9);
  // And Simbody's forward dynamics with that torque supplied by the reserves (muscles at zero
  // activation, so only their passive forces act; those and the passive joints are cancelled)
  // gives zero acceleration: the inverse dynamics and the plant agree.
  HumanParams strong = p;
  strong.reserve_max_torque = 100;
  HumanOnlySystem sys2(strong);
  const auto& h2 = sys2.handles();
  SimTK::State s2 = sys2.makeState();
  h2.setJointAngles(s2, h.getJointAngles(s));
  sys2.system().realize(s2, SimTK::Stage::Velocity);
  const exo::Vector5 tauMuscle = h2.calcMomentArms(s2).transpose() * h2.calcMuscleForces(s2);
  HumanControls c;
  c.reserve = (tau - h2.calcPassiveJointTorques(s2) - tauMuscle) / strong.reserve_max_torque;
  ASSERT_LT(c.reserve.cwiseAbs().maxCoeff(), 1.0);
  h2.setControls(s2, c);
  sys2.system().realize(s2, SimTK::Stage::Acceleration);
  EXPECT_LT(s2.getUDot().normRMS(), 1e-9);
}

TEST(HumanBuilder, PassiveJointTorqueResistsBeyondTheRangeAndIsContinuousAtItsEdges) {
  JointParams j;
  j.lower = -0.5;
  j.upper = 1.0;
  j.stiffness = 2.0;
  j.rest = 0.2;
  j.damping = 0.3;
  j.limit_stiffness = 100.0;
  j.limit_damping = 2.0;
  EXPECT_NEAR(calcPassiveJointTorque(j, 0.7, 0.4), -2.0 * 0.5 - 0.3 * 0.4, 1e-15);
  // Continuous at both edges (the limit terms start at zero penetration).
  for (double edge : {j.lower, j.upper})
    EXPECT_NEAR(calcPassiveJointTorque(j, edge + 1e-12, 0.1), calcPassiveJointTorque(j, edge - 1e-12, 0.1), 1e-9);
  // 0.05 rad past the upper limit: extra -100 * 0.05 - 2 * qdot (damping fully ramped in).
  EXPECT_NEAR(calcPassiveJointTorque(j, 1.05, 0.1), -2.0 * 0.85 - 0.3 * 0.1 - 5.0 - 0.2, 1e-12);
  EXPECT_NEAR(calcPassiveJointTorque(j, -0.55, -0.1), -2.0 * -0.75 + 0.03 + 5.0 + 0.2, 1e-12);
}

// The world adds the exo and the human to one system: the human's handles must find their own
// mobilities, Z variables and controls wherever they sit. Two humans and a leading pendulum.
TEST(HumanBuilder, WorksInsideASharedSystemWithOtherBodiesAndForceElements) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::MobilizedBody::Pin other(matter.Ground(), SimTK::Transform(SimTK::Vec3(1, 0, 0)),
                                  SimTK::Body::Rigid(SimTK::MassProperties(
                                      2.0, SimTK::Vec3(0, -0.3, 0),
                                      SimTK::Inertia(0.2).shiftFromMassCenter(SimTK::Vec3(0, -0.3, 0), 2.0))),
                                  SimTK::Transform());
  const HumanParams pa = makeSubject("male95"), pb = makeSubject("female05");
  const HumanHandles a = addHumanToSystem(matter, forces, pa);
  const HumanHandles b = addHumanToSystem(matter, forces, pb);
  system.realizeTopology();
  SimTK::State s = system.getDefaultState();
  system.realizeModel(s);
  const exo::Vector5 qa = (exo::Vector5() << 0.3, 0.2, -0.1, 1.0, 0.4).finished();
  const exo::Vector5 qb = (exo::Vector5() << -0.2, 0.5, 0.3, 0.6, -0.3).finished();
  other.setOneQ(s, 0, 0.7);
  a.setJointAngles(s, qa);
  b.setJointAngles(s, qb);
  MuscleVector actA = MuscleVector::Constant(0.25), actB = MuscleVector::Constant(0.75);
  a.setMuscleActivations(s, actA);
  b.setMuscleActivations(s, actB);
  HumanControls ca, cb;
  ca.reserve[2] = 0.5;
  cb.reserve[2] = -0.25;
  a.setControls(s, ca);
  b.setControls(s, cb);
  EXPECT_EQ(a.getJointAngles(s), qa);
  EXPECT_EQ(b.getJointAngles(s), qb);
  EXPECT_EQ(a.getMuscleActivations(s), actA);
  EXPECT_EQ(b.getMuscleActivations(s), actB);
  EXPECT_EQ(a.getControls(s).reserve[2], 0.5);
  EXPECT_EQ(b.getControls(s).reserve[2], -0.25);
  system.realize(s, SimTK::Stage::Position);
  // Same moment arms and inverse dynamics as the human alone at the same posture.
  for (const auto& [h, p, q] : {std::tuple{&a, &pa, qa}, std::tuple{&b, &pb, qb}}) {
    HumanOnlySystem alone(*p);
    SimTK::State s1 = alone.makeState();
    alone.handles().setJointAngles(s1, q);
    alone.system().realize(s1, SimTK::Stage::Velocity);
    system.realize(s, SimTK::Stage::Velocity);
    EXPECT_LT((h->calcMomentArms(s) - alone.handles().calcMomentArms(s1)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((h->calcInverseDynamics(s, exo::Vector5::Ones()) -
               alone.handles().calcInverseDynamics(s1, exo::Vector5::Ones())).cwiseAbs().maxCoeff(), 1e-12);
  }
}
