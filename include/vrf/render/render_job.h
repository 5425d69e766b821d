#pragma once
/// \file A whole render run: load (or generate) the input, prepare the fields, build the
/// traversal once, render every frame (one image, an orbit, or a timestep sequence), and write
/// each frame as EXR (+ PNG preview) atomically, with a timing summary.

#include <filesystem>
#include <string>
#include <vector>

#include "vrf/mesh/mesh_validation.h"
#include "vrf/render/scene.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {

struct RenderJobOptions {
  std::filesystem::path sceneDirectory = ".";  ///< Relative input paths resolve against this.
  bool quiet = false;                          ///< No progress and no summary on stderr.
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
};

/// Wall time of each phase, in seconds, summed over frames where a phase repeats.
struct PhaseTimes {
  double load = 0.0, pipeline = 0.0, bvh = 0.0, render = 0.0, write = 0.0;
};

/// What a run did.
struct RenderReport {
  std::vector<std::filesystem::path> exrFiles;
  PhaseTimes times;
  FrameStats totals;          ///< Summed over frames.
  std::size_t cells = 0, nodes = 0;
  std::size_t accelBytes = 0;  ///< Bytes of the traversal structures.
  int threads = 1;
};

/// The camera the scene asks for, framing `bounds` when the scene gives no position.
CameraDesc resolveCamera(const SceneDesc& scene, const Bounds3f& bounds);

/// The EXR path of frame `index` of `count` ("out.exr" -> "out_0003.exr" when count > 1).
std::filesystem::path framePath(const std::filesystem::path& output, int index, int count);

/// Runs the job; throws InputError for bad input.
RenderReport runRenderJob(const SceneDesc& scene, const RenderJobOptions& options = {});

}  // namespace vrf::render
