#pragma once
/// \file Where a scene's data comes from: the generator options of a built-in input, and input
/// file paths resolved against the scene file's directory. Shared by the one-process loader and
/// the distributed one, so both read exactly the same data.

#include <filesystem>
#include <string>
#include <vector>

#include "vrf/gen/generator.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"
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
};

/// Generates or reads the scene's input, a file resolved against `base` (the scene file's
/// directory). InputError for a bad file or generator, or a mesh that fails validation.
SceneInputMesh loadSceneInput(const SceneDesc& scene, const std::filesystem::path& base,
                              mesh::ValidationPolicy validation);

}  // namespace vrf::render
