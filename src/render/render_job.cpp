#include "vrf/render/render_job.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/core/version_config.h"
#include "vrf/gen/generator.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

fs::path resolve(const fs::path& base, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? p : base / p;
}

mesh::HexMesh loadInput(const SceneDesc& scene, const RenderJobOptions& options, std::string& source) {
  if (!scene.input.generator.empty()) {
    gen::GenerateOptions g;
    g.flow = scene.input.generator;
    g.parameters = scene.input.parameters;
    g.jitter = scene.input.jitter;
    g.seed = scene.input.seed;
    if (scene.input.resolution.size() == 3) {
      g.resolution = std::array<int, 3>{scene.input.resolution[0], scene.input.resolution[1], scene.input.resolution[2]};
    } else if (scene.input.resolution.size() == 1) {
      const gen::Dataset probe(g);
      g.resolution = gen::parseResolution(std::to_string(scene.input.resolution[0]), probe.flow().domain().resolution);
    }
    source = "generator " + g.flow;
    return gen::generateMesh(g);
  }
  const fs::path path = resolve(options.sceneDirectory, scene.input.file);
  source = path.string();
  io::LoadedMesh loaded = io::readMesh(path, {options.validation});
  if (!options.quiet)
    for (const std::string& w : loaded.warnings) std::fprintf(stderr, "vrf: %s\n", w.c_str());
  return std::move(loaded.mesh);
}

/// Replaces the point data of `mesh` by that of timestep file `path`, which must hold the same mesh.
void loadTimestep(mesh::HexMesh& mesh, const fs::path& path, const RenderJobOptions& options) {
  io::LoadedMesh next = io::readMesh(path, {options.validation});
  if (next.mesh.nodeCount() != mesh.nodeCount() || next.mesh.cellCount() != mesh.cellCount() ||
      next.mesh.cells != mesh.cells || next.mesh.points != mesh.points)
    throwInputError(path.string(), "mesh", "differs from the first timestep's mesh (a sequence must share one mesh)");
  mesh.pointData = std::move(next.mesh.pointData);
  mesh.cellData = std::move(next.mesh.cellData);
}

/// Progress on stderr: percent, elapsed and ETA, redrawn in place; only on a terminal.
class ProgressLine {
 public:
  ProgressLine(bool enabled, std::string label) : enabled_(enabled && ::isatty(2)), label_(std::move(label)) {}
  void update(double fraction) {
    if (!enabled_) return;
    std::lock_guard lock(mutex_);
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const double elapsed = secondsSince(start_);
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "\r%s %3d%%  elapsed %.1fs  ETA %.1fs ", label_.c_str(), percent, elapsed, eta);
    std::fflush(stderr);
  }
  ~ProgressLine() {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\r\033[K");
  }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

 private:
  bool enabled_;
  std::string label_;
  std::mutex mutex_;
  int last_ = -1;
  Clock::time_point start_ = Clock::now();
};

std::string cameraJson(const CameraDesc& c) {
  const auto v = [](const Vec3d& x) { return nlohmann::json{x.x(), x.y(), x.z()}; };
  return nlohmann::json{{"position", v(c.position)},
                        {"focal_point", v(c.focalPoint)},
                        {"view_up", v(c.viewUp)},
                        {"view_angle", c.viewAngle},
                        {"parallel_scale", c.parallelScale},
                        {"projection", c.projection == Projection::Perspective ? "perspective" : "orthographic"}}
      .dump();
}

void writeFrame(const image::Image& img, const fs::path& exr, const SceneDesc& scene, const CameraDesc& camera) {
  if (exr.has_parent_path()) fs::create_directories(exr.parent_path());
  image::ExrOptions options;
  options.rgbaType = scene.image.half ? image::ExrPixelType::Half : image::ExrPixelType::Float;
  options.attributes = {{"vrf/version", VRF_VERSION_STRING}, {"vrf/scene", scene.sourceText}, {"vrf/camera", cameraJson(camera)}};
  image::writeExr(img, exr, options);
  if (scene.image.png) {
    image::PreviewOptions preview;
    preview.exposure = static_cast<float>(scene.image.exposure);
    fs::path png = exr;
    png.replace_extension(".png");
    image::writePngPreview(img, png, preview);
  }
}

}  // namespace

CameraDesc resolveCamera(const SceneDesc& scene, const Bounds3f& bounds) {
  if (!scene.camera.automatic) return scene.camera.desc;
  const CameraDesc& given = scene.camera.desc;
  // Look along +y, up +z (a side view of a cylinder standing on z), unless view_up says otherwise.
  Vec3d viewDirection(0.0, 1.0, 0.0);
  if (std::abs(given.viewUp.normalized().dot(viewDirection)) > 0.99) viewDirection = Vec3d(1.0, 0.0, 0.0);
  CameraDesc desc = frameBounds(bounds, viewDirection, given.viewUp, given.viewAngle, given.projection);
  if (desc.projection == Projection::Orthographic && !bounds.empty()) {
    // Fit the projected box tightly: half of its larger screen extent, 5 % margin.
    const double aspect = static_cast<double>(scene.image.width) / scene.image.height;
    const Vec3d forward = viewDirection.normalized();
    const Vec3d right = forward.cross(given.viewUp).normalized(), up = right.cross(forward);
    double halfRight = 0.0, halfUp = 0.0;
    const Vec3d centre = desc.focalPoint;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3d p((corner & 1) ? bounds.upper.x() : bounds.lower.x(), (corner & 2) ? bounds.upper.y() : bounds.lower.y(),
                    (corner & 4) ? bounds.upper.z() : bounds.lower.z());
      halfRight = std::max(halfRight, std::abs((p - centre).dot(right)));
      halfUp = std::max(halfUp, std::abs((p - centre).dot(up)));
    }
    desc.parallelScale = 1.05 * std::max({halfUp, halfRight / aspect, 1e-30});
  }
  return desc;
}

fs::path framePath(const fs::path& output, int index, int count) {
  if (count <= 1) return output;
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%04d", index);
  fs::path p = output;
  p.replace_filename(output.stem().string() + suffix + output.extension().string());
  return p;
}

RenderReport runRenderJob(const SceneDesc& scene, const RenderJobOptions& options) {
  RenderReport report;
  ThreadLimit limit(scene.threads);
  report.threads = activeThreadCount();

  auto start = Clock::now();
  std::string source;
  mesh::HexMesh mesh = loadInput(scene, options, source);
  report.times.load += secondsSince(start);
  report.cells = mesh.cellCount();
  report.nodes = mesh.nodeCount();
  if (mesh.cells.empty()) throwInputError(source, "cells", "the mesh has no cells to render");

  start = Clock::now();
  const auto traversal = accel::makeCellTraversal(
      mesh, scene.sampling.traversal == TraversalKind::AllHits ? accel::TraversalKind::AllHits : accel::TraversalKind::FaceWalk);
  report.times.bvh += secondsSince(start);
  report.accelBytes = traversal->memoryBytes();

  const CameraDesc baseCamera = resolveCamera(scene, mesh.bounds());
  const int orbitFrames = std::max(1, scene.frames.orbitFrames);
  const int timestepFrames = 1 + static_cast<int>(scene.input.timesteps.size());
  const int frameCount = std::max(orbitFrames, timestepFrames);
  if (orbitFrames > 1 && timestepFrames > 1)
    throwInputError("scene", "frames.orbit", "an orbit and a timestep sequence cannot be combined");

  std::optional<PreparedField> field;
  std::optional<VolumeRenderer> renderer;
  for (int frame = 0; frame < frameCount; ++frame) {
    if (frame > 0 && timestepFrames > 1) {
      start = Clock::now();
      const fs::path path = resolve(options.sceneDirectory, scene.input.timesteps[static_cast<std::size_t>(frame - 1)]);
      renderer.reset();
      field.reset();
      loadTimestep(mesh, path, options);
      source = path.string();
      report.times.load += secondsSince(start);
    }
    if (!field) {
      start = Clock::now();
      field.emplace(prepareField(mesh, scene, source));
      renderer.emplace(*field, *traversal, resolveParameters(scene, *field));
      report.times.pipeline += secondsSince(start);
    }
    const CameraDesc cameraDesc =
        orbitFrames > 1 ? orbit(baseCamera, scene.frames.orbitDegrees * frame / orbitFrames) : baseCamera;
    const Camera camera(cameraDesc, scene.image.width, scene.image.height);
    start = Clock::now();
    FrameStats stats;
    image::Image img;
    {
      ProgressLine progress(!options.quiet, frameCount > 1 ? "frame " + std::to_string(frame + 1) + "/" + std::to_string(frameCount) : "render");
      img = renderer->render(camera, stats, [&](double f) { progress.update(f); });
    }
    stats.seconds = secondsSince(start);
    report.times.render += stats.seconds;
    report.totals.traversal += stats.traversal;
    report.totals.samples += stats.samples;
    report.totals.newtonFailures += stats.newtonFailures;
    report.totals.seconds += stats.seconds;

    start = Clock::now();
    const fs::path exr = framePath(scene.output, frame, frameCount);
    writeFrame(img, exr, scene, cameraDesc);
    report.exrFiles.push_back(exr);
    report.times.write += secondsSince(start);
  }

  if (!options.quiet) {
    const PhaseTimes& t = report.times;
    const double coreSeconds = t.render * report.threads;
    std::fprintf(stderr,
                 "vrf: %zu cells, %d frame(s), %d thread(s): load %.3f s, pipeline %.3f s, BVH %.3f s, render %.3f s, "
                 "write %.3f s; %.3g intervals/s/core, %.3g samples/s/core\n",
                 report.cells, frameCount, report.threads, t.load, t.pipeline, t.bvh, t.render, t.write,
                 coreSeconds > 0 ? double(report.totals.traversal.intervals) / coreSeconds : 0.0,
                 coreSeconds > 0 ? double(report.totals.samples) / coreSeconds : 0.0);
  }
  return report;
}

}  // namespace vrf::render
