#include "vrf/io/mesh_reader.h"

#include <algorithm>
#include <cctype>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mesh_counts.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtk_legacy_reader.h"
#include "vrf/io/time_series.h"
#include "vrf/io/vtm_reader.h"
#include "vrf/io/vtu_reader.h"

namespace vrf::io {
namespace {

/// A legacy file is read whole before it is parsed: the counts its head declares are checked
/// against the 32-bit limits and the memory budget first, so that a file past them fails with
/// its message instead of in the allocator.
void checkLegacyHead(const std::filesystem::path& path, const ReadLimits& limits) {
  requireRegularFile(path);
  const MeshCounts counts = peekMeshCounts(path);
  if (counts.nodes && *counts.nodes > mesh::kMaxNodes)
    throwInputError(path.string(), "points",
                    std::to_string(*counts.nodes) + " nodes exceed the 32-bit limit of " +
                        std::to_string(mesh::kMaxNodes) + "; split the mesh into pieces (.pvtu)");
  if (counts.cells && *counts.cells > mesh::kMaxCells)
    throwInputError(path.string(), "cells",
                    std::to_string(*counts.cells) + " cells exceed the 32-bit limit of " +
                        std::to_string(mesh::kMaxCells) + "; split the mesh into pieces (.pvtu)");
  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(path, error);
  MemoryEstimate memory(limits.memoryBudgetBytes, path.string());
  if (!error) memory.add(size, "", "reading the file");
  if (counts.nodes) memory.require(saturatingProduct(*counts.nodes, 3, sizeof(float)), "points", "POINTS");
}

}  // namespace

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool isPartitionedMeshPath(const std::filesystem::path& path) { return lowerExtension(path) == ".pvtu"; }

mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format, const ReadLimits& limits) {
  const std::string ext = lowerExtension(path);
  if (ext == ".pvtu") {
    if (format) *format = "pvtu";
    return readPvtu(path, limits);
  }
  if (ext == ".vtm") {
    if (format) *format = "vtm";
    return readVtm(path, limits);
  }
  if (isTimeSeriesPath(path))
    throwInputError(path.string(), "", "a time series, not one mesh: `vrf render` renders it frame by frame");
  if (ext != ".vtk" && ext != ".vtu")
    throwInputError(path.string(), "", "unknown mesh format '" + ext + "' (expected .vtk, .vtu, .pvtu or .vtm)");
  if (ext == ".vtk") checkLegacyHead(path, limits);
  const std::string bytes = readInputFile(path);
  if (ext == ".vtu") {
    if (format) *format = "vtu";
    return parseVtu(bytes, path.string(), limits.memoryBudgetBytes);
  }
  bool binary = false;
  mesh::HexMesh mesh = parseVtkLegacy(bytes, path.string(), &binary, limits.memoryBudgetBytes);
  if (format) *format = binary ? "vtk-legacy-binary" : "vtk-legacy-ascii";
  return mesh;
}

LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options) {
  LoadedMesh loaded;
  std::vector<std::string> notes;  // a .vtm's skipped boundary blocks
  if (lowerExtension(path) == ".vtm") {
    loaded.mesh = readVtm(path, options.limits, &notes);
    loaded.format = "vtm";
  } else {
    loaded.mesh = readMeshUnvalidated(path, &loaded.format, options.limits);
  }
  loaded.validation = mesh::validateMesh(loaded.mesh);
  loaded.warnings = mesh::enforceValidation(loaded.validation, options.validation, path.string());
  loaded.warnings.insert(loaded.warnings.begin(), notes.begin(), notes.end());
  return loaded;
}

}  // namespace vrf::io
