#include "vrf/io/mesh_reader.h"

#include <algorithm>
#include <cctype>

#include "vrf/core/error.h"
#include "vrf/io/ensight_reader.h"
#include "vrf/io/cgns_reader.h"
#include "vrf/io/exodus_reader.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mapped_file.h"
#include "vrf/io/mesh_counts.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/io/prepared_cache.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtk_legacy_reader.h"
#include "vrf/io/time_series.h"
#include "vrf/io/vtm_reader.h"
#include "vrf/io/vtu_reader.h"
#include "vrf/io/vtk_xml_structured_reader.h"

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

bool isExodusPath(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".exo" || ext == ".e" || ext == ".ex2";
}

bool isCgnsPath(const std::filesystem::path& path) { return lowerExtension(path) == ".cgns"; }

std::vector<double> meshTimeValues(const std::filesystem::path& path) {
  if (isExodusPath(path)) return exodusTimeValues(path);
  if (isCgnsPath(path)) return cgnsTimeValues(path);
  if (lowerExtension(path) == ".case") return listEnsightSteps(path);
  return {};
}

mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format, const ReadLimits& limits,
                                  std::size_t timeStep, std::vector<std::string>* notes) {
  const std::string ext = lowerExtension(path);
  if (ext == ".pvtu") {
    if (format) *format = "pvtu";
    return readPvtu(path, limits);
  }
  if (ext == ".vtm") {
    if (format) *format = "vtm";
    return readVtm(path, limits, notes);
  }
  if (isPreparedCachePath(path)) {
    if (format) *format = "vrfcache";
    return std::move(readPreparedCache(path, limits).mesh);
  }
  if (isTimeSeriesPath(path))
    throwInputError(path.string(), "", "a time series, not one mesh: `vrf render` renders it frame by frame");
  if (isParallelXmlStructuredPath(path)) {
    if (format) *format = ext.substr(1);
    return readParallelVtkXmlStructured(path, limits);
  }
  if (ext == ".case") {
    EnsightMesh ensight = readEnsight(path, timeStep, limits);
    if (format) *format = ensight.binary ? "ensight-gold-binary" : "ensight-gold-ascii";
    if (notes) notes->insert(notes->end(), ensight.notes.begin(), ensight.notes.end());
    return std::move(ensight.mesh);
  }
  if (isExodusPath(path)) {
    if (format) *format = "exodus";
    return readExodus(path, timeStep, limits, notes);
  }
  if (isCgnsPath(path)) {
    if (format) *format = "cgns";
    return readCgns(path, timeStep, limits, notes);
  }
  if (ext != ".vtk" && ext != ".vtu" && !isXmlStructuredPath(path))
    throwInputError(path.string(), "", "unknown mesh format '" + ext +
                                           "' (expected .vtk, .vtu, .pvtu, .vts, .vtr, .vti, .pvts, .pvtr, .pvti, .vtm, .case, .exo, .e, .ex2, .cgns or .vrfcache)");
  if (ext == ".vtk") checkLegacyHead(path, limits);
  // Mapped, not copied: the readers decode straight from the page cache.
  const MappedFile file(path);
  const std::string_view bytes = file.bytes();
  if (ext == ".vtu") {
    if (format) *format = "vtu";
    return parseVtu(bytes, path.string(), limits.memoryBudgetBytes, &file);
  }
  if (isXmlStructuredPath(path)) {
    if (format) *format = ext.substr(1);
    return parseVtkXmlStructured(bytes, path.string(), limits.memoryBudgetBytes);
  }
  bool binary = false;
  mesh::HexMesh mesh = parseVtkLegacy(bytes, path.string(), &binary, limits.memoryBudgetBytes, &file);
  if (format) *format = binary ? "vtk-legacy-binary" : "vtk-legacy-ascii";
  return mesh;
}

LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options) {
  LoadedMesh loaded;
  std::vector<std::string> notes;
  loaded.mesh = readMeshUnvalidated(path, &loaded.format, options.limits, options.timeStep, &notes);
  loaded.validation = mesh::validateMesh(loaded.mesh);
  loaded.warnings = mesh::enforceValidation(loaded.validation, options.validation, path.string());
  // The notes (what the reader skipped) go out with the warnings, so every command prints them.
  loaded.warnings.insert(loaded.warnings.begin(), notes.begin(), notes.end());
  for (const mesh::SkippedArray& skipped : loaded.mesh.skippedArrays)
    loaded.warnings.push_back(path.string() + ": note: skipped " + skipped.describe() +
                              " (vrf reads numeric arrays only)");
  loaded.notes = std::move(notes);
  return loaded;
}

}  // namespace vrf::io
