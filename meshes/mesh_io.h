#pragma once
/// Mesh files: import through assimp (any format it reads) and binary STL output. The only code
/// in meshes/ that opens files besides the glTF exporter.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "meshes/triangle_mesh.h"

namespace exo::meshes {

struct MeshImportParams {
  /// File units to metres, applied first (0.001 for a file in millimetres); > 0.
  double scale{1.0};
  /// Rotation from the file's axes F to the mesh frame M, applied after the scale:
  /// p_M = R_MF * scale * p_F. Must be a proper rotation. See zUpToYUp().
  Matrix3 R_MF{Matrix3::Identity()};
  /// Refuse files with more triangles. Checked before assimp reads the file against the counts
  /// that binary STL, PLY and OFF headers declare (a hostile header cannot make assimp allocate
  /// gigabytes), and again before the triangles are copied. Other formats are bounded by
  /// maxFileBytes and assimp's own checks.
  std::size_t maxTriangles{1'000'000};
  /// Refuse larger files before reading them [bytes]; bounds what text formats can ask for.
  std::uintmax_t maxFileBytes{64u << 20};
};

/// R_MF for a file with z up (most CAD/STL) into exozero's y-up frames: (x, y, z) -> (x, z, -y).
Matrix3 zUpToYUp();

/// Throws exo::Error naming the bad field.
void validate(const MeshImportParams& p);

/// What the loader read.
struct ImportedMesh {
  TriangleMesh mesh;               ///< all triangles of all meshes, node transforms applied
  std::size_t numSourceMeshes{0};  ///< meshes in the file
  std::size_t ignoredPrimitives{0};///< points and lines dropped
};

/// Reads every mesh of `path` (node transforms applied, all merged into one mesh; vertices are
/// not welded) and maps it to M by params. Throws exo::Error with one line starting with the
/// file name for a missing, empty, truncated, unreadable or triangle-less file, or one over the
/// limits.
ImportedMesh loadMesh(const std::filesystem::path& path, const MeshImportParams& params = {});

/// Little-endian binary STL (80-byte header, float32 normals and vertices).
std::string encodeBinaryStl(const TriangleMesh& mesh, std::string_view header);

/// Writes encodeBinaryStl atomically.
void writeBinaryStl(const std::filesystem::path& path, const TriangleMesh& mesh,
                    std::string_view header);

}  // namespace exo::meshes
