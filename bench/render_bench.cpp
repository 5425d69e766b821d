// Renderer benchmark: the standard scene (Taylor–Couette wavy-vortex model, default >= 1M cells,
// 1024x1024, tensor method, orthographic side view), for both traversals. Reports per frame:
// ms, ray–cell intervals/s per core, samples/s per core, BVH/topology build time, and bytes per
// cell (mesh + prepared fields + traversal). Repeats each measurement and prints min and median.
// Peak memory is reported twice: for the whole process (the generator's and the gradient's
// temporaries included) and while rendering (the peak restarted once the prepared field is
// ready, so it counts what a frame holds: mesh, fields, traversal, image and the build's
// transients), each also in bytes per cell.
//
//   build/release/bench/render_bench [--cells-r 32] [--cells-theta 512] [--cells-z 64]
//                                    [--size 1024] [--reps 3] [--threads N] [--model tensor|eigen] [--early-termination A]
//                                    [--traversal both|face-walk|all-hits] [--step-factor F]
//                                    [--reorder spatial|none]
//
// --reorder is the scene's mesh.reorder (default none, as `vrf render`): `spatial` renders the
// cells in Morton order, for paired runs.
// --step-factor multiplies the sampling step: two runs with different factors have the same
// intervals and different sample counts, which splits a profile into per-interval and per-sample
// cost.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "vrf/core/process_memory.h"
#include "vrf/accel/cell_traversal.h"
#include "vrf/core/parallel.h"
#include "vrf/gen/generator.h"
#include "vrf/render/framing_points.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene_input.h"
#include "vrf/render/volume_renderer.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Summary {
  double min = 0, median = 0;
};

Summary summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v.front(), v[v.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  int nr = 32, ntheta = 512, nz = 64, size = 1024, reps = 3, threads = 0;
  double stepFactor = 1.0, earlyTermination = 0.0;
  std::string model = "tensor", traversalChoice = "both", reorder = "none";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const std::string value = argv[i + 1];
    if (key == "--cells-r") nr = std::stoi(value);
    else if (key == "--cells-theta") ntheta = std::stoi(value);
    else if (key == "--cells-z") nz = std::stoi(value);
    else if (key == "--size") size = std::stoi(value);
    else if (key == "--reps") reps = std::stoi(value);
    else if (key == "--threads") threads = std::stoi(value);
    else if (key == "--model") model = value;
    else if (key == "--reorder" && (value == "spatial" || value == "none")) reorder = value;
    else if (key == "--step-factor" && std::stod(value) > 0.0) stepFactor = std::stod(value);
    else if (key == "--early-termination" && std::stod(value) > 0.0) earlyTermination = std::stod(value);
    else if (key == "--traversal" && (value == "both" || value == "face-walk" || value == "all-hits"))
      traversalChoice = value;
    else {
      std::fprintf(stderr, "render_bench: unknown option %s\n", key.c_str());
      return 1;
    }
  }
  vrf::ThreadLimit limit(threads);
  const int cores = vrf::activeThreadCount();

  auto start = Clock::now();
  vrf::gen::GenerateOptions g;
  g.flow = "wavy-vortex";
  g.resolution = std::array<int, 3>{nr, ntheta, nz};
  vrf::mesh::HexMesh mesh = vrf::gen::generateMesh(g);
  const double generateSeconds = seconds(start);

  // The optics the measurements of docs/performance.md were made with (the defaults before issue
  // 14): a headlight and sigma0 = 80 / the mesh's unit height, so that the workload stays comparable.
  vrf::render::SceneDesc scene = vrf::render::parseScene(
      R"({"input": "bench", "mesh": {"reorder": ")" + reorder + R"("}, "model": ")" + model +
          R"(", "camera": {"projection": "orthographic"}, "light": {"type": "headlight"}, "optics": {"sigma0": 80}})",
      "bench");
  scene.image.width = scene.image.height = size;
  // As `vrf render` does after reading (mesh.reorder): the standard scene is generated in i-j-k order.
  start = Clock::now();
  (void)vrf::render::reorderForScene(mesh, scene);
  const double reorderSeconds = seconds(start);
  start = Clock::now();
  const vrf::render::PreparedField field = vrf::render::prepareField(mesh, scene, "bench");
  const double pipelineSeconds = seconds(start);
  vrf::render::RenderParameters parameters = vrf::render::resolveParameters(scene, field);
  parameters.step *= stepFactor;
  // 1 composites every sample of every ray: the models then differ only in the optics per sample.
  if (earlyTermination > 0.0) parameters.earlyTermination = earlyTermination;
  const vrf::render::Camera camera(vrf::render::resolveCamera(scene, field.bounds, vrf::render::meshFramingPoints(mesh.points, field.bounds, nullptr)), size, size);
  const std::size_t fieldBytes = mesh.memoryBytes() + field.gradient.values.capacity() * sizeof(float);
  const std::uint64_t setupPeak = vrf::peakResidentBytes();

  std::printf("scene: wavy-vortex %dx%dx%d = %zu cells, %zu nodes, %dx%d pixels, model %s, %d thread(s)\n", nr,
              ntheta, nz, mesh.cellCount(), mesh.nodeCount(), size, size, model.c_str(), cores);
  std::printf("generate %.3f s, reorder (%s) %.3f s, pipeline (gradient + calibration) %.3f s, mesh+fields %.1f B/cell\n",
              generateSeconds, reorder.c_str(), reorderSeconds, pipelineSeconds, double(fieldBytes) / double(mesh.cellCount()));
  for (const auto kind : {vrf::accel::TraversalKind::FaceWalk, vrf::accel::TraversalKind::AllHits}) {
    const bool faceWalk = kind == vrf::accel::TraversalKind::FaceWalk;
    if (traversalChoice != "both" && faceWalk != (traversalChoice == "face-walk")) continue;
    const bool restarted = vrf::restartPeakResident();
    const std::uint64_t heldBefore = vrf::residentBytes();
    start = Clock::now();
    const auto traversal = vrf::accel::makeCellTraversal(mesh, kind);
    const double build = seconds(start);
    const vrf::render::VolumeRenderer renderer(field, *traversal, parameters);
    std::vector<double> frame, intervalRate, sampleRate;
    vrf::render::FrameStats last;
    for (int r = 0; r < reps; ++r) {
      vrf::render::FrameStats stats;
      start = Clock::now();
      renderer.render(camera, stats);
      const double s = seconds(start);
      frame.push_back(s * 1e3);
      intervalRate.push_back(double(stats.traversal.intervals) / (s * cores));
      sampleRate.push_back(double(stats.samples) / (s * cores));
      last = stats;
    }
    const Summary f = summarize(frame), iv = summarize(intervalRate), sm = summarize(sampleRate);
    std::printf("%-10s build %.3f s, accel %.1f B/cell | ms/frame min %.1f median %.1f | intervals/s/core max %.3g "
                "median %.3g | samples/s/core max %.3g median %.3g | %llu intervals, %llu samples, %llu fallbacks\n",
                traversal->name(), build, double(traversal->memoryBytes()) / double(mesh.cellCount()), f.min, f.median,
                1e3 * double(last.traversal.intervals) / (f.min * cores), iv.median,
                1e3 * double(last.samples) / (f.min * cores), sm.median,
                static_cast<unsigned long long>(last.traversal.intervals),
                static_cast<unsigned long long>(last.samples),
                static_cast<unsigned long long>(last.traversal.fallbacks));
    if (restarted) {
      const double cells = double(mesh.cellCount());
      const std::uint64_t renderPeak = vrf::peakResidentBytes();
      std::printf("%-10s peak RSS while rendering %.1f MB (%.1f B/cell; held before the build %.1f MB, %.1f B/cell)\n",
                  traversal->name(), double(renderPeak) / 1e6, double(renderPeak) / cells,
                  double(heldBefore) / 1e6, double(heldBefore) / cells);
    }
  }
  std::printf("peak RSS of the whole run %.1f MB (%.1f B/cell; generation and pipeline %.1f MB)\n",
              double(std::max(setupPeak, vrf::peakResidentBytes())) / 1e6,
              double(std::max(setupPeak, vrf::peakResidentBytes())) / double(mesh.cellCount()),
              double(setupPeak) / 1e6);
  return 0;
}
