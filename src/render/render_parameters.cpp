#include "vrf/render/render_parameters.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "vrf/mesh/cell_statistics.h"

namespace vrf::render {

double defaultStep(const mesh::HexMesh& mesh) { return mesh::measureCells(mesh).defaultStep(); }

namespace {

/// Default: optical depth kDefaultOpticalDepth across the thinnest extent (docs/model.md §3.3):
/// semi-opaque, so the picture shows structure below the first layer of flakes.
double resolveSigma0(const SceneDesc& scene, const PreparedField& field) {
  if (scene.optics.sigma0 > 0.0) return scene.optics.sigma0;
  const Bounds3f& bounds = field.bounds;
  const Vec3d extent = bounds.empty() ? Vec3d::Ones() : Vec3d((bounds.upper - bounds.lower).cast<double>());
  const double thinnest = std::max(extent.minCoeff(), 1e-30);
  return kDefaultOpticalDepth / thinnest;
}

/// Scalar mode's transfer function; by default grey ramps over the data's range, with ParaView's
/// unit distance at two default steps.
std::optional<TransferFunction> resolveTransferFunction(const SceneDesc& scene, const PreparedField& field) {
  if (scene.model != VisualModel::Scalar) return std::nullopt;
  const TransferFunctionSettings& tf = scene.transferFunction;
  const double unit = tf.unitDistance > 0.0 ? tf.unitDistance : 2.0 * field.defaultStep;
  auto colors = tf.colors;
  auto opacities = tf.opacities;
  if (colors.empty()) colors = {{field.scalarMin, 0, 0, 0}, {field.scalarMax, 1, 1, 1}};
  if (opacities.empty()) opacities = {{field.scalarMin, 0}, {field.scalarMax, 1}};
  return TransferFunction(std::move(colors), std::move(opacities), unit);
}

}  // namespace

RenderParameters resolveParameters(const SceneDesc& scene, const PreparedField& field) {
  // Every field, in declaration order, so that none is left to a default of its own.
  return RenderParameters{
      .model = scene.model,
      .preset = scene.preset,
      .step = scene.sampling.step > 0.0 ? scene.sampling.step : field.defaultStep,
      .lattice = scene.sampling.lattice,
      .sigma0 = resolveSigma0(scene, field),
      .earlyTermination = scene.sampling.earlyTermination,
      .light = scene.light.kind,
      .lightDirection = scene.light.direction,
      .lightIntensity = scene.light.intensity,
      .albedo = Vec3d(scene.optics.albedo[0], scene.optics.albedo[1], scene.optics.albedo[2]),
      .ambient = scene.optics.ambient,
      .diffuse = scene.optics.diffuse,
      .specular = scene.optics.specular,
      .lobe = orientation::GlossyLobe(scene.optics.shininess),
      .eigenDirection = scene.optics.eigenDirection == EigenDirection::Light ? orientation::ReferenceDirection::Light
                                                                             : orientation::ReferenceDirection::Half,
      .background = Vec3d(scene.optics.background[0], scene.optics.background[1], scene.optics.background[2]),
      .depthChannel = scene.image.depthChannel,
      .depthThreshold = scene.image.depthThreshold,
      .sampleCountChannel = scene.image.sampleCountChannel,
      .transferFunction = resolveTransferFunction(scene, field),
  };
}

}  // namespace vrf::render
