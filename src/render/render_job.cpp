#include "vrf/render/render_job.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/core/version_config.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/parallel/compositing.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/process_memory.h"
#include "frame_source.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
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

void checkJob(const SceneDesc& scene, int ranks) {
  if (scene.frames.orbitFrames > 1 && !scene.input.timesteps.empty())
    throwInputError("scene", "frames.orbit", "an orbit and a timestep sequence cannot be combined");
  if (ranks <= 1) return;
  if (scene.image.depthChannel)
    throwInputError("scene", "image.depth_channel", "not available with more than one MPI rank (run one rank for depth)");
  if (scene.image.sampleCountChannel)
    throwInputError("scene", "image.sample_count_channel", "not available with more than one MPI rank");
}

namespace {

/// `count` per second of render time per core (threads x ranks); 0 before anything rendered.
double perCoreRate(std::uint64_t count, const RenderReport& report) {
  const double coreSeconds = report.times.render * report.threads * report.ranks;
  return coreSeconds > 0 ? static_cast<double>(count) / coreSeconds : 0.0;
}

void writeTimings(const RenderReport& report, int frames, const fs::path& path) {
  const PhaseTimes& t = report.times;
  std::vector<std::uint64_t> sent(report.loadBytesSent.size());
  for (std::size_t r = 0; r < sent.size(); ++r) sent[r] = report.loadBytesSent[r] + report.compositeBytesSent[r];
  const nlohmann::json json{
      {"ranks", report.ranks},
      {"threads", report.threads},
      {"cells", report.cells},
      {"frames", frames},
      {"times",
       {{"load", t.load}, {"pipeline", t.pipeline}, {"bvh", t.bvh}, {"render", t.render}, {"composite", t.composite},
        {"write", t.write}, {"total", t.total}}},
      {"peak_rss_bytes", report.peakResidentBytes},
      {"bytes_sent", sent},
      {"bytes_sent_load", report.loadBytesSent},
      {"bytes_sent_composite", report.compositeBytesSent},
      {"intervals", report.totals.traversal.intervals},
      {"samples", report.totals.samples},
      {"intervals_per_second_per_core", perCoreRate(report.totals.traversal.intervals, report)},
      {"samples_per_second_per_core", perCoreRate(report.totals.samples, report)}};
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  AtomicOutputFile file(path);
  file.write(json.dump(2) + "\n");
  file.commit();
}

}  // namespace

RenderReport runRenderJob(const SceneDesc& scene, const RenderJobOptions& options, parallel::Communicator* comm) {
  const auto jobStart = Clock::now();
  RenderReport report;
  ThreadLimit limit(scene.threads);
  // Everything that differs between one process and one rank of many lives behind this.
  const std::unique_ptr<FrameSource> frameSource = makeFrameSource(scene, options, comm);
  report.threads = activeThreadCount();
  report.ranks = frameSource->ranks();
  const int rank = frameSource->rank();
  const bool writer = rank == 0;
  checkJob(scene, report.ranks);

  const int orbitFrames = std::max(1, scene.frames.orbitFrames);
  const int timestepFrames = 1 + static_cast<int>(scene.input.timesteps.size());
  const int frameCount = std::max(orbitFrames, timestepFrames);

  std::unique_ptr<accel::CellTraversal> traversal;
  std::optional<PreparedField> field;
  std::optional<VolumeRenderer> renderer;
  std::optional<CameraDesc> baseCamera;

  for (int frame = 0; frame < frameCount; ++frame) {
    const bool newData = frame == 0 || timestepFrames > 1;
    if (newData) {
      auto start = Clock::now();
      renderer.reset();
      field.reset();
      const bool geometryChanged = frameSource->load(frame - 1);
      const mesh::HexMesh& mesh = frameSource->mesh();
      report.times.load += secondsSince(start);
      report.cells = frameSource->globalCells();
      report.nodes = mesh.nodeCount();

      if (geometryChanged) {
        start = Clock::now();
        traversal.reset();
        if (!mesh.cells.empty())
          traversal = accel::makeCellTraversal(mesh, scene.sampling.traversal == TraversalKind::AllHits
                                                         ? accel::TraversalKind::AllHits
                                                         : accel::TraversalKind::FaceWalk);
        report.times.bvh += secondsSince(start);
        report.accelBytes = traversal ? traversal->memoryBytes() : 0;
      }

      start = Clock::now();
      field.emplace(prepareField(mesh, scene, frameSource->source(), frameSource->fieldContext()));
      RenderParameters parameters = resolveParameters(scene, *field);
      frameSource->adaptParameters(parameters);
      if (traversal) renderer.emplace(*field, *traversal, parameters, frameSource->sampleRegion());
      report.times.pipeline += secondsSince(start);
      if (!baseCamera) baseCamera = resolveCamera(scene, field->bounds);
    }

    const CameraDesc cameraDesc =
        orbitFrames > 1 ? orbit(*baseCamera, scene.frames.orbitDegrees * frame / orbitFrames) : *baseCamera;
    const Camera camera(cameraDesc, scene.image.width, scene.image.height);
    auto start = Clock::now();
    FrameStats stats;
    image::Image img;
    {
      ProgressLine progress(!options.quiet && writer,
                            frameCount > 1 ? "frame " + std::to_string(frame + 1) + "/" + std::to_string(frameCount) : "render");
      if (renderer) {
        img = renderer->render(camera, stats, [&](double f) { progress.update(f); });
      } else {
        img = parallel::toImage(parallel::RgbaImage::transparent(camera.width(), camera.height()));
      }
    }
    stats.seconds = secondsSince(start);
    report.times.render += stats.seconds;
    report.totals.traversal += stats.traversal;
    report.totals.samples += stats.samples;
    report.totals.newtonFailures += stats.newtonFailures;
    report.totals.seconds += stats.seconds;

    report.times.composite += frameSource->composite(img, cameraDesc, camera);

    if (writer) {
      start = Clock::now();
      const fs::path exr = framePath(scene.output, frame, frameCount);
      writeFrame(img, exr, scene, cameraDesc);
      report.exrFiles.push_back(exr);
      report.times.write += secondsSince(start);
    }
  }
  report.times.total = secondsSince(jobStart);

  const auto ranks = static_cast<std::size_t>(report.ranks);
  report.peakResidentBytes.assign(ranks, 0);
  report.loadBytesSent.assign(ranks, 0);
  report.compositeBytesSent.assign(ranks, 0);
  report.peakResidentBytes[static_cast<std::size_t>(rank)] = peakResidentBytes();
  report.loadBytesSent[static_cast<std::size_t>(rank)] = frameSource->loadBytesSent();
  report.compositeBytesSent[static_cast<std::size_t>(rank)] = frameSource->compositeBytesSent();
  frameSource->makeReportGlobal(report);

  if (writer && !options.timingsPath.empty()) writeTimings(report, frameCount, options.timingsPath);
  if (writer && !options.quiet) {
    const PhaseTimes& t = report.times;
    const std::string ranksText = frameSource->distributed() ? std::to_string(report.ranks) + " rank(s) x " : "";
    char compositeText[64] = "";
    if (frameSource->distributed()) std::snprintf(compositeText, sizeof compositeText, "composite %.3f s, ", t.composite);
    std::fprintf(stderr,
                 "vrf: %zu cells, %d frame(s), %s%d thread(s): load %.3f s, pipeline %.3f s, BVH %.3f s, render %.3f s, "
                 "%swrite %.3f s; %.3g intervals/s/core, %.3g samples/s/core\n",
                 report.cells, frameCount, ranksText.c_str(), report.threads, t.load, t.pipeline, t.bvh, t.render,
                 compositeText, t.write,
                 perCoreRate(report.totals.traversal.intervals, report), perCoreRate(report.totals.samples, report));
  }
  return report;
}

}  // namespace vrf::render
