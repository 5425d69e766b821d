#pragma once
/// \file The frames of a scene rendered from a mesh held in memory, in one process, into images
/// rather than files: for callers that want the pixels (the Python module). The steps are a
/// render job's (render_job.h): prepared field, resolved parameters, work budget, traversal,
/// the scene's camera and orbit, the volume renderer; so a job and this give the same image.

#include <memory>
#include <optional>
#include <string>

#include "vrf/accel/cell_traversal.h"
#include "vrf/image/image.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/render/camera.h"
#include "vrf/render/frame_stats.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/scene.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {

/// The camera of frame `frame` of a scene: `base` (resolveCamera's), moved along the scene's
/// orbit when it has one.
CameraDesc frameCamera(const SceneDesc& scene, const CameraDesc& base, int frame);

/// Renders the frames of one scene from one mesh. The mesh must outlive this object and stay
/// unchanged; everything else is prepared once, in the constructor. render() is const.
class MeshFrames {
 public:
  /// Prepares the field and builds the traversal. InputError (naming `source` or the scene key)
  /// for a mesh without cells, a scene with timesteps (this renders one mesh), a missing array,
  /// or a step or image past the work budget.
  MeshFrames(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source);
  MeshFrames(const MeshFrames&) = delete;
  MeshFrames& operator=(const MeshFrames&) = delete;

  /// 1, or the scene's frames.orbit.
  int frameCount() const;
  /// The camera frame `frame` (0 <= frame < frameCount()) is seen through.
  CameraDesc camera(int frame) const;
  /// Frame `frame`: R, G, B, A premultiplied, background applied, plus "depth" and "samples"
  /// when the scene asks for them.
  image::Image render(int frame, FrameStats& stats) const;

  const SceneDesc& scene() const { return scene_; }

 private:
  SceneDesc scene_;
  PreparedField field_;
  std::unique_ptr<accel::CellTraversal> traversal_;
  std::optional<VolumeRenderer> renderer_;
  CameraDesc baseCamera_;
};

}  // namespace vrf::render
