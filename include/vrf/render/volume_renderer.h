#pragma once
/// \file The ray caster: camera rays per image tile (TBB), each integrated from its ordered cell
/// intervals (ray_integrator.h) over the global sample lattice (sample_lattice.h), samples
/// evaluated per cell (cell_sampler.h) and shaded (sample_shader.h, or a scalar transfer
/// function), their segments partitioning each stretch of the ray inside the mesh
/// (stretch_segments.h) and composited front to back with early termination
/// (segment_compositor.h); the background is applied once at the end (docs/model.md §3.3).
///
/// A segment's opacity is 1 - exp(-sigma·length): per unit length, so a uniform medium gives
/// Beer–Lambert exactly at any step and the image converges as the step shrinks; a field that
/// varies within a step still depends on it (default vs half step: up to 0.19, RMSE 0.011, see
/// tests/render/step_independence_test.cpp). Which cell evaluates a sample never changes its t,
/// so tiles, threads and ranks cannot introduce seams.

#include <functional>
#include <optional>

#include "vrf/accel/cell_traversal.h"
#include "vrf/image/image.h"
#include "vrf/render/camera.h"
#include "vrf/render/frame_stats.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/ray_result.h"
#include "vrf/render/render_parameters.h"
#include "vrf/render/sample_lattice.h"
#include "vrf/render/sample_region.h"
#include "vrf/render/scene.h"
#include "vrf/render/transfer_function.h"

namespace vrf::render {

/// Renders frames of one prepared field through one traversal. Immutable; render() is const and
/// gives the bitwise same image for any thread count.
class VolumeRenderer {
 public:
  /// With a region, only the region's samples are evaluated (a rank of a distributed run).
  VolumeRenderer(const PreparedField& field, const accel::CellTraversal& traversal, RenderParameters parameters,
                 std::optional<SampleRegion> region = std::nullopt);

  /// Integrates one ray (exposed for tests) over the lattice t_k = (k + latticeOffset)·Δs.
  RayResult traceRay(const CameraRay& ray, accel::TraversalStats& stats,
                     double latticeOffset = kCentredLatticeOffset) const;

  /// Renders the image: channels R, G, B, A (premultiplied, background applied) plus "depth" and
  /// "samples" when asked. `progress(fraction)` is called from worker threads as tiles finish.
  image::Image render(const Camera& camera, FrameStats& stats,
                      const std::function<void(double)>& progress = {}) const;

  const RenderParameters& parameters() const { return parameters_; }

 private:
  const PreparedField& field_;
  const accel::CellTraversal& traversal_;
  RenderParameters parameters_;
  std::optional<SampleRegion> region_;
  Bounds3f regionBox_;  ///< The region's box, grown by kRegionBoxHair, for the per-ray clip.
};

/// Tile edge in pixels: the unit of parallel work.
inline constexpr int kTileSize = 16;

}  // namespace vrf::render
