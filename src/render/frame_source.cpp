#include "frame_source.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/distributed/domain_loading.h"
#include "vrf/gen/generator.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/prepared_cache.h"
#include "vrf/parallel/binary_swap.h"
#include "vrf/parallel/collective_failure.h"
#include "vrf/parallel/compositing.h"
#include "vrf/render/prepared_cache.h"
#include "vrf/render/render_margins.h"
#include "vrf/render/scene_arrays.h"
#include "vrf/render/scene_input.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

void printWarnings(const std::vector<std::string>& warnings, const RenderJobOptions& options) {
  if (!options.quiet)
    for (const std::string& w : warnings) std::fprintf(stderr, "vrf: %s\n", w.c_str());
}

mesh::HexMesh loadInput(const SceneDesc& scene, const RenderJobOptions& options, std::string& source,
                        std::optional<mesh::SpatialOrder>& order) {
  SceneInputMesh input = loadSceneInput(scene, options.sceneDirectory, options.validation);
  printWarnings(input.warnings, options);
  source = std::move(input.source);
  order = std::move(input.order);
  return std::move(input.mesh);
}

/// Loads timestep file `path` into `mesh`: only its point and cell data when `mesh` already holds
/// the same geometry (returns false), else the whole mesh (returns true). A new geometry after
/// the first is an error unless the options let timesteps change the mesh (a time series).
/// `order` is how `mesh` was renumbered from its file (mesh.reorder): a later step is renumbered
/// the same way before it is compared, so that its point and cell arrays line up with the nodes
/// and cells of `mesh`; a new geometry gets its own order.
bool loadTimestep(mesh::HexMesh& mesh, std::optional<mesh::SpatialOrder>& order, bool first, const fs::path& path,
                  std::size_t storedStep, const SceneDesc& scene, const RenderJobOptions& options) {
  io::LoadedMesh next = io::readMesh(path, {options.validation, io::defaultReadLimits(), storedStep});
  printWarnings(next.warnings, options);
  const bool sameCounts =
      !first && next.mesh.nodeCount() == mesh.nodeCount() && next.mesh.cellCount() == mesh.cellCount();
  if (sameCounts && order) mesh::applySpatialOrder(next.mesh, *order);
  const bool sameGeometry = sameCounts && next.mesh.cells == mesh.cells && next.mesh.points == mesh.points;
  if (sameGeometry) {
    mesh.pointData = std::move(next.mesh.pointData);
    mesh.cellData = std::move(next.mesh.cellData);
    return false;
  }
  if (!first && !options.timestepsMayChangeMesh)
    throwInputError(path.string(), "mesh", "differs from the first timestep's mesh (a sequence must share one mesh)");
  if (next.mesh.cells.empty()) throwInputError(path.string(), "cells", "the mesh has no cells to render");
  if (sameCounts && order) {
    // Already in the old order's numbering: the new order starts from there.
    if (std::optional<mesh::SpatialOrder> again = reorderForScene(next.mesh, scene))
      order = mesh::composeOrders(*order, *again);
  } else {
    order = reorderForScene(next.mesh, scene);
  }
  mesh = std::move(next.mesh);
  return true;
}

/// One process: the whole mesh, every sample, nothing to composite.
class SerialFrameSource final : public FrameSource {
 public:
  SerialFrameSource(const SceneDesc& scene, const RenderJobOptions& options) : scene_(scene), options_(options) {}

  bool load(int timestep, std::size_t storedStep) override {
    if (timestep < 0 && storedStep == 0 && scene_.input.generator.empty() &&
        io::isPreparedCachePath(scene_.input.file)) {
      // A prepared cache (adaptSceneToPreparedCache checked it against the scene): the mesh,
      // its data and the face table as `vrf prepare` left them, validated then.
      const fs::path path = resolveInputPath(options_.sceneDirectory, scene_.input.file);
      io::PreparedCacheContents cache = io::readPreparedCache(path);
      mesh_ = std::move(cache.mesh);
      order_.reset();  // The cache's mesh is in the order `vrf prepare` stored, its face table too.
      storedFaceTable_ = {std::move(cache.neighbourCells), std::move(cache.neighbourFaces)};
      // The flake models take the stored J over (prepareField) rather than copying it out of the
      // mesh; a scalar render may sample it as an array, so there it stays in the mesh.
      storedPreparation_ = storedFieldPreparation(cache.header);
      if (scene_.model != VisualModel::Scalar && scene_.input.gradientArray == io::kCachedGradientName)
        if (mesh::DataArray* gradient = mesh_.pointData.find(io::kCachedGradientName)) {
          storedPreparation_.gradient = std::move(*gradient);
          mesh_.pointData.remove(io::kCachedGradientName);
        }
      source_ = path.string();
      if (mesh_.cells.empty()) throwInputError(source_, "cells", "the mesh has no cells to render");
      loaded_ = true;
      return true;
    }
    if (timestep < 0 && storedStep == 0) {
      mesh_ = loadInput(scene_, options_, source_, order_);
      if (mesh_.cells.empty()) throwInputError(source_, "cells", "the mesh has no cells to render");
      convertCellData();
      loaded_ = true;
      return true;
    }
    // A later stored step of the input file is read like a timestep file: the mesh kept when
    // its geometry is the same.
    const fs::path path = resolveInputPath(
        options_.sceneDirectory,
        timestep < 0 ? scene_.input.file : scene_.input.timesteps[static_cast<std::size_t>(timestep)]);
    // A frame selection may start past the input file: then this timestep is the first mesh.
    const bool changed = loadTimestep(mesh_, order_, !loaded_, path, storedStep, scene_, options_);
    loaded_ = true;
    source_ = path.string();
    convertCellData();
    return changed;
  }
  std::size_t globalCells() const override { return mesh_.cellCount(); }
  const DistributedFieldContext* fieldContext() const override { return nullptr; }
  std::optional<SampleRegion> sampleRegion() const override { return std::nullopt; }
  void adaptParameters(RenderParameters&) const override {}
  double composite(image::Image&, const CameraDesc&, const Camera&) override { return 0.0; }
  int rank() const override { return 0; }
  int ranks() const override { return 1; }
  bool distributed() const override { return false; }
  std::uint64_t loadBytesSent() const override { return 0; }
  std::uint64_t compositeBytesSent() const override { return 0; }
  void makeReportGlobal(RenderReport&) override {}

 private:
  /// The scene's cell-only arrays as point data. Without a usable array, preparing the field
  /// reports it, at the same point of the job as before such arrays were converted.
  void convertCellData() {
    try {
      printWarnings(convertSceneCellData(mesh_, scene_, source_), options_);
    } catch (const InputError&) {
    }
  }

  const SceneDesc& scene_;
  const RenderJobOptions& options_;
  bool loaded_ = false;  ///< Whether mesh_ holds a mesh yet.
};

/// The rank image's colour over the background, once, after compositing.
void applyBackground(image::Image& img, const Vec3d& background) {
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double transparency = 1.0 - static_cast<double>(img.at(x, y, 3));
      for (int c = 0; c < 3; ++c)
        img.at(x, y, c) = static_cast<float>(static_cast<double>(img.at(x, y, c)) + transparency * background[c]);
    }
}

/// One rank of a distributed job: its share of the mesh (distributed::loadDomain), the samples
/// of its k-d block, and binary swap of the rank images in the blocks' visibility order.
class DistributedFrameSource final : public FrameSource {
 public:
  DistributedFrameSource(const SceneDesc& scene, const RenderJobOptions& options, parallel::Communicator& comm)
      : scene_(scene), options_(options), comm_(comm) {}

  bool load(int timestep, std::size_t storedStep) override {
    distributed::ShareSource input;
    input.timeStep = storedStep;
    const std::string& file =
        timestep >= 0 ? scene_.input.timesteps[static_cast<std::size_t>(timestep)] : scene_.input.file;
    if (timestep < 0 && !scene_.input.generator.empty()) {
      input.generator = generatorOptions(scene_.input);
    } else {
      input.file = resolveInputPath(options_.sceneDirectory, file);
    }
    input.validation = options_.validation;
    distributed::LocalDomain domain =
        distributed::loadDomain(input, renderMarginRule(scene_), comm_);
    printWarnings(domain.warnings, options_);
    // Cell data the scene samples came with the cells; every node of a core cell has all its
    // cells here, so its converted value is the one-process value (render/render_margins.h).
    try {
      const std::vector<std::string> notes = convertSceneCellData(domain.mesh, scene_, domain.source);
      if (comm_.rank() == 0) printWarnings(notes, options_);
    } catch (const InputError&) {
      // No usable array: prepareField reports it, agreed on by all ranks.
    }
    // A timestep keeps the traversal: only the point data changes. Its mesh must be the first
    // one (as in one process); the same mesh gives every rank the same block and cells again, so
    // a rank whose cells differ sees a different mesh, and the first such rank reports it.
    const bool geometryChanged = !domain_ || domain.mesh.cells != mesh_.cells || domain.mesh.points != mesh_.points;
    std::exception_ptr failure;
    if (domain_ && geometryChanged && !options_.timestepsMayChangeMesh) {
      try {
        throwInputError(domain.source, "mesh", "differs from the first timestep's mesh (a sequence must share one mesh)");
      } catch (...) {
        failure = std::current_exception();
      }
    }
    parallel::agreeOnFailure(comm_, failure);
    if (geometryChanged) {
      mesh_ = std::move(domain.mesh);
    } else {
      mesh_.pointData = std::move(domain.mesh.pointData);
      mesh_.cellData = std::move(domain.mesh.cellData);
    }
    domain.mesh = mesh::HexMesh{};
    source_ = domain.source;
    loadBytes_ += domain.bytesSent;
    loadSteps_ += domain.steps;
    domain_ = std::move(domain);
    context_ = DistributedFieldContext{&comm_, domain_->trustedNodes, domain_->bounds, domain_->defaultStep};
    return geometryChanged;
  }
  std::size_t globalCells() const override { return static_cast<std::size_t>(domain_->globalCells); }
  const DistributedFieldContext* fieldContext() const override { return &context_; }
  std::optional<SampleRegion> sampleRegion() const override {
    return SampleRegion{domain_->decomposition.get(), comm_.rank()};
  }
  // Ranks composite premultiplied colour; the background goes on once, on rank 0.
  void adaptParameters(RenderParameters& parameters) const override { parameters.background = Vec3d::Zero(); }

  double composite(image::Image& img, const CameraDesc& cameraDesc, const Camera& camera) override {
    const auto start = std::chrono::steady_clock::now();
    const parallel::KdDecomposition& kd = *domain_->decomposition;
    const std::vector<int> order = cameraDesc.projection == Projection::Perspective
                                       ? kd.visibilityOrder(cameraDesc.position.cast<float>())
                                       : kd.visibilityOrderOrthographic(camera.forward().cast<float>());
    const std::uint64_t before = comm_.bytesSent();
    parallel::BinarySwapResult composited = parallel::binarySwap(comm_, parallel::toRgba(img), order);
    compositeBytes_ += comm_.bytesSent() - before;
    if (comm_.rank() == 0) {
      img = parallel::toImage(composited.image);
      applyBackground(img, Vec3d(scene_.optics.background[0], scene_.optics.background[1], scene_.optics.background[2]));
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  int rank() const override { return comm_.rank(); }
  int ranks() const override { return comm_.size(); }
  bool distributed() const override { return true; }
  std::uint64_t loadBytesSent() const override { return loadBytes_; }
  std::uint64_t compositeBytesSent() const override { return compositeBytes_; }
  distributed::LoadSteps loadSteps() const override { return loadSteps_; }

  void makeReportGlobal(RenderReport& report) override {
    PhaseTimes& t = report.times;
    std::array<double, 7> times{t.load, t.pipeline, t.bvh, t.render, t.composite, t.write, t.total};
    comm_.allreduce(times, parallel::ReduceOp::Max);
    t = PhaseTimes{times[0], times[1], times[2], times[3], times[4], times[5], times[6]};
    accel::TraversalBuildTimes& b = report.traversalBuildTimes;
    std::array<double, 4> steps{b.triangleCodes, b.faceTopology, b.boundaryBvh, b.cellBvh};
    comm_.allreduce(steps, parallel::ReduceOp::Max);
    b = accel::TraversalBuildTimes{steps[0], steps[1], steps[2], steps[3]};
    distributed::LoadSteps& l = report.loadSteps;
    std::array<double, 6> load{l.read, l.decomposition, l.pack, l.exchange, l.assembly, l.classify};
    comm_.allreduce(load, parallel::ReduceOp::Max);
    l = distributed::LoadSteps{load[0], load[1], load[2], load[3], load[4], load[5]};
    std::array<std::uint64_t, 3> counts{report.totals.traversal.intervals, report.totals.samples,
                                        report.totals.newtonFailures};
    comm_.allreduce(counts, parallel::ReduceOp::Sum);
    report.totals.traversal.intervals = counts[0];
    report.totals.samples = counts[1];
    report.totals.newtonFailures = counts[2];
    // The most builds of any rank: a timestep that moves one rank's nodes rebuilds there only.
    report.traversalBuilds = static_cast<int>(
        comm_.allreduce(static_cast<std::uint64_t>(report.traversalBuilds), parallel::ReduceOp::Max));
    comm_.allreduce(report.peakResidentBytes, parallel::ReduceOp::Sum);
    comm_.allreduce(report.loadBytesSent, parallel::ReduceOp::Sum);
    comm_.allreduce(report.compositeBytesSent, parallel::ReduceOp::Sum);
  }

 private:
  const SceneDesc& scene_;
  const RenderJobOptions& options_;
  parallel::Communicator& comm_;
  std::optional<distributed::LocalDomain> domain_;  ///< Everything but the mesh (moved to mesh_).
  DistributedFieldContext context_;
  std::uint64_t loadBytes_ = 0, compositeBytes_ = 0;
  distributed::LoadSteps loadSteps_;
};

}  // namespace

std::unique_ptr<FrameSource> makeFrameSource(const SceneDesc& scene, const RenderJobOptions& options,
                                             parallel::Communicator* communicator) {
  if (communicator) return std::make_unique<DistributedFrameSource>(scene, options, *communicator);
  return std::make_unique<SerialFrameSource>(scene, options);
}

}  // namespace vrf::render
