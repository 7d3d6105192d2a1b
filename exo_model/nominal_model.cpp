#include "exo_model/nominal_model.h"

#include <cmath>

#include "core/error.h"
#include "exo_model/exo_builder.h"

namespace exo {

NominalModelErrors defaultNominalModelErrors() {
  NominalModelErrors e;
  e.massError = -0.08;
  e.comError = 0.05;
  e.frictionError = -0.30;
  e.armatureError = -0.10;
  e.upperArmLengthError = 0.005;
  e.forearmLengthError = -0.005;
  e.jointOffset.resize(kNumJoints);
  e.jointOffset << 0.005, -0.006, 0.008, -0.005, 0.010;
  return e;
}

void validate(const NominalModelErrors& e) {
  auto relative = [](double x, const char* key) {
    EXO_THROW_UNLESS(std::isfinite(x) && x > -0.9 && x < 10.0, "nominal_model_errors.{} must be in (-0.9, 10), got {}",
                     key, x);
  };
  relative(e.massError, "mass");
  relative(e.comError, "com");
  relative(e.frictionError, "friction");
  relative(e.armatureError, "armature");
  EXO_THROW_UNLESS(std::isfinite(e.upperArmLengthError) && std::abs(e.upperArmLengthError) <= 0.05 &&
                       std::isfinite(e.forearmLengthError) && std::abs(e.forearmLengthError) <= 0.05,
                   "nominal_model_errors.upper_arm_length / forearm_length must be in [-0.05, 0.05] m, got {} / {}",
                   e.upperArmLengthError, e.forearmLengthError);
  EXO_THROW_UNLESS(e.jointOffset.allFinite() && (e.jointOffset.size() == 0 || e.jointOffset.cwiseAbs().maxCoeff() <= 0.1),
                   "nominal_model_errors.joint_offset must be in [-0.1, 0.1] rad");
  for (double s : e.linkScale)
    EXO_THROW_UNLESS(std::isfinite(s) && s > 0, "nominal model link scale must be > 0, got {}", s);
}

namespace {

/// Moves the distal end of a link by dL along it and scales the COM coordinate along the link.
void scaleAlong(LinkInertia& L, int axis, double oldLength, double newLength) {
  L.com[axis] *= newLength / oldLength;
}

void applyLengthErrors(ExoParams& p, double dUpper, double dFore) {
  if (dUpper == 0.0 && dFore == 0.0) return;
  EXO_THROW_UNLESS(p.preset != KinematicPreset::kUrdf,
                   "nominal_model_errors.upper_arm_length and forearm_length do not apply to a URDF exo (it has no "
                   "named segment lengths): expected 0, got {} and {} m",
                   dUpper, dFore);
  if (p.preset == KinematicPreset::kAnatomical) {
    // The elbow sits at -upperArmLength on link 2's y; links 3 and 4 hang from it, the handle and
    // end effector at -(forearmLength + handleOffset) on link 4 (exo_params.cpp).
    const double Lu = p.upperArmLength, Lf = p.forearmLength;
    p.upperArmLength = Lu + dUpper;
    p.forearmLength = Lf + dFore;
    scaleAlong(p.links[2], 1, Lu, p.upperArmLength);
    scaleAlong(p.links[3], 1, Lf, p.forearmLength);
    scaleAlong(p.links[4], 1, Lf, p.forearmLength);
    for (ExoFrameSpec& f : p.frames)
      if (f.link == 4) f.p_L[1] -= dFore;
  } else {
    // Seed-dh: `link` (eq. 5) is the upper arm, `fullarm` (eq. 7) the forearm; COMs at mid-length.
    SeedDhLengths& d = p.seedDh;
    scaleAlong(p.links[2], 2, d.link, d.link + dUpper);
    scaleAlong(p.links[4], 2, d.fullarm, d.fullarm + dFore);
    d.link += dUpper;
    d.fullarm += dFore;
  }
}

}  // namespace

ExoParams perturbParams(const ExoParams& truth, const NominalModelErrors& errors) {
  validate(errors);
  ExoParams p = truth;
  EXO_THROW_UNLESS((errors.jointOffset.size() == 0 || errors.jointOffset.size() == truth.numJoints()) &&
                       (errors.linkScale.empty() || errors.linkScale.size() == truth.links.size()),
                   "the nominal model's joint offsets and link scales must be empty or have one entry per exo joint ({})",
                   truth.numJoints());
  for (int i = 0; i < truth.numJoints(); ++i) {
    LinkInertia& L = p.links[static_cast<std::size_t>(i)];
    const double scale =
        (1.0 + errors.massError) * (errors.linkScale.empty() ? 1.0 : errors.linkScale[static_cast<std::size_t>(i)]);
    L.mass *= scale;
    L.inertiaCom *= scale;
    L.com *= 1.0 + errors.comError;
    ActuatorParams& a = p.actuators[static_cast<std::size_t>(i)];
    a.viscous *= 1.0 + errors.frictionError;
    a.coulomb *= 1.0 + errors.frictionError;
    a.rotorInertia *= 1.0 + errors.armatureError;
  }
  applyLengthErrors(p, errors.upperArmLengthError, errors.forearmLengthError);
  if (errors.jointOffset.size() > 0) p.jointOffset += errors.jointOffset;
  validate(p);
  return p;
}

const char* toString(NominalBackend b) {
  return b == NominalBackend::kSimbody ? "simbody" : "recursive";
}

struct NominalModel::Impl {
  ExoParams params;     // the perturbed parameters the controller believes in
  ExoVector armature;     // diag of the reflected rotor inertias
  NominalBackend backend{NominalBackend::kRecursive};
  ExoSerialChain chain;  // kRecursive: the links, armature included
  std::unique_ptr<ExoSystem> sys;  // kSimbody
  mutable SimTK::State state;
  SimTK::Vector_<SimTK::SpatialVec> noBodyForces;
  SimTK::Vector zeroMobility;
  // Scratch of residual(), allocated once (a model is used by one thread at a time).
  mutable SimTK::Vector_<SimTK::SpatialVec> gravityForces;
  mutable SimTK::Vector udot, f;

  // Controllers ask for several terms at the same (q, q') each control period: only touch the
  // State (which invalidates Simbody's cache) when the configuration changes.
  mutable ExoVector lastQ, lastQdot;  // NaN: none yet
  void setState(const ExoVector& q, const ExoVector& qdot, SimTK::Stage stage) const {
    if (!(q == lastQ)) {
      sys->exo().setQ(state, q);
      lastQ = q;
    }
    if (!(qdot == lastQdot)) {
      sys->exo().setQDot(state, qdot);
      lastQdot = qdot;
    }
    sys->system().realize(state, stage);
  }

  /// Gravity as body forces at the body origins (ground frame): F = m g at the COM.
  const SimTK::Vector_<SimTK::SpatialVec>& gravityBodyForces() const {
    const auto& matter = sys->matter();
    SimTK::Vector_<SimTK::SpatialVec>& F = gravityForces;
    F.resize(matter.getNumBodies());
    F.setToZero();
    const SimTK::Vec3 g = toVec3(params.gravity);
    for (int i = 0; i < params.numJoints(); ++i) {
      const auto& mb = sys->exo().link(i);
      const double m = params.links[static_cast<std::size_t>(i)].mass;
      const SimTK::Vec3 r = mb.getBodyRotation(state) * toVec3(params.links[static_cast<std::size_t>(i)].com);
      F[mb.getMobilizedBodyIndex()] = SimTK::SpatialVec(r % (m * g), m * g);
    }
    return F;
  }

  ExoVector residual(const ExoVector& qddot, bool gravity) const {
    udot.resize(sys->matter().getNumMobilities());
    udot.setToZero();
    const auto idx = sys->exo().uIndices(state);
    for (int i = 0; i < params.numJoints(); ++i) udot[idx[static_cast<std::size_t>(i)]] = qddot[i];
    sys->matter().calcResidualForceIgnoringConstraints(
        state, zeroMobility, gravity ? gravityBodyForces() : noBodyForces, udot, f);
    ExoVector out(params.numJoints());
    for (int i = 0; i < params.numJoints(); ++i) out[i] = f[idx[static_cast<std::size_t>(i)]];
    return out;
  }
};

NominalModel::NominalModel(const ExoParams& params, const NominalModelErrors& errors, NominalBackend backend)
    : m_impl(std::make_unique<Impl>()) {
  Impl& d = *m_impl;
  d.params = perturbParams(params, errors);
  d.backend = backend;
  const int n = params.numJoints();
  d.armature.resize(n);
  d.lastQ.setConstant(n, std::nan(""));
  d.lastQdot.setConstant(n, std::nan(""));
  for (int i = 0; i < n; ++i) d.armature[i] = d.params.armature(i);
  // The private system: rigid links only. Rotors are added analytically (armature), friction and
  // stops are not part of M, C, G.
  ExoParams rigid = d.params;
  rigid.friction = false;
  rigid.jointStops = false;
  rigid.reflectedInertia = false;
  d.sys = std::make_unique<ExoSystem>(rigid);
  if (backend == NominalBackend::kRecursive) {
    // The chain takes the Pins' frames from the Simbody system once; nothing Simbody runs later.
    d.chain = d.sys->exo().makeSerialChain(false);
    std::vector<RevoluteJointSpec> joints(d.chain.joints().begin(), d.chain.joints().end());
    for (int i = 0; i < n; ++i) joints[static_cast<std::size_t>(i)].armature = d.armature[i];
    d.chain = ExoSerialChain(joints, d.params.gravity);
    d.sys.reset();
    return;
  }
  d.state = d.sys->defaultState();
  d.noBodyForces.resize(d.sys->matter().getNumBodies());
  d.noBodyForces.setToZero();
  d.zeroMobility.resize(d.sys->matter().getNumMobilities());
  d.zeroMobility.setToZero();
}

NominalModel::~NominalModel() = default;
NominalModel::NominalModel(NominalModel&&) noexcept = default;
NominalModel& NominalModel::operator=(NominalModel&&) noexcept = default;

const ExoParams& NominalModel::params() const { return m_impl->params; }
NominalBackend NominalModel::backend() const { return m_impl->backend; }

ExoVector NominalModel::calcGravity(const ExoVector& q) const {
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcGravity(q);
  m_impl->setState(q, ExoVector::Zero(q.size()), SimTK::Stage::Velocity);
  return m_impl->residual(ExoVector::Zero(q.size()), true);
}

ExoVector NominalModel::calcCoriolis(const ExoVector& q, const ExoVector& qdot) const {
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcCoriolis(q, qdot);
  m_impl->setState(q, qdot, SimTK::Stage::Velocity);
  return m_impl->residual(ExoVector::Zero(q.size()), false);
}

ExoMatrix NominalModel::calcMassMatrix(const ExoVector& q) const {
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcMassMatrix(q);
  m_impl->setState(q, ExoVector::Zero(q.size()), SimTK::Stage::Position);
  SimTK::Matrix M;
  m_impl->sys->matter().calcM(m_impl->state, M);
  const auto idx = m_impl->sys->exo().uIndices(m_impl->state);
  const int n = m_impl->params.numJoints();
  ExoMatrix out(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      out(r, c) = M(idx[static_cast<std::size_t>(r)], idx[static_cast<std::size_t>(c)]);
  out.diagonal() += m_impl->armature;
  return out;
}

ExoVector NominalModel::calcInverseDynamics(const ExoVector& q, const ExoVector& qdot,
                                          const ExoVector& qddot) const {
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcInverseDynamics(q, qdot, qddot);
  m_impl->setState(q, qdot, SimTK::Stage::Velocity);
  return m_impl->residual(qddot, true) + m_impl->armature.cwiseProduct(qddot);
}

ExoVector NominalModel::calcFriction(const ExoVector& qdot) const {
  ExoVector f(qdot.size());
  for (int i = 0; i < qdot.size(); ++i) {
    const ActuatorParams& a = m_impl->params.actuators[static_cast<std::size_t>(i)];
    f[i] = m_impl->params.friction
               ? a.viscous * qdot[i] + a.coulomb * std::tanh(qdot[i] / a.coulombVelocity)
               : 0.0;
  }
  return f;
}

Vector3 NominalModel::calcFramePosition(const ExoVector& q, const std::string& frame) const {
  if (m_impl->backend == NominalBackend::kRecursive) {
    const int f = m_impl->params.findFrame(frame);
    EXO_THROW_UNLESS(f >= 0, "exo has no frame '{}'", frame);
    const ExoFrameSpec& spec = m_impl->params.frames[static_cast<std::size_t>(f)];
    return m_impl->chain.calcStation(q, spec.link, spec.p_L);
  }
  m_impl->setState(q, ExoVector::Zero(q.size()), SimTK::Stage::Position);
  return m_impl->sys->exo().findFrameOrigin(m_impl->state, frame);
}

ExoJacobian NominalModel::calcFrameJacobian(const ExoVector& q, const std::string& frame) const {
  const int f = m_impl->params.findFrame(frame);
  EXO_THROW_UNLESS(f >= 0, "exo has no frame '{}'", frame);
  const ExoFrameSpec& spec = m_impl->params.frames[static_cast<std::size_t>(f)];
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcFrameJacobian(q, spec.link, spec.p_L);
  m_impl->setState(q, ExoVector::Zero(q.size()), SimTK::Stage::Position);
  return m_impl->sys->exo().calcFrameJacobian(m_impl->state, spec.link, spec.p_L);
}

Matrix3 NominalModel::calcLinkRotation(const ExoVector& q, int link) const {
  if (m_impl->backend == NominalBackend::kRecursive) return m_impl->chain.calcBodyPose(q, link).R;
  m_impl->setState(q, ExoVector::Zero(q.size()), SimTK::Stage::Position);
  const SimTK::Rotation R = m_impl->sys->exo().getLinkPose(m_impl->state, link).R();
  Matrix3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R.asMat33()(r, c);
  return out;
}

}  // namespace exo
