#include "vrf/render/render_job.h"

#include <algorithm>
#include <charconv>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>
#include <nlohmann/json.hpp>

#include "frame_source.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/output_plan.h"
#include "vrf/core/parallel.h"
#include "vrf/core/process_memory.h"
#include "vrf/core/version_config.h"
#include "vrf/image/auto_exposure.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/io/mesh_counts.h"
#include "vrf/io/mesh_files.h"
#include "vrf/render/mesh_frames.h"
#include "vrf/parallel/compositing.h"
#include "vrf/render/camera_framing.h"
#include "vrf/render/frame_selection.h"
#include "vrf/render/framing_points.h"
#include "vrf/render/scene_input.h"
#include "vrf/render/series_input.h"
#include "vrf/render/phase_progress.h"
#include "vrf/render/prepared_cache.h"
#include "vrf/render/stored_steps.h"
#include "vrf/render/work_budget.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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

// Scenes up to this size go into the EXR header whole; a larger one (a huge transfer function)
// would make the header dwarf a small image, so the header then holds its size and digest only.
constexpr std::size_t kSceneHeaderBytes = 64 * 1024;

/// FNV-1a, 64 bit: enough to tell two scene texts apart (not a security digest).
std::string sceneDigest(std::string_view text) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return std::string("fnv1a64:") + hex;
}

/// The shortest decimal text that reads back as `value` exactly.
std::string roundTripText(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

/// `timeText`: the frame's time in a time series ("vrf/time"); empty for other frames.
image::ExrAttributes frameAttributes(const SceneDesc& scene, const CameraDesc& camera, const std::string& timeText) {
  image::ExrAttributes attributes{{"vrf/version", VRF_VERSION_STRING},
                                  {"vrf/scene_digest", sceneDigest(scene.sourceText)},
                                  {"vrf/camera", cameraJson(camera)}};
  if (!timeText.empty()) attributes["vrf/time"] = timeText;
  if (scene.sourceText.size() <= kSceneHeaderBytes) {
    attributes["vrf/scene"] = scene.sourceText;
  } else {
    attributes["vrf/scene_bytes"] = std::to_string(scene.sourceText.size());
  }
  return attributes;
}

/// The PNG preview beside an EXR frame.
fs::path previewPath(const fs::path& exr) {
  fs::path png = exr;
  png.replace_extension(".png");
  return png;
}

/// Every output of the run, planned before anything is loaded or rendered.
struct RunOutputs {
  OutputPlan plan;
  std::vector<std::size_t> exr, png;  ///< Plan indices per frame (png empty without previews).
  std::optional<std::size_t> timings;
};

/// The pre-flight: registers every input of the run (scene, mesh, .pvtu pieces, timesteps) and
/// every output (each frame's EXR and PNG, the timings), refusing a bad output path now rather
/// than after the render, and checks that every timestep file can be read.
void planOutputs(RunOutputs& outputs, const SceneDesc& scene, const RenderJobOptions& options, int frameCount,
                 const std::vector<int>& frames) {
  OutputPlan& plan = outputs.plan;
  for (const fs::path& input : options.inputPaths) plan.addInput(input);
  const auto addMesh = [&](const fs::path& path) {
    for (const fs::path& file : io::meshFiles(path)) plan.addInput(file);
  };
  if (scene.input.generator.empty() && !scene.input.file.empty())
    addMesh(resolveInputPath(options.sceneDirectory, scene.input.file));
  // The first file of the sequence: the mesh file, or with a generator the first timestep. Every
  // timestep must declare its counts (io::peekMeshCounts reads only the head).
  std::optional<fs::path> firstFile;
  if (scene.input.generator.empty() && !scene.input.file.empty())
    firstFile = resolveInputPath(options.sceneDirectory, scene.input.file);
  std::optional<io::MeshCounts> firstCounts;
  const auto checkCounts = [&](const fs::path& path) {
    if (options.timestepsMayChangeMesh) return;  // a time series may change its mesh
    if (!firstFile) firstFile = path;
    if (!firstCounts) firstCounts = io::peekMeshCounts(*firstFile);
    if (path == *firstFile) return;
    const io::MeshCounts counts = io::peekMeshCounts(path);
    const auto differ = [&](const std::optional<std::uint64_t>& a, const std::optional<std::uint64_t>& b,
                            const char* what) {
      if (a && b && *a != *b)
        throwInputError(path.string(), "input.timesteps",
                        "the timestep has " + std::to_string(*b) + " " + what + ", the first file " +
                            firstFile->string() + " has " + std::to_string(*a) +
                            "; every timestep must have the first file's mesh");
    };
    differ(firstCounts->nodes, counts.nodes, "nodes");
    differ(firstCounts->cells, counts.cells, "cells");
  };
  for (const std::string& step : scene.input.timesteps) {
    const fs::path path = resolveInputPath(options.sceneDirectory, step);
    // Every timestep is checked before the first frame renders, so that a missing one does not
    // stop a sequence half way.
    std::error_code error;
    if (!fs::exists(path, error)) throwInputError(path.string(), "input.timesteps", "the timestep file does not exist");
    if (!fs::is_regular_file(path, error)) throwInputError(path.string(), "input.timesteps", "is not a regular file");
    if (!std::ifstream(path, std::ios::binary)) throwInputError(path.string(), "input.timesteps", "cannot be read");
    checkCounts(path);
    addMesh(path);
  }

  const fs::path output = scene.output;
  std::string extension = output.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  if (extension == ".png")
    throwInputError(output.string(), "output",
                    "names a PNG, but a render writes an OpenEXR frame: give NAME.exr (the PNG preview is written "
                    "beside it as NAME.png)");
  for (const int frame : frames) {
    const fs::path exr = framePath(output, frame, frameCount);
    outputs.exr.push_back(plan.addOutput(exr, "output"));
    if (scene.image.png) outputs.png.push_back(plan.addOutput(previewPath(exr), "PNG preview"));
  }
  if (!options.timingsPath.empty()) outputs.timings = plan.addOutput(options.timingsPath, "--timings");
}

/// The preview exposure of the run: the scene's, or the automatic one of its first frame `img`
/// (on the writer, after compositing: the image every thread and rank count agrees on).
double previewExposure(const SceneDesc& scene, const image::Image& img) {
  return scene.image.exposure ? *scene.image.exposure : image::automaticExposure(img);
}

/// Encodes a frame's EXR and PNG into their temporaries, then commits both together. `slot` is
/// the frame's place among the frames the run renders. With a preview, the EXR header records
/// its exposure, so that the PNG can be made again from the EXR.
void writeFrame(const image::Image& img, RunOutputs& outputs, std::size_t slot, const SceneDesc& scene,
                const CameraDesc& camera, const std::string& timeText, double exposure) {
  const std::size_t index = slot;
  const std::size_t exr = outputs.exr[index];
  image::ExrOptions options;
  options.rgbaType = scene.image.half ? image::ExrPixelType::Half : image::ExrPixelType::Float;
  options.attributes = frameAttributes(scene, camera, timeText);
  if (scene.image.png) {
    char stops[32];
    std::snprintf(stops, sizeof stops, "%.9g", static_cast<double>(static_cast<float>(exposure)));
    options.attributes["vrf/preview_exposure"] = stops;
    options.attributes["vrf/preview_exposure_rule"] =
        scene.image.exposure ? "image.exposure" : "automatic: 99th percentile of covered luminance at 0.8";
  }
  outputs.plan.open(exr).write(image::encodeExr(img, outputs.plan.outputPath(exr).string(), options));
  if (scene.image.png) {
    const std::size_t png = outputs.png[index];
    image::PreviewOptions preview;
    preview.exposure = static_cast<float>(exposure);
    outputs.plan.open(png).write(
        image::encodePng(image::encodePreview(img, preview), outputs.plan.outputPath(png).string()));
  }
  outputs.plan.commit();
}

}  // namespace

CameraDesc resolveCamera(const SceneDesc& scene, const Bounds3f& bounds, std::span<const Vec3d> hullPoints) {
  if (!scene.camera.automatic) return scene.camera.desc;
  const CameraDesc& given = scene.camera.desc;
  FramingView view;
  // Look along +y, up +z (a side view of a cylinder standing on z), unless view_up says otherwise.
  view.viewDirection = Vec3d(0.0, 1.0, 0.0);
  if (std::abs(given.viewUp.normalized().dot(view.viewDirection)) > 0.99) view.viewDirection = Vec3d(1.0, 0.0, 0.0);
  view.viewUp = given.viewUp;
  view.viewAngle = given.viewAngle;
  view.projection = given.projection;
  view.aspect = static_cast<double>(scene.image.width) / scene.image.height;
  // An orbit keeps the distance of its first frame: fit the box from every frame's direction.
  std::vector<double> orbitDegrees;
  const int orbitFrames = scene.frames.orbitFrames;
  for (int frame = 0; frame < orbitFrames && orbitFrames > 1; ++frame)
    orbitDegrees.push_back(scene.frames.orbitDegrees * frame / orbitFrames);
  view.orbitDegrees = orbitDegrees;
  view.hullPoints = hullPoints;
  return fitBounds(bounds, view);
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
    throwInputError("scene", "image.depth", "not available with more than one MPI rank (run one rank for depth)");
  if (scene.image.sampleCountChannel)
    throwInputError("scene", "image.sample_count", "not available with more than one MPI rank");
}

namespace {

/// `count` per second of render time per core (threads x ranks); 0 before anything rendered.
double perCoreRate(std::uint64_t count, const RenderReport& report) {
  const double coreSeconds = report.times.render * report.threads * report.ranks;
  return coreSeconds > 0 ? static_cast<double>(count) / coreSeconds : 0.0;
}

void writeTimings(const RenderReport& report, int frames, OutputPlan& plan, std::size_t index) {
  const PhaseTimes& t = report.times;
  std::vector<std::uint64_t> sent(report.loadBytesSent.size());
  for (std::size_t r = 0; r < sent.size(); ++r) sent[r] = report.loadBytesSent[r] + report.compositeBytesSent[r];
  const nlohmann::json json{
      {"ranks", report.ranks},
      {"threads", report.threads},
      {"cells", report.cells},
      {"frames", frames},
      {"traversal_builds", report.traversalBuilds},
      // Whether the input was a prepared cache (vrf prepare), and when the first frame's rays began.
      {"input_cache", report.inputCache},
      {"seconds_to_first_render", report.firstRenderStart},
      {"times",
       {{"load", t.load}, {"pipeline", t.pipeline}, {"bvh", t.bvh}, {"render", t.render}, {"composite", t.composite},
        {"write", t.write}, {"total", t.total}}},
      // The steps of times.bvh (each the slowest rank's): triangle codes, face table, BVHs.
      {"bvh_steps",
       {{"triangle_codes", report.traversalBuildTimes.triangleCodes},
        {"face_topology", report.traversalBuildTimes.faceTopology},
        {"boundary_bvh", report.traversalBuildTimes.boundaryBvh},
        {"cell_bvh", report.traversalBuildTimes.cellBvh}}},
      // The steps of times.load in a distributed job (each the slowest rank's; zero in one process).
      {"load_steps",
       {{"read", report.loadSteps.read}, {"decomposition", report.loadSteps.decomposition},
        {"pack", report.loadSteps.pack}, {"exchange", report.loadSteps.exchange},
        {"assembly", report.loadSteps.assembly}, {"classify", report.loadSteps.classify}}},
      {"peak_rss_bytes", report.peakResidentBytes},
      {"bytes_sent", sent},
      {"bytes_sent_load", report.loadBytesSent},
      {"bytes_sent_composite", report.compositeBytesSent},
      {"intervals", report.totals.traversal.intervals},
      {"samples", report.totals.samples},
      {"intervals_per_second_per_core", perCoreRate(report.totals.traversal.intervals, report)},
      {"samples_per_second_per_core", perCoreRate(report.totals.samples, report)}};
  plan.open(index).write(json.dump(2) + "\n");
  plan.commit();
}

}  // namespace

RenderReport runRenderJob(const SceneDesc& givenScene, const RenderJobOptions& givenOptions, parallel::Communicator* comm) {
  const auto jobStart = Clock::now();
  RenderReport report;
  // A time series input becomes a timestep sequence whose meshes may change (series_input.h).
  SceneDesc scene = givenScene;
  RenderJobOptions options = givenOptions;
  const std::optional<SeriesInput> series = expandTimeSeries(scene, options.sceneDirectory);
  if (series) {
    options.inputPaths.push_back(series->collection);
    options.timestepsMayChangeMesh = true;
  }
  // So does one file storing several time steps (stored_steps.h): frame k reads its k-th step.
  const std::optional<StoredStepsInput> stored =
      series ? std::nullopt : findStoredSteps(scene, options.sceneDirectory);
  if (stored) options.timestepsMayChangeMesh = stored->meshMayChange;
  ThreadLimit limit(scene.threads);
  // A prepared cache names its stored arrays in the scene; stale or mismatched ones stop here.
  const bool cachedInput = adaptSceneToPreparedCache(scene, options.sceneDirectory, comm ? comm->size() : 1);
  // Everything that differs between one process and one rank of many lives behind this.
  const std::unique_ptr<FrameSource> frameSource = makeFrameSource(scene, options, comm);
  report.threads = activeThreadCount();
  report.ranks = frameSource->ranks();
  const int rank = frameSource->rank();
  const bool writer = rank == 0;
  checkJob(scene, report.ranks);

  const int orbitFrames = std::max(1, scene.frames.orbitFrames);
  const int timestepFrames =
      stored ? static_cast<int>(stored->steps.size()) : 1 + static_cast<int>(scene.input.timesteps.size());
  const int frameCount = std::max(orbitFrames, timestepFrames);
  const std::vector<int> frames =
      scene.frames.select.empty()
          ? selectFrames(FrameSelection{}, frameCount, "scene", "frames.select")
          : selectFrames(parseFrameSelection(scene.frames.select, "scene", "frames.select"), frameCount, "scene",
                         "frames.select");
  const int selectedCount = static_cast<int>(frames.size());
  RunOutputs outputs;
  planOutputs(outputs, scene, options, frameCount, frames);
  if (stored) checkStoredSteps(*stored, frames);
  int framesWritten = 0;

  std::unique_ptr<accel::CellTraversal> traversal;
  std::optional<PreparedField> field;
  std::optional<VolumeRenderer> renderer;
  std::optional<CameraDesc> baseCamera;
  std::optional<double> exposure;  // The preview's, decided on the first frame.
  std::optional<double> firstRenderStart;  // Seconds from the job's start to the first frame's rays.
  const bool showProgress = !options.quiet && writer;

  // A failure after the first frame keeps the frames already written (each is complete) and says so.
  try {
  for (std::size_t slot = 0; slot < frames.size(); ++slot) {
    const int frame = frames[slot];
    const bool newData = slot == 0 || timestepFrames > 1;
    if (newData) {
      auto start = Clock::now();
      renderer.reset();
      field.reset();
      // Frame f of a timestep sequence is timestep f - 1 (-1: the input file), of stored steps the
      // input file's step stored->steps[f]; an orbit has one input.
      const auto f = static_cast<std::size_t>(frame);
      bool geometryChanged = false;
      {
        PhaseProgress progress(showProgress, cachedInput ? "load (prepared cache)" : "load");
        geometryChanged = stored ? frameSource->load(-1, stored->steps[f])
                                 : frameSource->load(timestepFrames > 1 ? frame - 1 : -1, 0);
      }
      const mesh::HexMesh& mesh = frameSource->mesh();
      report.times.load += secondsSince(start);
      report.cells = frameSource->globalCells();
      report.nodes = mesh.nodeCount();

      if (geometryChanged) {
        PhaseProgress progress(showProgress, "face topology + BVH");
        start = Clock::now();
        traversal.reset();
        FrameSource::StoredFaceTable table = frameSource->takeStoredFaceTable();
        double storedTopologySeconds = 0.0;
        if (!mesh.cells.empty() && !table.neighbourCells.empty() &&
            scene.sampling.traversal == accel::TraversalKind::FaceWalk) {
          // The cache's table: checked and taken over, not matched again.
          const auto tableStart = Clock::now();
          accel::FaceTopology topology = accel::FaceTopology::fromStored(
              mesh.cellCount(), std::move(table.neighbourCells), std::move(table.neighbourFaces), frameSource->source());
          table = {};
          storedTopologySeconds = secondsSince(tableStart);
          traversal = accel::makeFaceWalkTraversal(mesh, std::move(topology));
        } else if (!mesh.cells.empty()) {
          try {
            traversal = accel::makeCellTraversal(mesh, scene.sampling.traversal);
          } catch (const InputError& e) {
            // Face matching names the cells of the mesh it saw; the user knows the file's numbers.
            if (const mesh::SpatialOrder* order = frameSource->spatialOrder())
              throw InputError(mesh::withInputCellNumbers(e.what(), *order));
            throw;
          }
        }
        report.times.bvh += secondsSince(start);
        if (traversal) {
          report.traversalBuildTimes += traversal->buildTimes();
          report.traversalBuildTimes.faceTopology += storedTopologySeconds;
        }
        report.accelBytes = traversal ? traversal->memoryBytes() : 0;
        ++report.traversalBuilds;
      }

      start = Clock::now();
      {
        PhaseProgress progress(showProgress, scene.model == VisualModel::Scalar ? "pipeline (scalar)" : "pipeline (gradient)");
        field.emplace(prepareField(mesh, scene, frameSource->source(), frameSource->fieldContext(),
                                   frameSource->takeStoredPreparation()));
        RenderParameters parameters = resolveParameters(scene, *field);
        checkWorkBudget(parameters, *field, scene.image.width, scene.image.height);
        frameSource->adaptParameters(parameters);
        if (traversal) renderer.emplace(*field, *traversal, parameters, frameSource->sampleRegion());
      }
      report.times.pipeline += secondsSince(start);
      if (!baseCamera) {
        const DistributedFieldContext* context = frameSource->fieldContext();
        const std::vector<Vec3d> hull =
            scene.camera.automatic
                ? meshFramingPoints(mesh.points, field->bounds, context ? context->communicator : nullptr)
                : std::vector<Vec3d>{};
        baseCamera = resolveCamera(scene, field->bounds, hull);
      }
    }

    const CameraDesc cameraDesc = frameCamera(scene, *baseCamera, frame);
    const Camera camera(cameraDesc, scene.image.width, scene.image.height);
    auto start = Clock::now();
    if (!firstRenderStart) firstRenderStart = secondsSince(jobStart);
    FrameStats stats;
    image::Image img;
    {
      PhaseProgress progress(showProgress,
                             selectedCount > 1 ? "render frame " + std::to_string(slot + 1) + "/" + std::to_string(selectedCount) : "render");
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
      const auto f = static_cast<std::size_t>(frame);
      const std::string timeText = series   ? roundTripText(series->times[f])
                                   : stored ? roundTripText(stored->times[f])
                                            : std::string();
      PhaseProgress progress(showProgress, "write");
      if (!exposure) exposure = previewExposure(scene, img);
      writeFrame(img, outputs, slot, scene, cameraDesc, timeText, *exposure);
      report.exrFiles.push_back(outputs.plan.outputPath(outputs.exr[slot]));
      ++framesWritten;
      report.times.write += secondsSince(start);
    }
  }
  } catch (const InputError& error) {
    if (framesWritten == 0) throw;
    throw InputError(std::string(error.what()) + " (" + std::to_string(framesWritten) + " of " +
                     std::to_string(selectedCount) + " frames were written before the failure, up to " +
                     report.exrFiles.back().string() + ")");
  }
  report.times.total = secondsSince(jobStart);
  report.inputCache = cachedInput;
  report.firstRenderStart = firstRenderStart.value_or(0.0);

  const auto ranks = static_cast<std::size_t>(report.ranks);
  report.peakResidentBytes.assign(ranks, 0);
  report.loadBytesSent.assign(ranks, 0);
  report.compositeBytesSent.assign(ranks, 0);
  report.peakResidentBytes[static_cast<std::size_t>(rank)] = peakResidentBytes();
  report.loadBytesSent[static_cast<std::size_t>(rank)] = frameSource->loadBytesSent();
  report.compositeBytesSent[static_cast<std::size_t>(rank)] = frameSource->compositeBytesSent();
  report.loadSteps = frameSource->loadSteps();
  frameSource->makeReportGlobal(report);

  if (writer && outputs.timings) writeTimings(report, selectedCount, outputs.plan, *outputs.timings);
  if (writer && !options.quiet) {
    const PhaseTimes& t = report.times;
    const std::string ranksText = frameSource->distributed() ? std::to_string(report.ranks) + " rank(s) x " : "";
    char compositeText[64] = "";
    if (frameSource->distributed()) std::snprintf(compositeText, sizeof compositeText, "composite %.3f s, ", t.composite);
    std::fprintf(stderr,
                 "vrf: %zu cells, %d frame(s), %s%d thread(s): load %.3f s, pipeline %.3f s, BVH %.3f s, render %.3f s, "
                 "%swrite %.3f s; %.3g intervals/s/core, %.3g samples/s/core\n",
                 report.cells, selectedCount, ranksText.c_str(), report.threads, t.load, t.pipeline, t.bvh, t.render,
                 compositeText, t.write,
                 perCoreRate(report.totals.traversal.intervals, report), perCoreRate(report.totals.samples, report));
  }
  return report;
}

}  // namespace vrf::render
