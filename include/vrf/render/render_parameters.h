#pragma once
/// \file Every number the per-sample loop needs, resolved from the scene and the data.

#include <optional>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/scene.h"
#include "vrf/render/transfer_function.h"

namespace vrf::render {

/// The resolved parameters of a frame. The scene (scene.h) owns the defaults: this struct has
/// none of its own, and resolveParameters() sets every field, so a default can never differ
/// between the two.
struct RenderParameters {
  VisualModel model;
  Preset preset;
  double step;  ///< Δs: the scene's, else the mesh's default step.
  LatticeOffset lattice;  ///< Where each ray's sample lattice starts (sample_lattice.h).
  double sigma0;
  double earlyTermination;
  LightKind light;
  Vec3d lightDirection;
  double lightIntensity;
  Vec3d albedo;
  double ambient, diffuse, specular;
  orientation::GlossyLobe lobe;
  orientation::ReferenceDirection eigenDirection;
  Vec3d background;
  bool depthChannel;
  double depthThreshold;
  bool sampleCountChannel;
  std::optional<TransferFunction> transferFunction;  ///< Scalar mode only.
};

/// Resolves the parameters: explicit scene values, else data-dependent defaults (such as the
/// step, from the mesh).
RenderParameters resolveParameters(const SceneDesc& scene, const PreparedField& field);

/// Half the mean over cells of each cell's shortest edge: the default sample spacing (at least
/// two samples across the thinnest dimension of a typical cell).
double defaultStep(const mesh::HexMesh& mesh);

}  // namespace vrf::render
