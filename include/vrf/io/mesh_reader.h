#pragma once
/// \file Reads any supported mesh file (.vtk, .vtu, .pvtu) by its extension, then validates it.

#include <filesystem>
#include <string>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::io {

struct ReadOptions {
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
  /// Memory budget and piece confinement; by default the process-wide ones the command line set.
  ReadLimits limits = defaultReadLimits();
};

/// A loaded mesh with what validation found.
struct LoadedMesh {
  mesh::HexMesh mesh;
  mesh::ValidationReport validation;
  std::vector<std::string> warnings;  ///< Under ValidationPolicy::Warn: one line per problem kind.
  std::string format;                 ///< "vtk-legacy-ascii", "vtk-legacy-binary", "vtu", "pvtu", "vtm".
};

/// True for a ".pvtu" path (any case): a partitioned file whose pieces can be read separately.
bool isPartitionedMeshPath(const std::filesystem::path& path);

/// The extension of `path`, lower-cased (".vtu"): how the readers tell the formats apart.
std::string lowerExtension(const std::filesystem::path& path);

/// Reads `path` (format chosen by extension), validates it and applies the policy.
/// Throws InputError with "<file>: <place>: <what>" on any problem, a path that is not a
/// regular file (a FIFO would block forever) and a file that would pass the memory budget
/// included.
LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads without validation (for tools and tests that inspect broken meshes).
mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format = nullptr,
                                  const ReadLimits& limits = defaultReadLimits());

}  // namespace vrf::io
