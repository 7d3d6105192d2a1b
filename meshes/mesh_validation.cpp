#include "meshes/mesh_validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "core/error.h"

namespace exo::meshes {
namespace {

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    return static_cast<std::size_t>(c[0] * 73856093 ^ c[1] * 19349663 ^ c[2] * 83492791);
  }
};

/// A directed edge use: the undirected key (lo, hi), the triangle, and whether it runs lo -> hi.
struct EdgeUse {
  std::uint32_t lo, hi, triangle;
  bool forward;
};

std::vector<EdgeUse> collectEdges(const TriangleMesh& m) {
  std::vector<EdgeUse> edges;
  edges.reserve(3 * m.triangles.size());
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return std::tie(x.lo, x.hi, x.triangle) < std::tie(y.lo, y.hi, y.triangle);
  });
  return edges;
}

/// Calls f(first, count) for each run of uses of one undirected edge.
template <class F>
void forEachEdge(const std::vector<EdgeUse>& e, F&& f) {
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i + 1;
    while (j < e.size() && e[j].lo == e[i].lo && e[j].hi == e[i].hi) ++j;
    f(i, j - i);
    i = j;
  }
}

double signedVolume(const TriangleMesh& m) {
  const Vector3 r = calcVertexCentroid(m);
  double six = 0.0;
  for (const auto& t : m.triangles)
    six += (m.vertices[t[0]] - r).dot((m.vertices[t[1]] - r).cross(m.vertices[t[2]] - r));
  return six / 6.0;
}

bool isDegenerate(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t, double areaTol) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Vector3& a = m.vertices[t[0]];
  return 0.5 * (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).norm() <= areaTol;
}

}  // namespace

TriangleMesh weldVertices(const TriangleMesh& mesh, double tolerance) {
  EXO_THROW_UNLESS(tolerance >= 0 && std::isfinite(tolerance),
                   "weld tolerance must be >= 0 m, got {}", tolerance);
  TriangleMesh out;
  std::vector<std::uint32_t> remap(mesh.vertices.size());
  if (tolerance == 0.0) {
    std::map<std::array<double, 3>, std::uint32_t> index;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Vector3& p = mesh.vertices[i];
      // + 0.0 maps -0.0 to 0.0.
      const auto [it, inserted] = index.try_emplace({p.x() + 0.0, p.y() + 0.0, p.z() + 0.0},
                                                    static_cast<std::uint32_t>(out.vertices.size()));
      if (inserted) out.vertices.push_back(p);
      remap[i] = it->second;
    }
  } else {
    // Grid of cell size `tolerance`: a vertex within tolerance of a kept one lies in one of the
    // 27 cells around it.
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, CellHash> grid;
    // Clamped so that an extreme coordinate/tolerance ratio cannot overflow the cast.
    const auto cell = [&](double x) {
      return static_cast<std::int64_t>(std::clamp(std::floor(x / tolerance), -4e18, 4e18));
    };
    const auto cellOf = [&](const Vector3& p) {
      return std::array<std::int64_t, 3>{cell(p.x()), cell(p.y()), cell(p.z())};
    };
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Vector3& p = mesh.vertices[i];
      const auto c = cellOf(p);
      std::int64_t found = -1;
      for (int dx = -1; dx <= 1 && found < 0; ++dx)
        for (int dy = -1; dy <= 1 && found < 0; ++dy)
          for (int dz = -1; dz <= 1 && found < 0; ++dz) {
            const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == grid.end()) continue;
            for (std::uint32_t k : it->second)
              if ((out.vertices[k] - p).norm() <= tolerance) {
                found = k;
                break;
              }
          }
      if (found < 0) {
        found = static_cast<std::int64_t>(out.vertices.size());
        out.vertices.push_back(p);
        grid[c].push_back(static_cast<std::uint32_t>(found));
      }
      remap[i] = static_cast<std::uint32_t>(found);
    }
  }
  out.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return out;
}

ValidationReport analyzeMesh(const TriangleMesh& m, const ValidationParams& params) {
  ValidationReport r;
  r.numTriangles = m.triangles.size();
  r.numVertices = m.vertices.size();
  const double diag = calcBoundingBoxDiagonal(m);
  const double areaTol = params.degenerateAreaTolerance * diag * diag;
  for (const auto& t : m.triangles) r.degenerateTriangles += isDegenerate(m, t, areaTol);
  const auto edges = collectEdges(m);
  // Union-find over triangles sharing an edge, for the component count.
  std::vector<std::uint32_t> parent(m.triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  forEachEdge(edges, [&](std::size_t i, std::size_t n) {
    if (n == 1) ++r.boundaryEdges;
    if (n > 2) ++r.nonManifoldEdges;
    if (n == 2 && edges[i].forward == edges[i + 1].forward) ++r.inconsistentEdges;
    for (std::size_t k = 1; k < n; ++k) parent[find(edges[i + k].triangle)] = find(edges[i].triangle);
  });
  for (std::uint32_t t = 0; t < parent.size(); ++t) r.numComponents += find(t) == t;
  r.insideOut = r.boundaryEdges == 0 && r.nonManifoldEdges == 0 && r.inconsistentEdges == 0 &&
                !m.triangles.empty() && signedVolume(m) < 0;
  r.watertight = !m.triangles.empty() && r.degenerateTriangles == 0 && r.boundaryEdges == 0 &&
                 r.nonManifoldEdges == 0 && r.inconsistentEdges == 0 && !r.insideOut;
  return r;
}

TriangleMesh prepareSolidMesh(const TriangleMesh& input, const ValidationParams& params,
                              std::string_view what, ValidationReport* reportOut) {
  EXO_THROW_UNLESS(params.weldTolerance >= 0 && params.degenerateAreaTolerance >= 0,
                   "mesh validation tolerances must be >= 0");
  EXO_THROW_UNLESS(!input.triangles.empty(), "{}: mesh has no triangles", what);
  TriangleMesh m = weldVertices(input, 0.0);
  const ValidationReport initial = analyzeMesh(m, params);
  std::vector<std::string> repairs;
  const double diag = calcBoundingBoxDiagonal(m);

  if (params.repair && params.weldTolerance > 0) {
    const std::size_t before = m.vertices.size();
    m = weldVertices(m, params.weldTolerance * diag);
    if (m.vertices.size() < before)
      repairs.push_back(fmt::format("welded {} vertices closer than {:.3g} m",
                                    before - m.vertices.size(), params.weldTolerance * diag));
  }
  // Degenerate triangles.
  {
    const double areaTol = params.degenerateAreaTolerance * diag * diag;
    std::size_t degenerate = 0;
    for (const auto& t : m.triangles) degenerate += isDegenerate(m, t, areaTol);
    if (degenerate > 0) {
      EXO_THROW_UNLESS(params.repair,
                       "{}: {} degenerate triangles (zero area or repeated vertex); repair drops them",
                       what, degenerate);
      std::erase_if(m.triangles, [&](const auto& t) { return isDegenerate(m, t, areaTol); });
      repairs.push_back(fmt::format("removed {} degenerate triangles", degenerate));
      EXO_THROW_UNLESS(!m.triangles.empty(), "{}: every triangle is degenerate", what);
    }
  }
  // Topology: open and non-manifold meshes have no well-defined inside.
  auto edges = collectEdges(m);
  std::size_t boundary = 0, nonManifold = 0, inconsistent = 0;
  forEachEdge(edges, [&](std::size_t i, std::size_t n) {
    boundary += n == 1;
    nonManifold += n > 2;
    inconsistent += n == 2 && edges[i].forward == edges[i + 1].forward;
  });
  EXO_THROW_UNLESS(boundary == 0,
                   "{}: mesh is open ({} boundary edges: holes or unwelded seams); a volume needs a "
                   "closed surface", what, boundary);
  EXO_THROW_UNLESS(nonManifold == 0,
                   "{}: mesh is non-manifold ({} edges shared by more than two triangles)", what,
                   nonManifold);
  if (inconsistent > 0) {
    EXO_THROW_UNLESS(params.repair,
                     "{}: mesh is inconsistently oriented ({} edges traversed the same way by both "
                     "triangles: flipped faces); repair re-orients them", what, inconsistent);
    // Propagate orientation across edges: flip[t2] = flip[t1] xor (same direction).
    std::vector<std::vector<std::pair<std::uint32_t, bool>>> adj(m.triangles.size());
    forEachEdge(edges, [&](std::size_t i, std::size_t) {
      const bool same = edges[i].forward == edges[i + 1].forward;
      adj[edges[i].triangle].push_back({edges[i + 1].triangle, same});
      adj[edges[i + 1].triangle].push_back({edges[i].triangle, same});
    });
    std::vector<int> flip(m.triangles.size(), -1);
    std::size_t flipped = 0;
    for (std::uint32_t seed = 0; seed < m.triangles.size(); ++seed) {
      if (flip[seed] >= 0) continue;
      std::vector<std::uint32_t> component{seed};
      flip[seed] = 0;
      std::queue<std::uint32_t> q;
      q.push(seed);
      while (!q.empty()) {
        const auto t = q.front();
        q.pop();
        for (const auto& [u, same] : adj[t]) {
          const int want = flip[t] ^ static_cast<int>(same);
          if (flip[u] < 0) {
            flip[u] = want;
            component.push_back(u);
            q.push(u);
          } else {
            EXO_THROW_UNLESS(flip[u] == want, "{}: mesh is non-orientable (like a Moebius strip)",
                             what);
          }
        }
      }
      // Keep the orientation most of the component's triangles already have.
      std::size_t n = 0;
      for (auto t : component) n += flip[t];
      const bool invert = 2 * n > component.size();
      for (auto t : component) {
        if (invert) flip[t] ^= 1;
        if (flip[t]) {
          std::swap(m.triangles[t][1], m.triangles[t][2]);
          ++flipped;
        }
      }
    }
    repairs.push_back(fmt::format("flipped {} triangles to a consistent orientation", flipped));
  }
  if (signedVolume(m) < 0) {
    EXO_THROW_UNLESS(params.repair,
                     "{}: mesh is inside out (enclosed volume {:.6g} m^3 < 0: faces point inward); "
                     "repair inverts it", what, signedVolume(m));
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    repairs.push_back(fmt::format("inverted all {} triangles (mesh was inside out)",
                                  m.triangles.size()));
  }
  if (reportOut) {
    *reportOut = initial;
    reportOut->numTriangles = m.triangles.size();
    reportOut->numVertices = m.vertices.size();
    reportOut->repairs = std::move(repairs);
  }
  return m;
}

}  // namespace exo::meshes
