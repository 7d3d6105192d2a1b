// Cost of the human arm in the world loop: dynamics evaluation, moment arms, one motor-control
// update (inverse dynamics + two-phase static optimisation), one 1 ms RK-Merson step; the six
// muscles' force law with the rigid and the compliant tendon (the fibre-tendon equilibrium).
#include <benchmark/benchmark.h>

#include "human_model/arm_dynamics.h"
#include "human_model/motor_control.h"
#include "human_model/muscle_model.h"

using namespace exo::human;

namespace {

exo::Vector5 posture() {
  exo::Vector5 q;
  q << 0.5, 0.3, 0.1, 1.2, 0.2;
  return q;
}

void BM_RealizeAcceleration(benchmark::State& st) {
  HumanOnlySystem sys(makeSubject("male50"));
  SimTK::State s = sys.makeState();
  sys.handles().setJointAngles(s, posture());
  for (auto _ : st) {
    s.invalidateAllCacheAtOrAbove(SimTK::Stage::Position);
    sys.system().realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getUDot()[0]);
  }
}
BENCHMARK(BM_RealizeAcceleration);

void BM_MomentArms(benchmark::State& st) {
  HumanOnlySystem sys(makeSubject("male50"));
  SimTK::State s = sys.makeState();
  sys.handles().setJointAngles(s, posture());
  sys.system().realize(s, SimTK::Stage::Position);
  for (auto _ : st) benchmark::DoNotOptimize(sys.handles().calcMomentArms(s)(0, 3));
}
BENCHMARK(BM_MomentArms);

void BM_MotorControllerUpdate(benchmark::State& st) {
  const HumanParams p = makeSubject("male50");
  MotorController mc(p, IntendedMotion(posture()).reach(posture() * 0.5, 1.0).hold(1e6));
  double t = 0;
  for (auto _ : st) {
    t += 0.001;
    ArmSensing in{t, posture(), exo::Vector5::Zero(), MuscleVector::Constant(0.1),
                  TorqueActuatorVector::Zero()};
    benchmark::DoNotOptimize(mc.update(in).muscle_excitation[0]);
  }
}
BENCHMARK(BM_MotorControllerUpdate);

void BM_MotorControllerUpdateCompliantTendon(benchmark::State& st) {
  HumanParams p = makeSubject("male50");
  p.tendon = TendonModel::kCompliant;
  MotorController mc(p, IntendedMotion(posture()).reach(posture() * 0.5, 1.0).hold(1e6));
  double t = 0;
  for (auto _ : st) {
    t += 0.001;
    ArmSensing in{t, posture(), exo::Vector5::Zero(), MuscleVector::Constant(0.1),
                  TorqueActuatorVector::Zero()};
    benchmark::DoNotOptimize(mc.update(in).muscle_excitation[0]);
  }
}
BENCHMARK(BM_MotorControllerUpdateCompliantTendon);

// The six muscles' kinematics and force factors at the posture, moving at 0.2 l0/s, at the
// activations of the holding solution (what one dynamics evaluation of the world asks for).
void muscleForces(benchmark::State& st, TendonModel tendon) {
  HumanParams p = makeSubject("male50");
  p.tendon = tendon;
  ArmDynamics arm(p);
  arm.setConfiguration(posture(), exo::Vector5::Zero());
  const MuscleVector L = arm.calcMuscleLengths();
  const MuscleVector a = MotorController(p, IntendedMotion(posture())).holdingSolution(posture()).muscle_activation;
  int k = 0;
  for (auto _ : st) {
    const double d = (++k % 2 ? 1e-9 : -1e-9);  // every call at a length other than the last
    double sum = 0;
    for (int i = 0; i < kNumMuscles; ++i) {
      const MuscleParams& m = p.muscles[static_cast<std::size_t>(i)];
      const MuscleKinematics mk = calcMuscleKinematics(tendon, m, p.curves, arm.model().max_force[i], L[i] + d,
                                                       0.2 * m.optimal_fiber_length, a[i]);
      sum += a[i] * mk.active_factor + mk.passive_force;
    }
    benchmark::DoNotOptimize(sum);
  }
}
void BM_SixMusclesRigidTendon(benchmark::State& st) { muscleForces(st, TendonModel::kRigid); }
void BM_SixMusclesCompliantTendon(benchmark::State& st) { muscleForces(st, TendonModel::kCompliant); }
BENCHMARK(BM_SixMusclesRigidTendon);
BENCHMARK(BM_SixMusclesCompliantTendon);

void BM_OneMillisecondStep(benchmark::State& st) {
  HumanOnlySystem sys(makeSubject("male50"));
  SimTK::State s = sys.makeState();
  sys.handles().setJointAngles(s, posture());
  SimTK::RungeKuttaMersonIntegrator integ(sys.system());
  integ.setAccuracy(1e-5);
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(s);
  double t = 0;
  for (auto _ : st) {
    t += 0.001;
    while (ts.getState().getTime() < t - 1e-12) ts.stepTo(t);
  }
}
BENCHMARK(BM_OneMillisecondStep);

}  // namespace

BENCHMARK_MAIN();
