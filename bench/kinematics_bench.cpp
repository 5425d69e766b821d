// Per-dataset and per-sample kinematics: nodal gradient (nodes/s), eigen analysis with the closed
// form vs GSL (evaluations/s), tensor and eigen states, per-sample field evaluation and the
// angular response. Single-threaded unless the name says otherwise, so items/s is per core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"
#include "vrf/field/hex_shape.h"
#include "vrf/orientation/orientation_model.h"

namespace {

using namespace vrf;

/// n^3-cell mesh of a gently curved box with a smooth velocity field.
mesh::HexMesh benchMesh(int n) {
  mesh::HexMesh m;
  const auto id = [n](int i, int j, int k) { return static_cast<mesh::NodeId>((k * (n + 1) + j) * (n + 1) + i); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        m.points.push_back(Vec3d(x + 0.05 * std::sin(3 * y), y + 0.05 * std::sin(3 * z), z).cast<float>());
      }
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh::DataArray u{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points)
    u.values.insert(u.values.end(), {std::sin(p.z()) + std::cos(p.y()), std::sin(p.x()) + std::cos(p.z()),
                                     std::sin(p.y()) + std::cos(p.x())});
  m.pointData.add(std::move(u));
  return m;
}

std::vector<Mat3d> randomGradients(std::size_t count) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Mat3d> out(count);
  for (Mat3d& j : out)
    for (Eigen::Index k = 0; k < 9; ++k) j(k / 3, k % 3) = gauss(rng);
  return out;
}

void gradient(benchmark::State& state) {
  const ThreadLimit limit(static_cast<int>(state.range(1)));
  const mesh::HexMesh m = benchMesh(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(field::computeVelocityGradient(m).gradient.values.data());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * m.nodeCount()));
  state.counters["nodes"] = static_cast<double>(m.nodeCount());
}
// items/s from process CPU time: with 1 thread that is the per-core rate, whatever else runs.
BENCHMARK(gradient)->Args({64, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(gradient)->Args({64, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

template <orientation::EigenAnalysis (*Analyze)(const Mat3d&)>
void eigenAnalysis(benchmark::State& state) {
  const std::vector<Mat3d> js = randomGradients(4096);
  for (auto _ : state)
    for (const Mat3d& j : js) benchmark::DoNotOptimize(Analyze(j));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * js.size()));
}
BENCHMARK(eigenAnalysis<orientation::analyzeClosedForm>)->Name("eigen_closed_form");
BENCHMARK(eigenAnalysis<orientation::analyzeGsl>)->Name("eigen_gsl");

void tensorState(benchmark::State& state) {
  const std::vector<Mat3d> js = randomGradients(4096);
  const orientation::TensorParams p{1e-8, 1.0, 1e-3};
  for (auto _ : state)
    for (const Mat3d& j : js) benchmark::DoNotOptimize(orientation::tensorState(j, j.col(0), p));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * js.size()));
}
BENCHMARK(tensorState)->Name("tensor_state");

/// The renderer's per-sample call: gather 8 nodal J, interpolate, classify (closed form), blend.
void sampleEvaluate(benchmark::State& state) {
  const mesh::HexMesh m = benchMesh(16);
  const field::GradientResult g = field::computeVelocityGradient(m);
  orientation::OrientationConfig config;
  config.method = state.range(0) ? orientation::Method::Eigen : orientation::Method::Tensor;
  config = orientation::calibrate(config, orientation::measureScales(g.gradient, m.pointData.find("velocity")));
  const orientation::OrientationField field(g.gradient, m.pointData.find("velocity"), config);
  const auto w = field::hexShape(Vec3d(0.3, 0.6, 0.2));
  const Vec3d d = Vec3d(0.3, -0.5, 0.8).normalized();
  double sum = 0.0;
  for (auto _ : state)
    for (const mesh::Hex& cell : m.cells) sum += orientation::response(field.evaluate(cell, w), d);
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * m.cellCount()));
  state.SetLabel(state.range(0) ? "eigen" : "tensor");
}
BENCHMARK(sampleEvaluate)->Name("sample_evaluate")->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
