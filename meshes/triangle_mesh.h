#pragma once
/// An indexed triangle mesh in a mesh frame M [m]; the plain data every meshes/ function takes.
#include <Eigen/Geometry>  // cross products in every user
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace exo::meshes {

/// Vertices p_MV [m] in frame M and triangles as vertex indices. A closed mesh has outward
/// (counter-clockwise seen from outside) triangles.
struct TriangleMesh {
  std::vector<Vector3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t numTriangles() const { return triangles.size(); }
  std::size_t numVertices() const { return vertices.size(); }
};

/// Returns the mesh with every vertex mapped to R_FM * p_MV + p_FM (pose X_FM of M in F).
TriangleMesh transformed(const TriangleMesh& mesh, const Matrix3& R_FM, const Vector3& p_FM);

/// Appends `part` to `mesh` (indices shifted); no welding.
void append(TriangleMesh& mesh, const TriangleMesh& part);

/// Mean of the vertices [m] (zero for an empty mesh); the reference point of the integrals.
Vector3 calcVertexCentroid(const TriangleMesh& mesh);

/// Length of the axis-aligned bounding-box diagonal [m]; the scale of relative tolerances.
double calcBoundingBoxDiagonal(const TriangleMesh& mesh);

}  // namespace exo::meshes
