#include "scenarios/run/episode.h"

#include <cmath>

#include "core/error.h"
#include "coupling/cuff_loads.h"

namespace exo::scenarios {

Episode::Episode(RunPlan plan) : m_plan(std::move(plan)), m_wall0(std::chrono::steady_clock::now()) {
  validate(m_plan);
  const RunPlan& p = m_plan;
  m_world = std::make_unique<coupling::World>(p.world);
  m_lastCommand.setZero(m_world->numExoJoints());
  if (p.human) {
    human::MotorControlParams mcp = p.human->motorControl;
    mcp.control_period = p.world.controlPeriod * p.human->commandEvery;
    m_human = std::make_unique<human::MotorController>(p.world.human, p.human->motion, mcp);
  }
  if (p.controller) {
    const ControllerPlan& c = *p.controller;
    m_result.controller = c.config.name;
    m_stack = c.custom ? control::buildControllerAround(c.custom, c.config, c.belief, p.world.controlPeriod,
                                                        p.policyPeriod)
                       : control::buildController(c.config, c.belief, p.world.controlPeriod, p.policyPeriod, c.policy);
    m_stack->controller().reset();
    m_result.gainSource = c.gainSource;
  } else {
    m_result.controller = "human_only";
  }
  m_result.withHuman = p.world.withHuman;
  m_result.comfort = p.comfort;
  m_result.faults = p.world.faults;
  m_result.exoRanges = p.world.exo.limits;
  for (const coupling::FaultSpec& f : p.world.faults) m_spasms = m_spasms || f.kind == coupling::FaultKind::kSpasm;
  ExoVector exoQ0 = p.exoQ0, exoQdot0 = p.exoQdot0;
  if (exoQ0.size() == 0 && p.world.withExo) {  // solved from the human's posture (setInitialState)
    m_result.initialPosture = m_world->fitExoPosture(p.q0, p.qdot0);
    exoQ0 = m_result.initialPosture->q;
    exoQdot0 = m_result.initialPosture->qdot;
  } else if (exoQ0.size() == 0) {
    exoQ0 = exoQdot0 = ExoVector::Zero(m_world->numExoJoints());  // no exo in the world
  }
  m_world->reset(exoQ0, exoQdot0, p.q0, p.qdot0,
                 p.human ? p.human->activations0 : human::MuscleVector::Zero(),
                 p.human ? p.human->torqueActivations0 : human::TorqueActuatorVector::Zero());

  RunLayout layout{m_result.controller, p.world.exo.jointNames, {}};
  if (p.world.withExo && p.world.withHuman)
    for (const auto& st : p.world.straps) layout.cuffNames.push_back(st.name), m_result.cuffFrames.push_back(st.exoFrame);
  m_result.series = RunSeries(layout);
  if (p.record) {
    m_recorder = std::make_unique<RunRecorder>(
        p.recording, layout, RunMetrics(layout, p.comfort, p.world.withHuman, p.world.faults, p.world.exo.limits),
        static_cast<std::size_t>(p.periods + 1));
    const std::size_t nc = layout.cuffNames.size();
    for (auto* v : {&m_sample.cuffForce, &m_sample.cuffForceG, &m_sample.cuffVelocityG}) v->resize(nc);
    m_sample.cuffPressure.resize(nc);
    m_sample.cuffShear.resize(nc);
    const auto rows = 6 * static_cast<Eigen::Index>(p.world.straps.size());
    m_Jstack.resize(rows, m_world->numExoJoints());
    m_Wstack.resize(rows);
  }
  beginInstant();
}

Episode::~Episode() = default;

void Episode::beginInstant() {
  const double t = m_world->time();
  for (std::size_t i = 0; i < m_plan.loads.size(); ++i) {
    const auto& f = m_plan.loads[i].force;
    m_world->setExternalForce(static_cast<int>(i), Vector3(f[0](t), f[1](t), f[2](t)));
  }
}

const Observation& Episode::observe() {
  if (!m_observed) {
    if (m_stack) m_world->observe(m_obs);
    else m_obs = Observation::zeros(m_world->numExoJoints());  // no exo: nothing measured
    m_observed = true;
  }
  return m_obs;
}

void Episode::record(double t, const ExoVector& u, const Observation& obs) {
  RunSample& x = m_sample;
  const coupling::TruthSnapshot& tr = m_world->truth();
  const bool withExo = m_stack != nullptr;
  x.k = m_k;
  x.hasGains = withExo && m_result.controller == "aitsmc";
  if (x.hasGains) {
    const control::ControllerDiagnostics& d = m_stack->controller().diagnostics();
    x.gainK1 = d.k1;
    x.gainK2 = d.k2;
    x.gainK3 = d.k3;
  }
  x.t = t;
  x.exoQ = tr.exoQ;  // human-only: no exo (zeros)
  if (m_human) {
    x.humanQ = tr.humanQ;
    x.desiredQ = m_plan.human->motion.evaluate(t).q;
  } else {  // exo alone: no human (zeros), the posture q(0) stands for the intended one
    x.humanQ = Vector5::Zero();
    x.desiredQ = m_plan.q0;
  }
  x.uCommand = u;
  x.tauTrue = tr.tauInt;  // zero without the exo
  x.tauMeasured = obs.tauInt;
  x.hasCuffs = withExo && m_human;
  if (x.hasCuffs) {
    for (std::size_t c = 0; c < tr.cuffs.size(); ++c) {
      const coupling::CuffWrench& w = tr.cuffs[c];
      x.cuffForce[c] = w.w_C.tail<3>();
      x.cuffForceG[c] = w.force_G;
      x.cuffVelocityG[c] = tr.cuffVelocityG[c];
      const coupling::StrapParams& sp = m_plan.world.straps[c];
      const coupling::CuffStress st = coupling::calcCuffStress(w.w_C, sp.contactWidth, sp.contactDiameter);
      x.cuffPressure[c] = st.pressure;
      x.cuffShear[c] = st.shear;
      const auto r = 6 * static_cast<Eigen::Index>(c);
      m_Jstack.middleRows<6>(r) = tr.cuffJacobians[c];
      m_Wstack.segment<3>(r) = w.torque_G;
      m_Wstack.segment<3>(r + 3) = w.force_G;
    }
    x.nullSpaceForce = coupling::calcNullSpaceWrenchNorm(m_Jstack, m_Wstack, coupling::kNullSpaceLengthScale);
  }
  if (m_human) {
    x.activationSq = tr.activations.squaredNorm();
    x.torqueActivationSq = tr.torqueActivations.squaredNorm();
    x.reserveSq = m_humanControls.reserve.squaredNorm();
    // The plan in force over the period that just ended (zero at t = 0).
    const human::StaticOptimizationResult& so = m_human->lastSolution();
    x.reserveTorque = so.reserve_torque.cwiseAbs().sum();
    x.humanTorque = so.actuator_torque.cwiseAbs().sum() + so.reserve_torque.cwiseAbs().sum();
  } else {
    x.activationSq = x.torqueActivationSq = x.reserveSq = x.reserveTorque = x.humanTorque = 0.0;
  }
}

void Episode::emit() {
  m_sample.uApplied = m_stack ? m_world->appliedExoTorque() : ExoVector::Zero(m_world->numExoJoints());
  m_recorder->add(m_sample);
}

void Episode::advance() {
  EXO_DEMAND(!m_finished, "Episode::advance after the end of the run");
  const Observation& obs = observe();
  const double t = m_world->time();
  ExoVector u = ExoVector::Zero(m_world->numExoJoints());
  // A missed control cycle (a fault): the controller does not run, the drives hold the last command.
  if (m_stack) u = m_world->faults().missedCycle(t) ? m_lastCommand : m_stack->controller().update(obs);
  m_lastCommand = u;
  if (m_recorder) record(t, u, obs);
  m_observed = false;
  if (m_k == m_plan.periods) {
    if (m_recorder) emit();
    m_finished = true;
    return;
  }
  if (m_stack) m_world->setExoCommand(u);
  if (m_human && m_plan.human->motorControlOn && m_k % m_plan.human->commandEvery == 0) {
    const coupling::TruthSnapshot& tr = m_world->truth();
    m_humanControls =
        m_human->update(human::ArmSensing{t, tr.humanQ, tr.humanQDot, tr.activations, tr.torqueActivations});
    m_world->setHumanControls(m_humanControls);
  }
  if (m_spasms) {  // a spasm (a fault): the burst of excitation over the motor plan's
    human::HumanControls c = m_humanControls;
    const bool on = m_world->faults().applySpasm(t, c);
    if (on || m_spasmOn) m_world->setHumanControls(c);
    m_spasmOn = on;
  }
  const coupling::StepStatus status = m_world->step();
  ++m_k;
  if (m_recorder) emit();
  if (status != coupling::StepStatus::kOk) {
    m_result.status = coupling::toString(status);
    m_result.message = m_world->statusMessage();
    m_finished = true;
    return;
  }
  // With injected faults the deviation is a result (the faults' intention_deviation), not the end of the run.
  if (m_human && m_result.faults.empty() && checkIntention()) return;
  beginInstant();
}

bool Episode::checkIntention() {
  const coupling::TruthSnapshot& tr = m_world->truth();
  const Vector5 dev = (tr.humanQ - m_plan.human->motion.evaluate(tr.t).q).cwiseAbs();
  int j = 0;
  if (dev.maxCoeff(&j) <= m_plan.humanDeviationLimit) return false;
  m_result.status = "human_off_intention";
  m_result.message = fmt::format(
      "the human left its intended motion at t = {:.3f} s: {} is {:.3f} rad from the intention "
      "(human.deviation_limit {} rad)", tr.t, kJointNames[static_cast<std::size_t>(j)], dev[j],
      m_plan.humanDeviationLimit);
  m_finished = true;
  return true;
}

RunResult Episode::takeResult() {
  if (m_recorder) {
    m_recorder->finish(m_result);
    m_recorder.reset();
  }
  if (m_stack) {
    const control::SafetyLayer& sl = m_stack->safety();
    m_result.safetyEvents = sl.events();
    m_result.safetyTransitions = sl.transitions();
    m_result.safetyMargins = sl.margins();
    m_result.safetyState = control::toString(sl.state());
  }
  if (m_stack && m_stack->safety().stop()) {
    m_result.stop = m_stack->safety().stop();
    if (m_result.status == "ok") {
      m_result.status = "safety_stop";
      m_result.message =
          fmt::format("protective stop at t = {:.3f} s: {}", m_result.stop->t, m_result.stop->cause);
    }
  }
  m_result.wallSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - m_wall0).count();
  return std::move(m_result);
}

RunResult runPlan(RunPlan plan) {
  Episode e(std::move(plan));
  while (!e.finished()) e.advance();
  return e.takeResult();
}

}  // namespace exo::scenarios
