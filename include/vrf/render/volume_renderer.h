#pragma once
/// \file The ray caster: camera rays per image tile (TBB), ordered cell intervals from a
/// traversal, samples on the global lattice t_k = (k + 1/2)·Δs, flake optics (or a scalar
/// transfer function) per sample, premultiplied front-to-back "over", early termination, and the
/// background applied once at the end (vrf-model.md §3.3).
///
/// Each sample stands for the segment [t_k - Δs/2, t_k + Δs/2], the first and last sample of each
/// stretch of the ray inside the mesh extended to the stretch's ends, so the segments partition
/// the stretch; its opacity is 1 - exp(-sigma·length): per unit length, so the image does not
/// depend on the step, and a uniform medium gives Beer–Lambert exactly. (A stretch shorter than
/// the step that holds no lattice point contributes nothing: a grazing-ray limitation.) Which cell evaluates a sample
/// never changes its t, so tiles, threads and (later) ranks cannot introduce seams.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "vrf/accel/cell_traversal.h"
#include "vrf/image/image.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/parallel/communicator.h"
#include "vrf/parallel/kd_decomposition.h"
#include "vrf/render/camera.h"
#include "vrf/render/scene.h"
#include "vrf/render/transfer_function.h"

namespace vrf::render {

/// Point data a frame samples, prepared once per dataset (or per timestep).
struct PreparedField {
  const mesh::HexMesh* mesh = nullptr;
  mesh::DataArray gradient;                      ///< J per node, 9 components (flake models).
  const mesh::DataArray* velocity = nullptr;     ///< u per node (flake models).
  orientation::OrientationConfig orientation;    ///< Calibrated against the data.
  orientation::NodeStates nodeStates;            ///< Per-node states (placement Node only).
  std::vector<float> scalar;                     ///< Per-node value (scalar mode only).
  double scalarMin = 0.0, scalarMax = 0.0;       ///< Finite range of `scalar`.
  std::string scalarName;
  Bounds3f bounds;           ///< Bounds of the whole mesh (all ranks together).
  double defaultStep = 1.0;  ///< mesh::CellStatistics::defaultStep() of the whole mesh.
};

/// What a rank of a distributed run knows beyond its own part of the mesh: which of its nodes
/// carry exact (serial) gradients, and the whole mesh's bounds and default step. The calibration
/// scales and the scalar range are reduced over `communicator` from the trusted nodes only, so
/// every rank gets the one-process values.
struct DistributedFieldContext {
  parallel::Communicator* communicator = nullptr;
  std::span<const std::uint8_t> trustedNodes;  ///< 1 per node of the local mesh whose data is exact.
  Bounds3f bounds;
  double defaultStep = 1.0;
};

/// Computes the gradient, calibrates the orientation model and extracts the scalar of the scene's
/// model. `source` names the data in errors (missing arrays). With a context, the mesh is one
/// rank's part and the data-dependent scales are global reductions.
PreparedField prepareField(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source,
                           const DistributedFieldContext* context = nullptr);

/// Every number the per-sample loop needs, resolved from the scene and the data (defaults that
/// depend on the mesh, such as the step, are filled in here).
struct RenderParameters {
  VisualModel model = VisualModel::Tensor;
  Preset preset = Preset::Physical;
  double step = 0.0;
  double sigma0 = 0.0;
  double earlyTermination = 0.995;
  LightKind light = LightKind::Headlight;
  Vec3d lightDirection{0, 0, 1};
  double lightIntensity = 1.0;
  Vec3d albedo{0.9, 0.92, 0.95};
  double ambient = 0.1, diffuse = 0.6, specular = 0.3;
  orientation::GlossyLobe lobe{20.0};
  orientation::ReferenceDirection eigenDirection = orientation::ReferenceDirection::Half;
  Vec3d background = Vec3d::Zero();
  bool depthChannel = false;
  double depthThreshold = 0.5;
  bool sampleCountChannel = false;
  std::optional<TransferFunction> transferFunction;  ///< Scalar mode.
};

/// Half the mean over cells of each cell's shortest edge: the default sample spacing (at least
/// two samples across the thinnest dimension of a typical cell).
double defaultStep(const mesh::HexMesh& mesh);

/// The samples one rank of a distributed run evaluates: those whose point the k-d decomposition
/// locates in block `block`. Every lattice point has exactly one owner, so the rank images
/// composite to the one-process image; rays that miss the block's box are not traced at all
/// (the block's screen footprint is all that costs).
struct SampleRegion {
  const parallel::KdDecomposition* decomposition = nullptr;
  int block = 0;
};

/// Resolves the parameters: explicit scene values, else data-dependent defaults.
RenderParameters resolveParameters(const SceneDesc& scene, const PreparedField& field);

/// What one ray produced.
struct RayResult {
  Vec3d color = Vec3d::Zero();  ///< Premultiplied colour, background not applied.
  double alpha = 0.0;
  double depth = std::numeric_limits<double>::infinity();  ///< t where alpha passed the depth threshold.
  std::uint32_t samples = 0;
  std::uint32_t newtonFailures = 0;
};

/// Counters of one frame.
struct FrameStats {
  accel::TraversalStats traversal;
  std::uint64_t samples = 0;
  std::uint64_t newtonFailures = 0;  ///< Samples whose inverse map did not converge (clamped iterate used).
  double seconds = 0.0;
};

/// Renders frames of one prepared field through one traversal. Immutable; render() is const and
/// gives the bitwise same image for any thread count.
class VolumeRenderer {
 public:
  /// With a region, only the region's samples are evaluated (a rank of a distributed run).
  VolumeRenderer(const PreparedField& field, const accel::CellTraversal& traversal, RenderParameters parameters,
                 std::optional<SampleRegion> region = std::nullopt);

  /// Integrates one ray (exposed for tests).
  RayResult traceRay(const CameraRay& ray, accel::TraversalStats& stats) const;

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
  Bounds3f regionBox_;  ///< The region's box, grown by a hair, for the per-ray clip.
};

/// Tile edge in pixels: the unit of parallel work.
inline constexpr int kTileSize = 16;

}  // namespace vrf::render
