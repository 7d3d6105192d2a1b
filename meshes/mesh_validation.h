#pragma once
/// Checks that a triangle mesh bounds a solid (closed, manifold, consistently and outward
/// oriented, no degenerate triangles) and optionally repairs what can be repaired.
#include <string>
#include <string_view>
#include <vector>

#include "meshes/triangle_mesh.h"

namespace exo::meshes {

struct ValidationParams {
  /// Repair instead of refusing: weld vertices closer than weldTolerance, drop degenerate
  /// triangles, flip triangles to a consistent orientation, invert an inside-out mesh.
  bool repair{false};
  /// Weld distance when repairing, relative to the bounding-box diagonal.
  double weldTolerance{1e-6};
  /// A triangle with area below degenerateAreaTolerance * diagonal^2 is degenerate.
  double degenerateAreaTolerance{1e-14};
};

/// What the check found (counts after exact welding of coincident vertices) and what was repaired.
struct ValidationReport {
  std::size_t numTriangles{0};     ///< after repairs
  std::size_t numVertices{0};      ///< after welding
  std::size_t numComponents{0};    ///< edge-connected pieces
  std::size_t degenerateTriangles{0};
  std::size_t boundaryEdges{0};       ///< edges used by one triangle (holes)
  std::size_t nonManifoldEdges{0};    ///< edges used by more than two triangles
  std::size_t inconsistentEdges{0};   ///< edges two triangles traverse in the same direction
  bool insideOut{false};              ///< consistently oriented but enclosing negative volume
  /// True if the input needed no repair: closed, manifold, consistently outward, no degenerates.
  bool watertight{false};
  std::vector<std::string> repairs;   ///< one line per repair made, empty if none
};

/// Merges vertices closer than `tolerance` [m] (exactly coincident ones if 0) and re-indexes
/// the triangles; vertex order follows first use.
TriangleMesh weldVertices(const TriangleMesh& mesh, double tolerance);

/// Counts boundary, non-manifold and inconsistent edges and components; does not modify.
ValidationReport analyzeMesh(const TriangleMesh& mesh, const ValidationParams& params = {});

/// Returns a mesh fit for calcMassProperties: welds coincident vertices, then checks; refuses
/// (exo::Error with one line starting with `what`) or, if params.repair, repairs. Open and
/// non-manifold meshes are always refused. `report` (optional) receives the findings.
TriangleMesh prepareSolidMesh(const TriangleMesh& mesh, const ValidationParams& params,
                              std::string_view what, ValidationReport* report = nullptr);

}  // namespace exo::meshes
