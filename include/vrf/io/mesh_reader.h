#pragma once
/// \file Reads any supported mesh file (.vtk, .vtu, .pvtu, .vts, .vtr, .vti, .pvts, .pvtr, .pvti,
/// EnSight Gold .case, Exodus II .exo/.e/.ex2, CGNS .cgns) by its extension, then validates it.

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
  /// EnSight Gold, Exodus II and CGNS: the stored time step to read (0-based; meshTimeValues() lists them).
  std::size_t timeStep = 0;
};

/// A loaded mesh with what validation found.
struct LoadedMesh {
  mesh::HexMesh mesh;
  mesh::ValidationReport validation;
  std::vector<std::string> warnings;  ///< Under ValidationPolicy::Warn: one line per problem kind; then a note per skipped array.
  std::string format;  ///< "vtk-legacy-ascii", "vtk-legacy-binary", "vtu", "pvtu", "vtm", "vts", ..., "pvti", "ensight-gold-binary", "ensight-gold-ascii", "exodus", "cgns".
  /// What the reader skipped (EnSight boundary parts, Exodus/CGNS surface blocks, solutions at
  /// other locations), one line each; also among the warnings, so that commands print them.
  std::vector<std::string> notes;
};

/// True for a ".pvtu" path (any case): a partitioned file whose pieces can be read separately.
bool isPartitionedMeshPath(const std::filesystem::path& path);

/// True for Exodus II (".exo", ".e", ".ex2") and CGNS (".cgns") paths, any case.
bool isExodusPath(const std::filesystem::path& path);
bool isCgnsPath(const std::filesystem::path& path);

/// The time values an Exodus II or CGNS file stores, in step order; empty for other formats and
/// for files without time steps. An EnSight Gold case: the time of each step (listEnsightSteps;
/// one 0 for a static case). InputError as the readers for a bad file.
std::vector<double> meshTimeValues(const std::filesystem::path& path);

/// The extension of `path`, lower-cased (".vtu"): how the readers tell the formats apart.
std::string lowerExtension(const std::filesystem::path& path);

/// Reads `path` (format chosen by extension), validates it and applies the policy.
/// Throws InputError with "<file>: <place>: <what>" on any problem, a path that is not a
/// regular file (a FIFO would block forever) and a file that would pass the memory budget
/// included.
LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads without validation (for tools and tests that inspect broken meshes).
/// `timeStep` and `notes` as in ReadOptions and LoadedMesh (used by Exodus II and CGNS only).
mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format = nullptr,
                                  const ReadLimits& limits = defaultReadLimits(), std::size_t timeStep = 0,
                                  std::vector<std::string>* notes = nullptr);

}  // namespace vrf::io
