// Google Benchmark microbenchmarks of the renderer's hot paths, each reporting items per second:
// the ray–hex interval kernel, the inverse trilinear map, the orientation model per sample,
// premultiplied "over" compositing, and one binary-swap composite of 4 in-process ranks.
//   build/release/bench/hot_paths_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>

#include "vrf/accel/hex_intersect.h"
#include "vrf/field/hex_shape.h"
#include "vrf/gen/generator.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/parallel/binary_swap.h"
#include "vrf/parallel/compositing.h"
#include "vrf/parallel/local_communicator.h"
#include "vrf/field/inverse_trilinear.h"

namespace {

using namespace vrf;

mesh::HexMesh jitteredBox(int n) {
  gen::GenerateOptions g;
  g.flow = "abc";
  g.resolution = std::array<int, 3>{n, n, n};
  g.jitter = 0.1;
  return gen::generateMesh(g);
}

void RayHexInterval(benchmark::State& state) {
  const mesh::HexMesh m = jitteredBox(8);
  const accel::CellGeometry geometry(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::pair<accel::Ray, mesh::CellId>> queries;
  for (int i = 0; i < 1024; ++i) {
    const mesh::CellId cell = static_cast<mesh::CellId>(rng() % m.cellCount());
    Vec3d centre = Vec3d::Zero();
    for (mesh::NodeId n : m.cells[cell]) centre += m.points[n].cast<double>() / 8.0;
    accel::Ray ray;
    ray.direction = Vec3d(u(rng), u(rng), u(rng)).normalized();
    ray.origin = centre - 3.0 * ray.direction;
    queries.emplace_back(ray, cell);
  }
  accel::FaceHit hits[accel::kMaxCellHits];
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [ray, cell] = queries[i++ % queries.size()];
    const accel::ShearedRay sheared(ray);
    benchmark::DoNotOptimize(accel::intersectCell(geometry, cell, sheared, hits));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(RayHexInterval);

/// A curved cell and 1024 physical points inside it (the inverse-map benchmarks' input).
struct CurvedCellTargets {
  field::TrilinearMap map;
  std::vector<Vec3d> targets;

  CurvedCellTargets() : map(corners()) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    for (int i = 0; i < 1024; ++i) targets.push_back(map.point(Vec3d(u(rng), u(rng), u(rng))));
  }
  static std::array<Vec3d, 8> corners() {
    std::array<Vec3d, 8> x;
    for (std::size_t i = 0; i < 8; ++i) {
      const auto& c = mesh::kHexCorner[i];
      x[i] = Vec3d(c[0] + 0.2 * c[1] * c[2], c[1] + 0.15 * c[0], c[2] * (1.0 + 0.3 * c[0] * c[1]));
    }
    return x;
  }
};

void InverseTrilinearMap(benchmark::State& state) {
  const CurvedCellTargets cell;
  const field::TrilinearMap& map = cell.map;
  const std::vector<Vec3d>& targets = cell.targets;
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3d xi = Vec3d::Constant(0.5);  // cold start: the first sample of an interval
    benchmark::DoNotOptimize(map.solve(targets[i++ % targets.size()], xi));
    benchmark::DoNotOptimize(xi);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(InverseTrilinearMap);

/// The renderer's per-sample location: affine start from the centre, chord steps (refine).
void ChordRefinedInverseMap(benchmark::State& state) {
  const CurvedCellTargets cell;
  const field::TrilinearMap& map = cell.map;
  Mat3d inverse = Mat3d::Identity();
  if (!map.inverseJacobian(Vec3d::Constant(0.5), inverse)) state.SkipWithError("singular cell");
  const Vec3d centreImage = map.point(Vec3d::Constant(0.5));
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3d& p = cell.targets[i++ % cell.targets.size()];
    Vec3d xi = Vec3d::Constant(0.5) + inverse * (p - centreImage);
    if (map.refine(p, xi, inverse, field::kSampleLocationTolerance) < 0) {
      xi = Vec3d::Constant(0.5);
      map.solve(p, xi);
    }
    benchmark::DoNotOptimize(xi);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(ChordRefinedInverseMap);

void OrientationPerSample(benchmark::State& state) {
  orientation::OrientationConfig config;
  config.method = state.range(0) == 0 ? orientation::Method::Tensor : orientation::Method::Eigen;
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::array<Mat3d, 8> j;
  std::array<Vec3d, 8> uvec;
  for (std::size_t n = 0; n < 8; ++n) {
    j[n] = Mat3d::NullaryExpr([&] { return g(rng); });
    uvec[n] = Vec3d(g(rng), g(rng), g(rng));
  }
  std::vector<std::array<double, 8>> weights;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1024; ++i) weights.push_back(field::hexShape(Vec3d(u(rng), u(rng), u(rng))));
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(orientation::sampleFromGradients(config, j, uvec, weights[i++ % weights.size()]));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "tensor" : "eigen (closed form)");
}
BENCHMARK(OrientationPerSample)->Arg(0)->Arg(1);

parallel::RgbaImage randomImage(int w, int h, unsigned seed) {
  parallel::RgbaImage img = parallel::RgbaImage::transparent(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t p = 0; p < img.pixelCount(); ++p) {
    const float a = u(rng);
    for (int c = 0; c < 3; ++c) img.rgba[4 * p + static_cast<std::size_t>(c)] = a * u(rng);
    img.rgba[4 * p + 3] = a;
  }
  return img;
}

void OverCompositing(benchmark::State& state) {
  const parallel::RgbaImage front = randomImage(512, 512, 4), back = randomImage(512, 512, 5);
  parallel::RgbaImage out = parallel::RgbaImage::transparent(512, 512);
  for (auto _ : state) {
    parallel::over(front.rgba, back.rgba, out.rgba);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(front.pixelCount()));
  state.SetLabel("pixels");
}
BENCHMARK(OverCompositing);

void BinarySwapFourRanks(benchmark::State& state) {
  constexpr int kRanks = 4, kSize = 256;
  std::vector<parallel::RgbaImage> images;
  for (int r = 0; r < kRanks; ++r) images.push_back(randomImage(kSize, kSize, 10u + static_cast<unsigned>(r)));
  const std::vector<int> order{2, 0, 3, 1};
  for (auto _ : state) {
    parallel::LocalGroup group(kRanks);
    group.run([&](parallel::Communicator& comm) {
      benchmark::DoNotOptimize(parallel::binarySwap(comm, images[static_cast<std::size_t>(comm.rank())], order));
    });
  }
  state.SetItemsProcessed(state.iterations() * kSize * kSize);
  state.SetLabel("pixels composited (4 ranks, in process)");
}
BENCHMARK(BinarySwapFourRanks)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
