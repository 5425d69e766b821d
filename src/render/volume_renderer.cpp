#include "vrf/render/volume_renderer.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <limits>
#include <utility>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/render/cell_sampler.h"
#include "vrf/render/ray_integrator.h"
#include "vrf/render/sample_lattice.h"
#include "vrf/render/sample_shader.h"
#include "vrf/render/segment_compositor.h"
#include "vrf/render/stretch_segments.h"
#include "vrf/core/tolerances.h"

namespace vrf::render {

VolumeRenderer::VolumeRenderer(const PreparedField& field, const accel::CellTraversal& traversal,
                               RenderParameters parameters, std::optional<SampleRegion> region)
    : field_(field), traversal_(traversal), parameters_(std::move(parameters)), region_(region) {
  if (!(parameters_.step > 0.0)) throwInputError("scene", "sampling.step", "must be positive");
  if (region_) {
    if (!region_->decomposition || region_->block < 0 || region_->block >= region_->decomposition->blockCount())
      throw InternalError("VolumeRenderer: bad sample region");
    regionBox_ = region_->decomposition->boxes()[static_cast<std::size_t>(region_->block)];
    // Grow by a hair so that rounding in the clip never drops a sample the block owns (see
    // kRegionBoxHair); ownership itself is decided per sample by the decomposition's own rule.
    const Vec3f extent = field_.bounds.empty() ? Vec3f::Ones() : Vec3f(field_.bounds.upper - field_.bounds.lower);
    const Vec3f hair = Vec3f::Constant(kRegionBoxHair * std::max(extent.maxCoeff(), 1e-30f));
    regionBox_.lower -= hair;
    regionBox_.upper += hair;
  }
}

RayResult VolumeRenderer::traceRay(const CameraRay& cameraRay, accel::TraversalStats& stats,
                                   double latticeOffset) const {
  const RenderParameters& p = parameters_;
  RayResult result;
  accel::Ray ray;
  ray.origin = cameraRay.origin;
  ray.direction = cameraRay.direction;
  ray.tMin = 0.0;

  // A rank evaluates only the samples of its block: the ray's stretch inside the block's box.
  double ownedBegin = -std::numeric_limits<double>::infinity(), ownedEnd = std::numeric_limits<double>::infinity();
  if (region_ && (!accel::clipToBounds(ray, regionBox_.lower.cast<double>(), regionBox_.upper.cast<double>(),
                                       ownedBegin, ownedEnd) ||
                  ownedEnd < 0.0))
    return result;
  const auto owned = [&](double t) {
    if (t < ownedBegin || t > ownedEnd) return false;
    const Vec3f point = (cameraRay.origin + t * cameraRay.direction).cast<float>();
    return region_->decomposition->locate(point) == region_->block;
  };

  const SampleShader shader(p, cameraRay.direction);
  CellSampler sampler(field_, p, shader, cameraRay.origin, cameraRay.direction);
  SegmentCompositor compositor(p.earlyTermination, p.depthThreshold);
  StretchSegments<SegmentCompositor> segments(p.step, compositor);
  const mesh::HexMesh& mesh = *field_.mesh;
  // More than a step past this rank's block nothing is left to evaluate, and no sample is
  // pending (a lattice point or a stretch end has bounded the last one): the ray stops there.
  const double lastUsefulT = ownedEnd + p.step;
  const auto load = [&](const accel::CellInterval& interval) { sampler.load(mesh.cells[interval.cell], interval); };
  const auto evaluate = [&](double t) {
    const SampleOptics optics = sampler.evaluate(t, result.newtonFailures);
    ++result.samples;
    return segments.take(t, optics);
  };
  const SampleLattice lattice(p.step, latticeOffset);
  // One loop per case, so that a single process's samples do not test for a region.
  if (!region_) {
    integrateRay(traversal_, ray, lattice, lastUsefulT, segments, load, evaluate, stats);
  } else {
    integrateRay(
        traversal_, ray, lattice, lastUsefulT, segments, load,
        [&](double t) {
          // A sample another rank evaluates still bounds this rank's neighbouring segments.
          return owned(t) ? evaluate(t) : segments.pass(t);
        },
        stats);
  }
  result.color = compositor.color();
  result.alpha = compositor.alpha();
  result.depth = compositor.depth();
  return result;
}

image::Image VolumeRenderer::render(const Camera& camera, FrameStats& stats,
                                    const std::function<void(double)>& progress) const {
  const int width = camera.width(), height = camera.height();
  std::vector<std::string> channels = image::kRgbaChannels;
  if (parameters_.depthChannel) channels.push_back("depth");
  if (parameters_.sampleCountChannel) channels.push_back("samples");
  image::Image img(width, height, channels);
  const int depthChannel = img.findChannel("depth"), samplesChannel = img.findChannel("samples");
  const int tilesX = (width + kTileSize - 1) / kTileSize, tilesY = (height + kTileSize - 1) / kTileSize;
  const auto tileCount = static_cast<std::size_t>(tilesX) * static_cast<std::size_t>(tilesY);
  std::vector<accel::TraversalStats> tileStats(tileCount);
  std::vector<std::uint64_t> tileSamples(tileCount, 0), tileFailures(tileCount, 0);
  std::atomic<std::size_t> done{0};
  const Vec3d background = parameters_.background;
  const bool perPixelLattice = parameters_.lattice == LatticeOffset::PerPixel;

  // One chunk per tile: a pixel's value depends only on its own ray, so the image is the same
  // bits whichever thread renders which tile; counters are summed per tile in tile order.
  parallelForChunks(tileCount, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t tile = begin; tile < end; ++tile) {
      const int tx = static_cast<int>(tile % static_cast<std::size_t>(tilesX));
      const int ty = static_cast<int>(tile / static_cast<std::size_t>(tilesX));
      // Counters live on this thread's stack while the tile renders: the per-tile slots are
      // neighbours in memory, and updating them per interval from several threads would make
      // the cores fight over their cache lines.
      accel::TraversalStats traversalStats;
      std::uint64_t samples = 0, failures = 0;
      for (int y = ty * kTileSize; y < std::min(height, (ty + 1) * kTileSize); ++y)
        for (int x = tx * kTileSize; x < std::min(width, (tx + 1) * kTileSize); ++x) {
          const RayResult r = traceRay(camera.ray(x + 0.5, y + 0.5), traversalStats,
                                       perPixelLattice ? pixelLatticeOffset(x, y) : kCentredLatticeOffset);
          const Vec3d c = r.color + (1.0 - r.alpha) * background;
          img.at(x, y, 0) = static_cast<float>(c.x());
          img.at(x, y, 1) = static_cast<float>(c.y());
          img.at(x, y, 2) = static_cast<float>(c.z());
          img.at(x, y, 3) = static_cast<float>(r.alpha);
          if (depthChannel >= 0) img.at(x, y, depthChannel) = static_cast<float>(r.depth);
          if (samplesChannel >= 0) img.at(x, y, samplesChannel) = static_cast<float>(r.samples);
          samples += r.samples;
          failures += r.newtonFailures;
        }
      tileStats[tile] = traversalStats;
      tileSamples[tile] = samples;
      tileFailures[tile] = failures;
      const std::size_t finished = done.fetch_add(1) + 1;
      if (progress) progress(static_cast<double>(finished) / static_cast<double>(tileCount));
    }
  });
  for (std::size_t t = 0; t < tileCount; ++t) {
    stats.traversal += tileStats[t];
    stats.samples += tileSamples[t];
    stats.newtonFailures += tileFailures[t];
  }
  return img;
}

}  // namespace vrf::render
