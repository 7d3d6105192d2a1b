#include "meshes/mesh_generator.h"

#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"

namespace exo::meshes {
namespace {

/// A (radius, y) point of a profile in the half-plane radius >= 0.
using ProfilePoint = std::pair<double, double>;

/// Revolves a profile about the y axis. The profile runs counter-clockwise around the solid's
/// cross-section in the (radius, y) plane (solid on the left). If it starts and ends on the axis
/// (radius 0: poles) it is an open polyline; otherwise it is a closed loop (a tube).
TriangleMesh revolve(const std::vector<ProfilePoint>& profile, int segments) {
  TriangleMesh m;
  const bool solid = profile.front().first == 0.0 && profile.back().first == 0.0;
  // ring[i] = first vertex of point i; a pole has one vertex.
  std::vector<std::uint32_t> ring;
  for (const auto& [r, y] : profile) {
    ring.push_back(static_cast<std::uint32_t>(m.vertices.size()));
    if (r == 0.0) {
      m.vertices.emplace_back(0.0, y, 0.0);
      continue;
    }
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / segments;
      m.vertices.emplace_back(r * std::cos(phi), y, r * std::sin(phi));
    }
  }
  const auto vertex = [&](std::size_t i, int k) {
    return profile[i].first == 0.0 ? ring[i] : ring[i] + static_cast<std::uint32_t>(k % segments);
  };
  const std::size_t n = profile.size();
  const std::size_t strips = solid ? n - 1 : n;
  for (std::size_t i = 0; i < strips; ++i) {
    const std::size_t j = (i + 1) % n;
    const bool poleA = profile[i].first == 0.0, poleB = profile[j].first == 0.0;
    for (int k = 0; k < segments; ++k) {
      // With x = r cos(phi), z = r sin(phi) the normal (profile tangent) x (d/dphi) points out.
      const auto a0 = vertex(i, k), a1 = vertex(i, k + 1), b0 = vertex(j, k), b1 = vertex(j, k + 1);
      if (!poleB) m.triangles.push_back({a0, b0, b1});
      if (!poleA) m.triangles.push_back({a0, b1, a1});
    }
  }
  return m;
}

}  // namespace

void validate(const BoxParams& p) {
  EXO_THROW_UNLESS(p.size.allFinite() && p.size.minCoeff() > 0,
                   "box.size must be > 0 m on every axis, got {} {} {}", p.size(0), p.size(1),
                   p.size(2));
}
void validate(const CylinderParams& p) {
  EXO_THROW_UNLESS(p.radius > 0, "cylinder.radius must be > 0 m, got {}", p.radius);
  EXO_THROW_UNLESS(p.length > 0, "cylinder.length must be > 0 m, got {}", p.length);
  EXO_THROW_UNLESS(p.segments >= 3, "cylinder.segments must be >= 3, got {}", p.segments);
}
void validate(const TubeParams& p) {
  EXO_THROW_UNLESS(p.radius > 0, "tube.radius must be > 0 m, got {}", p.radius);
  EXO_THROW_UNLESS(p.wall > 0, "tube.wall must be > 0 m, got {}", p.wall);
  EXO_THROW_UNLESS(p.length > 0, "tube.length must be > 0 m, got {}", p.length);
  EXO_THROW_UNLESS(p.segments >= 3, "tube.segments must be >= 3, got {}", p.segments);
}
void validate(const CapsuleParams& p) {
  EXO_THROW_UNLESS(p.radius > 0, "capsule.radius must be > 0 m, got {}", p.radius);
  EXO_THROW_UNLESS(p.length >= 2 * p.radius,
                   "capsule.length must be >= 2 * radius = {} m, got {}", 2 * p.radius, p.length);
  EXO_THROW_UNLESS(p.segments >= 3, "capsule.segments must be >= 3, got {}", p.segments);
  EXO_THROW_UNLESS(p.capRings >= 1, "capsule.capRings must be >= 1, got {}", p.capRings);
}
void validate(const EllipsoidParams& p) {
  EXO_THROW_UNLESS(p.semiAxes.allFinite() && p.semiAxes.minCoeff() > 0,
                   "ellipsoid.semiAxes must be > 0 m, got {} {} {}", p.semiAxes(0),
                   p.semiAxes(1), p.semiAxes(2));
  EXO_THROW_UNLESS(p.segments >= 3, "ellipsoid.segments must be >= 3, got {}", p.segments);
  EXO_THROW_UNLESS(p.rings >= 2, "ellipsoid.rings must be >= 2, got {}", p.rings);
}

void validate(const ArrowParams& p) {
  EXO_THROW_UNLESS(p.length > 0, "arrow.length must be > 0 m, got {}", p.length);
  EXO_THROW_UNLESS(p.shaftRadius > 0, "arrow.shaftRadius must be > 0 m, got {}", p.shaftRadius);
  EXO_THROW_UNLESS(p.headRadius > 0, "arrow.headRadius must be > 0 m, got {}", p.headRadius);
  EXO_THROW_UNLESS(p.headLength > 0 && p.headLength < p.length,
                   "arrow.headLength must be in (0, length = {}) m, got {}", p.length, p.headLength);
  EXO_THROW_UNLESS(p.segments >= 3, "arrow.segments must be >= 3, got {}", p.segments);
}

TriangleMesh makeArrow(const ArrowParams& p) {
  validate(p);
  const double y = p.length - p.headLength;
  return revolve({{0.0, 0.0}, {p.shaftRadius, 0.0}, {p.shaftRadius, y}, {p.headRadius, y},
                  {0.0, p.length}},
                 p.segments);
}

TriangleMesh makeBox(const BoxParams& p) {
  validate(p);
  TriangleMesh m;
  const Vector3 h = 0.5 * p.size;
  for (int i = 0; i < 8; ++i)  // bit 0: x, bit 1: y, bit 2: z
    m.vertices.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  // Two outward triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 3}, {0, 3, 1},   // -z
                 {4, 5, 7}, {4, 7, 6},   // +z
                 {0, 1, 5}, {0, 5, 4},   // -y
                 {2, 6, 7}, {2, 7, 3},   // +y
                 {0, 4, 6}, {0, 6, 2},   // -x
                 {1, 3, 7}, {1, 7, 5}};  // +x
  return m;
}

TriangleMesh makeCylinder(const CylinderParams& p) {
  validate(p);
  const double h = 0.5 * p.length;
  return revolve({{0.0, -h}, {p.radius, -h}, {p.radius, h}, {0.0, h}}, p.segments);
}

TriangleMesh makeTube(const TubeParams& p) {
  validate(p);
  if (p.wall >= p.radius) return makeCylinder({p.radius, p.length, p.segments});
  const double h = 0.5 * p.length, ri = p.radius - p.wall;
  return revolve({{ri, -h}, {p.radius, -h}, {p.radius, h}, {ri, h}}, p.segments);
}

TriangleMesh makeCapsule(const CapsuleParams& p) {
  validate(p);
  const double h = 0.5 * p.length - p.radius;  // half-length of the cylindrical part
  std::vector<ProfilePoint> profile;
  for (int i = 0; i <= p.capRings; ++i) {  // south pole to the bottom equator
    const double theta = 0.5 * std::numbers::pi * i / p.capRings;
    profile.emplace_back(i == 0 ? 0.0 : p.radius * std::sin(theta), -h - p.radius * std::cos(theta));
  }
  for (int i = p.capRings; i >= 0; --i) {  // top equator to the north pole
    const double theta = 0.5 * std::numbers::pi * i / p.capRings;
    profile.emplace_back(i == 0 ? 0.0 : p.radius * std::sin(theta), h + p.radius * std::cos(theta));
  }
  if (h == 0.0) profile.erase(profile.begin() + p.capRings + 1);  // a sphere: one equator
  return revolve(profile, p.segments);
}

TriangleMesh makeEllipsoid(const EllipsoidParams& p) {
  validate(p);
  std::vector<ProfilePoint> profile;
  for (int i = 0; i <= p.rings; ++i) {
    const double theta = std::numbers::pi * i / p.rings;
    const bool pole = i == 0 || i == p.rings;
    profile.emplace_back(pole ? 0.0 : std::sin(theta), -std::cos(theta));
  }
  TriangleMesh m = revolve(profile, p.segments);
  for (Vector3& v : m.vertices) v = v.cwiseProduct(p.semiAxes);
  return m;
}

}  // namespace exo::meshes
