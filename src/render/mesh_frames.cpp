#include "vrf/render/mesh_frames.h"

#include <algorithm>

#include "vrf/core/error.h"
#include "vrf/render/framing_points.h"
#include "vrf/render/render_job.h"
#include "vrf/render/render_parameters.h"
#include "vrf/render/work_budget.h"

namespace vrf::render {

CameraDesc frameCamera(const SceneDesc& scene, const CameraDesc& base, int frame) {
  const int frames = std::max(1, scene.frames.orbitFrames);
  return frames > 1 ? orbit(base, scene.frames.orbitDegrees * frame / frames) : base;
}

MeshFrames::MeshFrames(const mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source)
    : scene_(scene) {
  if (!scene_.input.timesteps.empty())
    throwInputError("scene", "input.timesteps",
                    "a mesh in memory is one timestep: render each timestep's mesh on its own");
  if (mesh.cells.empty()) throwInputError(source, "cells", "the mesh has no cells to render");
  field_ = prepareField(mesh, scene_, source);
  RenderParameters parameters = resolveParameters(scene_, field_);
  checkWorkBudget(parameters, field_, scene_.image.width, scene_.image.height);
  traversal_ = accel::makeCellTraversal(mesh, scene_.sampling.traversal);
  renderer_.emplace(field_, *traversal_, parameters);
  baseCamera_ = resolveCamera(scene_, field_.bounds, meshFramingPoints(mesh.points, field_.bounds, nullptr));
}

int MeshFrames::frameCount() const { return std::max(1, scene_.frames.orbitFrames); }

CameraDesc MeshFrames::camera(int frame) const {
  if (frame < 0 || frame >= frameCount())
    throwInputError("scene", "frames.orbit",
                    "frame " + std::to_string(frame) + " does not exist (the scene has " +
                        std::to_string(frameCount()) + ")");
  return frameCamera(scene_, baseCamera_, frame);
}

image::Image MeshFrames::render(int frame, FrameStats& stats) const {
  const Camera camera(this->camera(frame), scene_.image.width, scene_.image.height);
  return renderer_->render(camera, stats);
}

}  // namespace vrf::render
