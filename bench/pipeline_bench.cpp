// Times the pipeline phase of `vrf render` (render/prepared_field.cpp's prepareField: the cell
// statistics, the bounds, the nodal gradient, the calibration maxima) step by step on one mesh
// file, loaded once, N times; prints each run's steps, the minimum and median of each, and the
// process's peak RSS. Not a Google Benchmark: at 10^7 cells one run takes seconds.
//   build/release/bench/pipeline_bench FILE [--threads T] [--runs N]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/scene.h"

namespace {

struct Options {
  std::string file;
  int threads = 0;
  int runs = 3;
};

[[noreturn]] void usage() {
  std::fprintf(stderr, "usage: pipeline_bench FILE [--threads T] [--runs N]\n");
  std::exit(1);
}

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads" && i + 1 < argc) {
      options.threads = std::atoi(argv[++i]);
    } else if (arg == "--runs" && i + 1 < argc) {
      options.runs = std::max(1, std::atoi(argv[++i]));
    } else if (options.file.empty() && !arg.starts_with("--")) {
      options.file = arg;
    } else {
      usage();
    }
  }
  if (options.file.empty()) usage();
  return options;
}

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  const vrf::ThreadLimit limit(options.threads);
  // Step name -> seconds of each run; "prepareField" is the whole phase as `vrf render` runs it.
  std::map<std::string, std::vector<double>> steps;
  try {
    const vrf::mesh::HexMesh mesh = vrf::io::readMeshUnvalidated(options.file);
    vrf::render::SceneDesc scene;
    scene.model = vrf::render::VisualModel::Tensor;
    for (int run = 0; run < options.runs; ++run) {
      auto start = Clock::now();
      const vrf::mesh::CellStatistics statistics = vrf::mesh::measureCells(mesh);
      steps["measureCells"].push_back(since(start));
      start = Clock::now();
      const vrf::Bounds3f bounds = mesh.bounds();
      steps["bounds"].push_back(since(start));
      vrf::field::GradientOptions gradientOptions;
      gradientOptions.source = options.file;
      start = Clock::now();
      const vrf::mesh::DataArray& velocity = vrf::field::findVelocity(mesh, gradientOptions);
      const vrf::field::GradientResult gradient = vrf::field::computeNodalGradient(mesh, velocity);
      steps["gradient"].push_back(since(start));
      start = Clock::now();
      const vrf::orientation::ReferenceScales scales = vrf::orientation::measureScales(gradient.gradient, &velocity);
      steps["measureScales"].push_back(since(start));
      start = Clock::now();
      const vrf::render::PreparedField field = vrf::render::prepareField(mesh, scene, options.file);
      steps["prepareField"].push_back(since(start));
      std::printf("run %d:", run);
      for (const auto& [name, seconds] : steps) std::printf(" %s %.3f s", name.c_str(), seconds.back());
      // Printed so that no step can be optimised away, and as a check between builds.
      std::printf(" (step %.9g, bounds x %.9g, uMax %.17g, J[0] %.9g)\n", statistics.defaultStep(),
                  double(bounds.upper.x()), scales.uMax,
                  field.gradient.values.empty() ? 0.0 : double(field.gradient.values[0]));
    }
  } catch (const vrf::InputError& error) {
    std::fprintf(stderr, "pipeline_bench: error: %s\n", error.what());
    return 1;
  }
  for (auto& [name, seconds] : steps) {
    std::sort(seconds.begin(), seconds.end());
    const std::size_t n = seconds.size();
    const double median = n % 2 == 1 ? seconds[n / 2] : 0.5 * (seconds[n / 2 - 1] + seconds[n / 2]);
    std::printf("%s: min %.3f s, median %.3f s\n", name.c_str(), seconds.front(), median);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("%s: threads %d, runs %d, peak RSS %.1f MiB\n", options.file.c_str(), vrf::activeThreadCount(),
              options.runs, static_cast<double>(usage.ru_maxrss) / 1024.0);
  return 0;
}
