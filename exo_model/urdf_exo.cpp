#include "exo_model/urdf_exo.h"

#include <fmt/format.h>

#include "core/error.h"
#include "meshes/mass_properties.h"
#include "meshes/mesh_io.h"

namespace exo {

namespace {

std::string joinNames(const ExoChainDescription& d, bool joints) {
  std::string out;
  const std::size_t n = joints ? d.joints.size() : d.links.size();
  for (std::size_t i = 0; i < n; ++i) out += (i ? ", " : "") + (joints ? d.joints[i].name : d.links[i].name);
  return out;
}

ActuatorParams drive(const UrdfJoint& j, const ExoJointOverlay* o) {
  // The defaults (docs/sensors_actuators_cuffs.md "Actuators"): a joint named as one of the
  // anatomical exo's takes that joint's drive, any other the shoulder drive (ActuatorParams{}).
  ActuatorParams a;
  static const ExoParams anatomical = makeExoParams(KinematicPreset::kAnatomical);
  if (const int k = anatomical.findJoint(j.name); k >= 0) a = anatomical.actuators[static_cast<std::size_t>(k)];
  if (j.limit && j.limit->effort > 0) a.torqueLimit = j.limit->effort;
  if (j.damping > 0 || j.friction > 0) a.viscous = j.damping, a.coulomb = j.friction;
  if (!o) return a;
  auto set = [](double& field, const std::optional<double>& v) {
    if (v) field = *v;
  };
  set(a.gearRatio, o->gearRatio);
  set(a.rotorInertia, o->rotorInertia);
  set(a.viscous, o->viscous);
  set(a.coulomb, o->coulomb);
  set(a.coulombVelocity, o->coulombVelocity);
  set(a.bandwidthHz, o->bandwidthHz);
  set(a.delay, o->delay);
  set(a.torqueLimit, o->torqueLimit);
  return a;
}

}  // namespace

LinkInertia calcMeshLinkInertia(const UrdfLink& link, const ExoLinkOverlay& o, const std::filesystem::path& file) {
  const auto kind = o.collision ? UrdfMesh::Kind::kCollision : UrdfMesh::Kind::kVisual;
  const char* kindName = o.collision ? "collision" : "visual";
  EXO_THROW_UNLESS(o.density.has_value() != o.mass.has_value(),
                   "{}: exo.links.{}: inertia: mesh needs either density [kg/m^3] or mass [kg]", file.string(), link.name);
  meshes::TriangleMesh solid;
  for (const UrdfMesh& m : link.meshes) {
    if (m.kind != kind) continue;
    EXO_THROW_UNLESS(m.exists, "{}: link '{}': its {} mesh '{}' resolves to '{}', which does not exist", file.string(),
                     m.link, kindName, m.uri, m.path.string());
    meshes::TriangleMesh part = meshes::loadMesh(m.path).mesh;
    for (Vector3& v : part.vertices) v = m.scale.cwiseProduct(v);
    meshes::append(solid, meshes::transformed(part, m.X_LM.R, m.X_LM.p));
  }
  EXO_THROW_UNLESS(solid.numTriangles() > 0, "{}: exo.links.{}: inertia: mesh, but the link has no {} mesh", file.string(),
                   link.name, kindName);
  const meshes::MassSpec spec = o.density ? meshes::MassSpec::density(*o.density) : meshes::MassSpec::mass(*o.mass);
  const meshes::MassProperties mp = meshes::calcMassProperties(solid, spec, fmt::format("link '{}' meshes", link.name));
  return LinkInertia{mp.mass, mp.com, mp.inertiaCom};
}

ExoParams makeUrdfExoParams(const UrdfExoSpec& spec) {
  const ExoChainDescription d = readUrdfChain(spec.file, spec.chain);
  const std::string file = spec.file.string();
  for (const auto& [name, o] : spec.joints)
    EXO_THROW_UNLESS(d.findJoint(name).has_value(), "{}: exo.joints.{}: the chain has no such joint (its joints: {})", file,
                     name, joinNames(d, true));
  for (const auto& [name, o] : spec.links) {
    bool found = false;
    for (const UrdfLink& l : d.links) found = found || l.name == name;
    EXO_THROW_UNLESS(found, "{}: exo.links.{}: the chain has no such moving link (its links: {})", file, name,
                     joinNames(d, false));
  }

  ExoParams p;
  p.preset = KinematicPreset::kUrdf;
  p.source = file;
  const std::size_t n = d.joints.size();
  p.jointNames.clear();
  p.links.assign(n, LinkInertia{});
  p.actuators.assign(n, ActuatorParams{});
  p.limits.assign(n, JointRange{});
  p.geometry.assign(n, ExoJointGeometry{});
  p.passive.clear();
  bool anyPassive = false;
  for (std::size_t i = 0; i < n; ++i) {
    const UrdfJoint& j = d.joints[i];
    const UrdfLink& l = d.links[i];
    p.jointNames.push_back(j.name);
    ExoJointGeometry& g = p.geometry[i];
    g.kind = j.type == UrdfJointType::kPrismatic ? ChainJointKind::kPrismatic : ChainJointKind::kRevolute;
    g.R_PJ = j.X_PJ.R;
    g.p_PJ = j.X_PJ.p;
    g.axis = j.axis;
    const auto jo = spec.joints.find(j.name);
    const ExoJointOverlay* overlay = jo == spec.joints.end() ? nullptr : &jo->second;
    p.actuators[i] = drive(j, overlay);
    p.limits[i] = j.limit ? JointRange{j.limit->lower, j.limit->upper} : JointRange{-kContinuousRange, kContinuousRange};
    if (overlay && overlay->range) p.limits[i] = *overlay->range;
    if (overlay && overlay->passive) anyPassive = true;

    const auto lo = spec.links.find(l.name);
    const ExoLinkOverlay* link = lo == spec.links.end() ? nullptr : &lo->second;
    if (link && link->source == ExoLinkOverlay::Source::kGiven) {
      p.links[i] = link->given;
    } else if (link && link->source == ExoLinkOverlay::Source::kMesh) {
      p.links[i] = calcMeshLinkInertia(l, *link, spec.file);
    } else {
      EXO_THROW_UNLESS(l.inertia.has_value(),
                       "{}: link '{}' has no <inertial>: give exo.links.{}.inertia: mesh (with density or mass) or its "
                       "mass, com and inertia",
                       file, l.name, l.name);
      p.links[i] = *l.inertia;
    }
    validate(p.links[i], fmt::format("{}: exo.links.{}", file, l.name));
  }
  if (anyPassive) {
    p.passive.assign(n, PassiveJointParams{});
    for (std::size_t i = 0; i < n; ++i)
      if (const auto jo = spec.joints.find(p.jointNames[i]); jo != spec.joints.end() && jo->second.passive)
        p.passive[i] = *jo->second.passive, p.passive[i].passive = true;
  }
  p.jointOffset = ExoVector::Zero(static_cast<Eigen::Index>(n));
  p.frames.clear();
  for (const UrdfFrame& f : d.frames)
    if (f.link != UrdfFrame::kRoot) p.frames.push_back({f.name, f.link, f.X_LF.p, f.X_LF.R});
  if (p.findFrame("end_effector") < 0) p.frames.push_back({"end_effector", static_cast<int>(n) - 1, Vector3::Zero(), Matrix3::Identity()});
  validate(p);
  return p;
}

}  // namespace exo
