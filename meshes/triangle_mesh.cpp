#include "meshes/triangle_mesh.h"

#include "core/error.h"

namespace exo::meshes {

TriangleMesh transformed(const TriangleMesh& mesh, const Matrix3& R_FM, const Vector3& p_FM) {
  TriangleMesh out = mesh;
  for (Vector3& p : out.vertices) p = R_FM * p + p_FM;
  return out;
}

void append(TriangleMesh& mesh, const TriangleMesh& part) {
  EXO_THROW_UNLESS(mesh.vertices.size() + part.vertices.size() < (1ull << 32),
                   "mesh too large to append: {} + {} vertices", mesh.vertices.size(),
                   part.vertices.size());
  const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  mesh.triangles.reserve(mesh.triangles.size() + part.triangles.size());
  for (const auto& t : part.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

Vector3 calcVertexCentroid(const TriangleMesh& mesh) {
  Vector3 sum = Vector3::Zero();
  for (const Vector3& p : mesh.vertices) sum += p;
  return mesh.vertices.empty() ? sum : Vector3(sum / static_cast<double>(mesh.vertices.size()));
}

double calcBoundingBoxDiagonal(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return 0.0;
  Vector3 lo = mesh.vertices.front(), hi = lo;
  for (const Vector3& p : mesh.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace exo::meshes
