// libFuzzer target on mesh import (meshes/mesh_io.h, through Debian's assimp 5.2): the first
// byte picks the format (the extension assimp goes by), the rest is the file. Any input imports
// or fails with one line; what imports has finite vertices and valid triangle indices.
#include <string>

#include "core/atomic_file.h"
#include "fuzz_common.h"
#include "meshes/mesh_io.h"

exo::fuzz::Verdict exo::fuzz::checkMeshImport(std::string_view input) {
  if (input.empty()) return skippedInput();
  static const char* kExtensions[] = {".stl", ".obj", ".ply", ".off", ".gltf", ".glb"};
  const std::string ext = kExtensions[static_cast<unsigned char>(input[0]) % 6];
  const std::string body(input.substr(1));
  const auto path = scratchDir() / ("mesh" + ext);
  return judge([&](bool& loaded) -> std::string {
    writeFileAtomically(path, body);
    meshes::MeshImportParams p;
    p.maxTriangles = 100000;
    p.maxFileBytes = 1 << 20;
    const meshes::ImportedMesh m = meshes::loadMesh(path, p);
    loaded = true;
    for (const auto& v : m.mesh.vertices)
      if (!v.allFinite()) return "non-finite vertex";
    for (const auto& t : m.mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (static_cast<std::size_t>(t[k]) >= m.mesh.vertices.size()) return "triangle index out of range";
    return "";
  });
}

#ifndef EXOZERO_FUZZ_REPLAY  // the corpus replay links every target's check (test_fuzz_corpus.cpp)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return exo::fuzz::abortOnViolation(exo::fuzz::checkMeshImport(exo::fuzz::asText(data, size)));
}
#endif
