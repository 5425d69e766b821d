#pragma once
/// \file Reads any supported mesh file (.vtk, .vtu, .pvtu) by its extension, then validates it.

#include <filesystem>
#include <string>
#include <vector>

#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {

struct ReadOptions {
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
};

/// A loaded mesh with what validation found.
struct LoadedMesh {
  mesh::HexMesh mesh;
  mesh::ValidationReport validation;
  std::vector<std::string> warnings;  ///< Under ValidationPolicy::Warn: one line per problem kind.
  std::string format;                 ///< "vtk-legacy-ascii", "vtk-legacy-binary", "vtu", "pvtu".
};

/// True for a ".pvtu" path (any case): a partitioned file whose pieces can be read separately.
bool isPartitionedMeshPath(const std::filesystem::path& path);

/// Reads `path` (format chosen by extension), validates it and applies the policy.
/// Throws InputError with "<file>: <place>: <what>" on any problem.
LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads without validation (for tools and tests that inspect broken meshes).
mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format = nullptr);

}  // namespace vrf::io
