#pragma once
/// \file A whole render run: load (or generate) the input, prepare the fields, build the
/// traversal once, render every frame (one image, an orbit, or a timestep sequence), and write
/// each frame as EXR (+ PNG preview) atomically, with a timing summary.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "vrf/accel/cell_traversal.h"
#include "vrf/distributed/load_steps.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/parallel/communicator.h"
#include "vrf/render/scene.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {

struct RenderJobOptions {
  std::filesystem::path sceneDirectory = ".";  ///< Relative input paths resolve against this.
  bool quiet = false;                          ///< No progress and no summary on stderr.
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
  std::filesystem::path timingsPath;           ///< Non-empty: write the timings as JSON here (rank 0).
  /// Files the run reads besides the scene's input and timesteps (the scene file): no output may
  /// resolve to one of them.
  std::vector<std::filesystem::path> inputPaths;
  /// Timesteps may hold meshes of their own (a time series): the traversal is rebuilt when the
  /// mesh changes instead of the change being an error. Set by runRenderJob for a time series.
  bool timestepsMayChangeMesh = false;
};

/// Wall time of each phase, in seconds, summed over frames where a phase repeats. In a
/// distributed run, the largest over the ranks (the critical path).
struct PhaseTimes {
  double load = 0.0, pipeline = 0.0, bvh = 0.0, render = 0.0, composite = 0.0, write = 0.0;
  double total = 0.0;  ///< The whole job, wall clock.
};

/// What a run did.
struct RenderReport {
  std::vector<std::filesystem::path> exrFiles;
  PhaseTimes times;
  FrameStats totals;          ///< Summed over frames.
  std::size_t cells = 0, nodes = 0;
  std::size_t accelBytes = 0;  ///< Bytes of the traversal structures (this rank).
  accel::TraversalBuildTimes traversalBuildTimes;  ///< The steps of times.bvh, summed over builds.
  int traversalBuilds = 0;     ///< Times the traversal was built: once unless a timestep's geometry changed.
  bool inputCache = false;     ///< The input was a prepared cache (vrf prepare).
  double firstRenderStart = 0.0;  ///< Seconds from the job's start to the first frame's rays (rank 0's).
  int threads = 1;             ///< Threads per rank.
  int ranks = 1;
  std::vector<std::uint64_t> peakResidentBytes;  ///< Per rank.
  std::vector<std::uint64_t> loadBytesSent;      ///< Per rank: cells sent while distributing the mesh.
  std::vector<std::uint64_t> compositeBytesSent; ///< Per rank: binary swap and gather, all frames.
  distributed::LoadSteps loadSteps;  ///< The steps of times.load in a distributed job (the slowest rank's each).
};

/// The camera the scene asks for, framing the mesh when the scene gives no position: the mesh lies
/// in `bounds` and within the convex hull of `hullPoints` (meshFramingPoints(), render/framing_points.h;
/// empty: the bounds' corners).
CameraDesc resolveCamera(const SceneDesc& scene, const Bounds3f& bounds, std::span<const Vec3d> hullPoints);

/// The EXR path of frame `index` of `count` ("out.exr" -> "out_0003.exr" when count > 1).
std::filesystem::path framePath(const std::filesystem::path& output, int index, int count);

/// Runs the job; throws InputError for bad input. With a communicator the job is one rank of a
/// distributed render (collective): each rank loads its share of the mesh (distributed/domain_loading.h),
/// renders the samples of its k-d block, the rank images are composited by binary swap in the
/// blocks' visibility order, and rank 0 writes the frames. The report's totals are then global.
RenderReport runRenderJob(const SceneDesc& scene, const RenderJobOptions& options = {},
                          parallel::Communicator* communicator = nullptr);

/// The job-level checks runRenderJob makes first (InputError naming the key), callable before MPI
/// starts so that every rank's identical error is printed once: an orbit combined with timesteps;
/// with ranks > 1, the depth and sample-count channels (they need the opacity in front of a
/// rank's samples, which no rank has).
void checkJob(const SceneDesc& scene, int ranks);

}  // namespace vrf::render
