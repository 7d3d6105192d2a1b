#include "coupling/stepper.h"

#include "coupling/rk2.h"

#include <algorithm>
#include <cmath>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cstdio>

#include "core/error.h"

namespace exo::coupling {

namespace {

class SimbodyStepper final : public Stepper {
 public:
  SimbodyStepper(const SimTK::MultibodySystem& sys, IntegratorKind kind, double accuracy) {
    switch (kind) {
      case IntegratorKind::kRungeKuttaMerson: m_i = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(sys); break;
      case IntegratorKind::kRungeKutta3: m_i = std::make_unique<SimTK::RungeKutta3Integrator>(sys); break;
      case IntegratorKind::kRungeKuttaFeldberg: m_i = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(sys); break;
      case IntegratorKind::kVerlet: m_i = std::make_unique<SimTK::VerletIntegrator>(sys); break;
      default: m_i = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(sys); break;
    }
    m_i->setAccuracy(accuracy);
    m_i->setAllowInterpolation(false);  // every step ends exactly on a control instant
  }
  void initialize(const SimTK::State& s) override {
    m_stepsBefore = steps();  // counts since construction, whatever initialize() resets
    m_evalsBefore = evaluations();
    m_i->initialize(s);
    m_i->resetAllStatistics();
    m_initialized = true;
  }
  SimTK::State& updState() override { return m_i->updAdvancedState(); }
  const SimTK::State& getState() const override { return m_i->getState(); }
  bool advanceTo(double t) override {
    // After initialize() the first stepTo() returns at the start without advancing: loop.
    // stepTo() returns after at most kStepsPerCall internal steps (a normal period takes one or
    // two), so a crawling integration is checked against the evaluation limit as it goes.
    m_i->setInternalStepLimit(kStepsPerCall);
    while (m_i->getTime() < t - 1e-12) {
      if (limitReached()) return false;
      const auto status = m_i->stepTo(t);
      if (status == SimTK::Integrator::EndOfSimulation || m_i->isSimulationOver())
        EXO_THROW("integrator stopped at t = {:.6f} s: {}", m_i->getTime(),
                  SimTK::Integrator::getTerminationReasonString(m_i->getTerminationReason()));
    }
    return true;
  }
  std::uint64_t steps() const override {
    return m_stepsBefore + (m_initialized ? static_cast<std::uint64_t>(m_i->getNumStepsTaken()) : 0);
  }
  std::uint64_t evaluations() const override {
    return m_evalsBefore + (m_initialized ? static_cast<std::uint64_t>(m_i->getNumRealizations()) : 0);
  }

 private:
  static constexpr int kStepsPerCall = 100;
  std::unique_ptr<SimTK::Integrator> m_i;
  std::uint64_t m_stepsBefore{0}, m_evalsBefore{0};  // counts of earlier initialize() calls
  bool m_initialized{false};
};

/// What the SUNDIALS steppers share: y = [q; u; z] of the Simbody state, the right-hand side
/// (Simbody's realize to Acceleration with this period's inputs), copies in and out.
/// One right-hand side for SUNDIALS: y into the state s (whose inputs are those of this period),
/// realised to Acceleration, its derivative into ydot. 0, or -1 (unrecoverable) on an error.
int evaluateRhs(const SimTK::MultibodySystem& sys, SimTK::State& s, double t, N_Vector y, N_Vector ydot) {
  try {
    s.setTime(t);
    const double* py = N_VGetArrayPointer(y);
    SimTK::Vector& Y = s.updY();
    for (int i = 0; i < Y.size(); ++i) Y[i] = py[i];
    sys.realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector& Yd = s.getYDot();
    double* pd = N_VGetArrayPointer(ydot);
    for (int i = 0; i < Yd.size(); ++i) pd[i] = Yd[i];
    return 0;
  } catch (const std::exception&) {
    return -1;  // unrecoverable
  }
}

class SundialsStepper : public Stepper {
 public:
  explicit SundialsStepper(const SimTK::MultibodySystem& sys) : m_sys(sys) {
    EXO_DEMAND(SUNContext_Create(nullptr, &m_ctx) == 0, "SUNContext_Create");
  }
  ~SundialsStepper() override {
    if (m_y) N_VDestroy(m_y);
    SUNContext_Free(&m_ctx);
  }
  SimTK::State& updState() override {
    m_dirty = true;
    return m_state;
  }
  const SimTK::State& getState() const override { return m_state; }
  std::uint64_t steps() const override { return m_steps; }
  std::uint64_t evaluations() const override { return m_evals; }

 protected:
  static int rhs(double t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<SundialsStepper*>(user);
    if (self->limitReached()) return -1;  // unrecoverable: advanceTo reports the limit
    ++self->m_evals;
    self->m_work = self->m_state;  // the inputs (discrete variables) of this period
    return evaluateRhs(self->m_sys, self->m_work, t, y, ydot);
  }
  /// SUNDIALS' error handler: quiet when the right-hand side refused an evaluation for the
  /// evaluation limit (advanceTo reports that as a status), SUNDIALS' own message otherwise.
  static void errorHandler(int, const char* module, const char* function, char* msg, void* user) {
    if (static_cast<SundialsStepper*>(user)->limitReached()) return;
    std::fprintf(stderr, "[%s ERROR] %s: %s\n", module, function, msg);
  }
  /// Takes the state, allocates y on first use; returns true the first time.
  bool takeState(const SimTK::State& s) {
    m_state = s;
    m_sys.realize(m_state, SimTK::Stage::Acceleration);
    m_dirty = true;
    if (m_y) return false;
    m_y = N_VNew_Serial(m_state.getNY(), m_ctx);
    copyIn();
    return true;
  }
  void copyIn() {
    double* p = N_VGetArrayPointer(m_y);
    const SimTK::Vector& Y = m_state.getY();
    for (int i = 0; i < Y.size(); ++i) p[i] = Y[i];
  }
  void copyOut(double t) {
    m_state.setTime(t);
    const double* p = N_VGetArrayPointer(m_y);
    SimTK::Vector& Y = m_state.updY();
    for (int i = 0; i < Y.size(); ++i) Y[i] = p[i];
    m_sys.realize(m_state, SimTK::Stage::Acceleration);
    m_dirty = true;  // the next advance follows an input change
  }

  const SimTK::MultibodySystem& m_sys;
  SUNContext m_ctx{nullptr};
  N_Vector m_y{nullptr};
  SimTK::State m_state, m_work;
  bool m_dirty{true};
  std::uint64_t m_steps{0}, m_evals{0};
};

/// CVODE: BDF with a dense Newton solver (finite-difference Jacobian) or Adams with fixed-point
/// iteration. The inputs change every control period (a discontinuity), so each advance restarts
/// CVODE (CVodeReInit) from the current state.
class CvodeStepper final : public SundialsStepper {
 public:
  CvodeStepper(const SimTK::MultibodySystem& sys, bool bdf, double accuracy)
      : SundialsStepper(sys), m_bdf(bdf), m_tol(accuracy) {}
  ~CvodeStepper() override {
    if (m_mem) CVodeFree(&m_mem);
    if (m_ls) SUNLinSolFree(m_ls);
    if (m_A) SUNMatDestroy(m_A);
    if (m_nls) SUNNonlinSolFree(m_nls);
  }
  void initialize(const SimTK::State& s) override {
    if (!takeState(s)) return;
    const int n = m_state.getNY();
    m_mem = CVodeCreate(m_bdf ? CV_BDF : CV_ADAMS, m_ctx);
    check(CVodeInit(m_mem, &SundialsStepper::rhs, m_state.getTime(), m_y), "CVodeInit");
    check(CVodeSetUserData(m_mem, static_cast<SundialsStepper*>(this)), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(m_mem, &SundialsStepper::errorHandler, static_cast<SundialsStepper*>(this)),
          "CVodeSetErrHandlerFn");
    check(CVodeSStolerances(m_mem, m_tol, m_tol), "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(m_mem, 100000), "CVodeSetMaxNumSteps");
    if (m_bdf) {
      m_A = SUNDenseMatrix(n, n, m_ctx);
      m_ls = SUNLinSol_Dense(m_y, m_A, m_ctx);
      check(CVodeSetLinearSolver(m_mem, m_ls, m_A), "CVodeSetLinearSolver");
    } else {
      m_nls = SUNNonlinSol_FixedPoint(m_y, 0, m_ctx);
      check(CVodeSetNonlinearSolver(m_mem, m_nls), "CVodeSetNonlinearSolver");
    }
  }
  bool advanceTo(double t) override {
    if (limitReached()) return false;
    if (m_dirty) {  // inputs or state changed: restart the multistep history
      copyIn();
      check(CVodeReInit(m_mem, m_state.getTime(), m_y), "CVodeReInit");
      m_dirty = false;
    }
    check(CVodeSetStopTime(m_mem, t), "CVodeSetStopTime");
    double tret = m_state.getTime();
    while (tret < t - 1e-12) {
      const int flag = CVode(m_mem, t, m_y, &tret, CV_NORMAL);
      if (flag < 0 && limitReached()) return false;  // state left at the period start
      if (flag < 0) EXO_THROW("CVODE failed at t = {:.6f} s (flag {})", tret, flag);
    }
    long nst = 0;
    CVodeGetNumSteps(m_mem, &nst);  // since the last ReInit, which zeroes it
    m_steps += static_cast<std::uint64_t>(nst);
    copyOut(t);
    return true;
  }

 private:
  static void check(int flag, const char* what) {
    EXO_THROW_UNLESS(flag >= 0, "CVODE: {} failed (flag {})", what, flag);
  }
  bool m_bdf;
  double m_tol;
  void* m_mem{nullptr};
  SUNMatrix m_A{nullptr};
  SUNLinearSolver m_ls{nullptr};
  SUNNonlinearSolver m_nls{nullptr};
};

/// ARKODE's explicit Runge-Kutta stepper (ERKStep, adaptive, order 4 by default), restarted at
/// every control period like CVODE.
class ArkodeErkStepper final : public SundialsStepper {
 public:
  ArkodeErkStepper(const SimTK::MultibodySystem& sys, double accuracy)
      : SundialsStepper(sys), m_tol(accuracy) {}
  ~ArkodeErkStepper() override {
    if (m_mem) ERKStepFree(&m_mem);
  }
  void initialize(const SimTK::State& s) override {
    if (!takeState(s)) return;
    m_mem = ERKStepCreate(&SundialsStepper::rhs, m_state.getTime(), m_y, m_ctx);
    EXO_THROW_UNLESS(m_mem != nullptr, "ARKODE: ERKStepCreate failed");
    check(ERKStepSetUserData(m_mem, static_cast<SundialsStepper*>(this)), "ERKStepSetUserData");
    check(ERKStepSetErrHandlerFn(m_mem, &SundialsStepper::errorHandler, static_cast<SundialsStepper*>(this)),
          "ERKStepSetErrHandlerFn");
    check(ERKStepSStolerances(m_mem, m_tol, m_tol), "ERKStepSStolerances");
    check(ERKStepSetMaxNumSteps(m_mem, 100000), "ERKStepSetMaxNumSteps");
  }
  bool advanceTo(double t) override {
    if (limitReached()) return false;
    if (m_dirty) {
      copyIn();
      check(ERKStepReInit(m_mem, &SundialsStepper::rhs, m_state.getTime(), m_y), "ERKStepReInit");
      m_dirty = false;
    }
    check(ERKStepSetStopTime(m_mem, t), "ERKStepSetStopTime");
    double tret = m_state.getTime();
    while (tret < t - 1e-12) {
      const int flag = ERKStepEvolve(m_mem, t, m_y, &tret, ARK_NORMAL);
      if (flag < 0 && limitReached()) return false;  // state left at the period start
      if (flag < 0) EXO_THROW("ARKODE failed at t = {:.6f} s (flag {})", tret, flag);
    }
    long nst = 0;
    ERKStepGetNumSteps(m_mem, &nst);  // since the last ReInit, which zeroes it
    m_steps += static_cast<std::uint64_t>(nst);
    copyOut(t);
    return true;
  }

 private:
  static void check(int flag, const char* what) {
    EXO_THROW_UNLESS(flag >= 0, "ARKODE: {} failed (flag {})", what, flag);
  }
  double m_tol;
  void* m_mem{nullptr};
};

/// An explicit two-stage Runge-Kutta method on the Simbody state y = [q; u; z] that takes the
/// whole advance (the zero-order-hold period) as one step whenever it can: k1 = f(t, y),
/// k2 = f(t + c h, y + c h k1), y+ = y + h (b1 k1 + b2 k2), second order for b1 + b2 = 1,
/// b2 c = 1/2 (Heun: c = 1, b = (1/2, 1/2); explicit midpoint: c = 1/2, b = (0, 1)). The
/// embedded Euler solution y + h k1 gives a free error estimate e = h b2 (k2 - k1); a step is
/// accepted when max_i |e_i| / (accuracy max(1, |y_i|)) <= 1, else the period is crossed in
/// smaller steps (a stiff episode: a joint in its limit damping, a protective stop), so the
/// scheme never goes unstable silently. In the common case: one step and exactly two dynamics
/// evaluations per period, and the end state is left at Stage::Time: the world realises it to
/// Velocity for its truth snapshot, and the next step's first evaluation reuses those
/// kinematics (the inputs are discrete variables at Stage::Dynamics). No allocation per step.
class Rk2Stepper final : public Stepper {
 public:
  Rk2Stepper(const SimTK::MultibodySystem& sys, double c, double b2, double accuracy)
      : m_sys(sys), m_scheme{c, b2, accuracy, c == 1.0 ? "heun" : "midpoint"} {}
  void initialize(const SimTK::State& s) override {
    m_state = s;
    m_sys.realize(m_state, SimTK::Stage::Time);
    const int n = m_state.getNY();
    for (SimTK::Vector* v : {&m_y, &m_w.y0, &m_w.y1, &m_w.k1, &m_w.k2, &m_w.ytmp}) v->resize(n);
  }
  SimTK::State& updState() override { return m_state; }
  const SimTK::State& getState() const override { return m_state; }
  bool advanceTo(double t) override {
    double time = m_state.getTime();
    m_y = m_state.getY();
    auto rhs = [this](double ti, const SimTK::Vector& y, SimTK::Vector& ydot) {
      m_state.updY() = y;
      m_state.setTime(ti);
      m_sys.realize(m_state, SimTK::Stage::Acceleration);
      ydot = m_state.getYDot();
    };
    const bool done = rk2Advance(m_scheme, t, time, m_y, m_w, rhs, [this] { return limitReached(); }, m_evals, m_steps);
    m_state.updY() = m_y;
    m_state.setTime(time);
    return done;
  }
  std::uint64_t steps() const override { return m_steps; }
  std::uint64_t evaluations() const override { return m_evals; }

 private:
  const SimTK::MultibodySystem& m_sys;
  Rk2Scheme m_scheme;
  SimTK::State m_state;
  SimTK::Vector m_y;
  Rk2Work<SimTK::Vector> m_w;
  std::uint64_t m_steps{0}, m_evals{0};
};

/// ARKODE's ERKStep with one fixed step per advance (the control period) and the Heun-Euler
/// table (2 stages, order 2, its embedding unused): a one-step method, so the reset at every
/// input change costs nothing but bookkeeping. The right-hand side works on the stepper's own
/// state (no State copy per evaluation); the end state is left at Stage::Time.
class ArkodeFixedStepper final : public Stepper {
 public:
  explicit ArkodeFixedStepper(const SimTK::MultibodySystem& sys) : m_sys(sys) {
    EXO_DEMAND(SUNContext_Create(nullptr, &m_ctx) == 0, "SUNContext_Create");
  }
  ~ArkodeFixedStepper() override {
    if (m_mem) ERKStepFree(&m_mem);
    if (m_y) N_VDestroy(m_y);
    SUNContext_Free(&m_ctx);
  }
  void initialize(const SimTK::State& s) override {
    m_state = s;
    m_sys.realize(m_state, SimTK::Stage::Time);
    if (!m_y) {
      m_y = N_VNew_Serial(m_state.getNY(), m_ctx);
      copyIn();
      m_mem = ERKStepCreate(&ArkodeFixedStepper::rhs, m_state.getTime(), m_y, m_ctx);
      EXO_THROW_UNLESS(m_mem != nullptr, "ARKODE: ERKStepCreate failed");
      check(ERKStepSetUserData(m_mem, this), "ERKStepSetUserData");
      check(ERKStepSetTableNum(m_mem, ARKODE_HEUN_EULER_2_1_2), "ERKStepSetTableNum");
    }
  }
  SimTK::State& updState() override { return m_state; }
  const SimTK::State& getState() const override { return m_state; }
  bool advanceTo(double t) override {
    const double t0 = m_state.getTime();
    if (t - t0 <= 1e-12) return true;
    if (limitReached()) return false;
    copyIn();
    check(ERKStepReset(m_mem, t0, m_y), "ERKStepReset");
    check(ERKStepSetFixedStep(m_mem, t - t0), "ERKStepSetFixedStep");
    check(ERKStepSetStopTime(m_mem, t), "ERKStepSetStopTime");
    double tret = t0;
    const int flag = ERKStepEvolve(m_mem, t, m_y, &tret, ARK_NORMAL);
    if (flag < 0) EXO_THROW("ARKODE failed at t = {:.6f} s (flag {})", tret, flag);
    ++m_steps;
    // Back into the state: y at t, inputs (discrete variables) untouched.
    const double* p = N_VGetArrayPointer(m_y);
    SimTK::Vector& Y = m_state.updY();
    for (int i = 0; i < Y.size(); ++i) Y[i] = p[i];
    m_state.setTime(t);
    return true;
  }
  std::uint64_t steps() const override { return m_steps; }
  std::uint64_t evaluations() const override { return m_evals; }

 private:
  static int rhs(double t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<ArkodeFixedStepper*>(user);
    ++self->m_evals;
    return evaluateRhs(self->m_sys, self->m_state, t, y, ydot);  // on the stepper's own state
  }
  void copyIn() {
    double* p = N_VGetArrayPointer(m_y);
    const SimTK::Vector& Y = m_state.getY();
    for (int i = 0; i < Y.size(); ++i) p[i] = Y[i];
  }
  static void check(int flag, const char* what) {
    EXO_THROW_UNLESS(flag >= 0, "ARKODE: {} failed (flag {})", what, flag);
  }
  const SimTK::MultibodySystem& m_sys;
  SUNContext m_ctx{nullptr};
  N_Vector m_y{nullptr};
  void* m_mem{nullptr};
  SimTK::State m_state;
  std::uint64_t m_steps{0}, m_evals{0};
};

}  // namespace

std::unique_ptr<Stepper> makeStepper(const SimTK::MultibodySystem& sys, IntegratorKind kind,
                                     double accuracy) {
  if (kind == IntegratorKind::kArkodeErk) return std::make_unique<ArkodeErkStepper>(sys, accuracy);
  if (kind == IntegratorKind::kArkodeHeun) return std::make_unique<ArkodeFixedStepper>(sys);
  if (kind == IntegratorKind::kHeun) return std::make_unique<Rk2Stepper>(sys, 1.0, 0.5, accuracy);
  if (kind == IntegratorKind::kMidpoint) return std::make_unique<Rk2Stepper>(sys, 0.5, 1.0, accuracy);
  if (kind == IntegratorKind::kCvodeBdf || kind == IntegratorKind::kCvodeAdams)
    return std::make_unique<CvodeStepper>(sys, kind == IntegratorKind::kCvodeBdf, accuracy);
  return std::make_unique<SimbodyStepper>(sys, kind, accuracy);
}

}  // namespace exo::coupling
