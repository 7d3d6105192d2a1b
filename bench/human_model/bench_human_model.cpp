// Cost of the human arm in the world loop: dynamics evaluation, moment arms, one motor-control
// update (inverse dynamics + two-phase static optimisation), one 1 ms RK-Merson step.
#include <benchmark/benchmark.h>

#include "human_model/motor_control.h"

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
