// Cost of the mesh pipeline on a 100k-triangle ellipsoid: exact mass properties, welding and
// validation (what a model build pays per mesh).
#include <benchmark/benchmark.h>

#include "meshes/mass_properties.h"
#include "meshes/mesh_generator.h"
#include "meshes/mesh_validation.h"

namespace {

exo::meshes::TriangleMesh fineEllipsoid(int segments) {
  return exo::meshes::makeEllipsoid({exo::Vector3(0.05, 0.14, 0.05), segments, segments / 2});
}

void BM_MassProperties(benchmark::State& state) {
  const auto mesh = fineEllipsoid(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(exo::meshes::calcMassProperties(mesh, exo::meshes::MassSpec::density(1000)));
  state.counters["triangles"] = static_cast<double>(mesh.numTriangles());
}
BENCHMARK(BM_MassProperties)->Arg(64)->Arg(448)->Unit(benchmark::kMicrosecond);

void BM_PrepareSolidMesh(benchmark::State& state) {
  const auto mesh = fineEllipsoid(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(exo::meshes::prepareSolidMesh(mesh, {}, "bench"));
  state.counters["triangles"] = static_cast<double>(mesh.numTriangles());
}
BENCHMARK(BM_PrepareSolidMesh)->Arg(64)->Arg(448)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
