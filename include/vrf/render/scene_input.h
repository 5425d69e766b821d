#pragma once
/// \file Where a scene's data comes from: the generator options of a built-in input, and input
/// file paths resolved against the scene file's directory. Shared by the one-process loader and
/// the distributed one, so both read exactly the same data.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vrf/gen/generator.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/mesh/spatial_order.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// The generator options the scene's `input` asks for (input.generator must be set).
gen::GenerateOptions generatorOptions(const InputDesc& input);

/// `file` as given when absolute, else relative to `base` (the scene file's directory).
std::filesystem::path resolveInputPath(const std::filesystem::path& base, const std::string& file);

/// The mesh of a scene's input (its file or its generator; not its timesteps), validated.
struct SceneInputMesh {
  mesh::HexMesh mesh;
  std::string source;                 ///< "generator <flow>" or the resolved file path.
  std::vector<std::string> warnings;  ///< Under ValidationPolicy::Warn: one line per problem kind.
  /// With `mesh.reorder` spatial: how `mesh` was renumbered from the input (the maps back to the
  /// input's cell and node numbers); empty when the mesh is in the input's order.
  std::optional<mesh::SpatialOrder> order;
  double reorderSeconds = 0.0;  ///< Time spent computing and applying `order`.
};

/// Renumbers `mesh` in spatial order when the scene asks for it (mesh.reorder): returns the
/// order applied, or nothing (mesh.reorder none, or a mesh too small to gain from it).
std::optional<mesh::SpatialOrder> reorderForScene(mesh::HexMesh& mesh, const SceneDesc& scene);

/// Generates or reads the scene's input, a file resolved against `base` (the scene file's
/// directory), then reorders it as the scene asks (reorderForScene: after validation, so that
/// validation names the file's cells). InputError for a bad file or generator, or a mesh that
/// fails validation.
SceneInputMesh loadSceneInput(const SceneDesc& scene, const std::filesystem::path& base,
                              mesh::ValidationPolicy validation);

}  // namespace vrf::render
